#pragma once
// What `softgrasp fit` writes: the material file (eval/plan schema, with a `fit` provenance
// block the readers ignore), the JSON document, the table, and the CSV behind the plot.
//
// Material file (YAML, or JSON when the name ends in .json):
//   object:                                   # or fingertip: for `fit fingertip`
//     preset: apple                           # from --preset, or kept from --material's file
//     material: {E_Pa: 3.1e6, nu: 0.35}       # fitted (nu assumed)
//     mu: 0.41                                # tangential fits
//     fit:                                    # ignored by eval/plan: provenance + uncertainty
//       normal: {format: softgrasp-fit/1, data: {file, rows, rows_used, columns}, geometry: {...},
//                confidence: 0.95, E_star_Pa: {value, std_error, ci: [lo, hi]}, ...}
//       tangential: {...}
// A base document (--material FILE: an earlier fit's output or any eval/plan input) keeps
// everything else it has; only object.material, object.mu and object.fit.<kind> change.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "softgrasp/contact/material.hpp"
#include "softgrasp/fit/hertz_fit.hpp"
#include "softgrasp/fit/least_squares.hpp"
#include "softgrasp/fit/path_check.hpp"
#include "softgrasp/fit/power_law_fit.hpp"
#include "softgrasp/fit/tangential_fit.hpp"

namespace softgrasp {

/// Where the numbers came from.
struct FitProvenance {
  std::string data_file;
  size_t rows = 0;
  nlohmann::json columns = nlohmann::json::object();   ///< logical name -> header ("-fz_N": negated)
  std::string command;                                  ///< the command line
  double confidence = 0.95;
};

nlohmann::json param_json(const ParamEstimate& p);
nlohmann::json geometry_json(const IndentationGeometry& g);
nlohmann::json stats_json(const FitStatistics& s);

nlohmann::json normal_fit_json(const NormalFit& f, const IndentationGeometry& g, double nu, const FitProvenance& p);
nlohmann::json tangential_fit_json(const TangentialFit& f, const IndentationGeometry& g, double nu, const FitProvenance& p);
nlohmann::json path_check_json(const PathCheck& c, const PathModel& m, const IndentationGeometry& g, const FitProvenance& p);
nlohmann::json power_law_json(const PowerLawFit& f, const PowerLawFitOptions& o, const FitProvenance& p);

/// The material document: `base` (may be null) with `section` ("object" or "fingertip") given
/// the material (when set), mu (when set) and fit.<kind> = fit_block; `preset` (when not empty)
/// becomes section.preset and drops a superquadric. Throws InputError when base has no mapping
/// at `section` where one is needed.
nlohmann::json material_document(nlohmann::json base, const std::string& section, const std::string& kind,
                                 const nlohmann::json& fit_block, const std::optional<ElasticMaterial>& material,
                                 const std::optional<double>& mu, const std::string& preset);

/// Block-style YAML of a JSON tree (yaml-cpp's emitter; numbers to 10 significant digits).
std::string to_yaml(const nlohmann::json& doc);

/// The human-readable reports.
std::string normal_fit_table(const NormalFit& f, const FitProvenance& p);
std::string tangential_fit_table(const TangentialFit& f, const FitProvenance& p);
std::string path_check_table(const PathCheck& c, const PathModel& m, const FitProvenance& p);
std::string power_law_table(const PowerLawFit& f, const FitProvenance& p);

/// A CSV with a header and equally long numeric columns (NaN written as an empty cell).
std::string csv_text(const std::vector<std::string>& header, const std::vector<Eigen::VectorXd>& columns);

}  // namespace softgrasp
