// softgrasp fit normal|tangential|path|fingertip DATA.csv [options]: identify the fruit's elastic
// constants and friction, check the contact model on a load path, calibrate a soft fingertip
// (proposal 3.5.1 objectives 1-3; README "softgrasp fit"). The numerics live in
// host/softgrasp/fit/; this file reads the command line and the files, and writes the outputs.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>

#include "command.hpp"
#include "sub_fit_shape.hpp"
#include "softgrasp/common/error.hpp"
#include "softgrasp/common/strfmt.hpp"
#include "softgrasp/contact/material.hpp"
#include "softgrasp/fit/csv_table.hpp"
#include "softgrasp/fit/fit_report.hpp"
#include "softgrasp/fit/hertz_fit.hpp"
#include "softgrasp/fit/indentation.hpp"
#include "softgrasp/fit/path_check.hpp"
#include "softgrasp/fit/power_law_fit.hpp"
#include "softgrasp/fit/tangential_fit.hpp"
#include "softgrasp/io/document.hpp"
#include "softgrasp/io/plausibility.hpp"
#include "softgrasp/io/plot.hpp"
#include "softgrasp/io/presets.hpp"

namespace {

using namespace softgrasp;

constexpr double kInf = std::numeric_limits<double>::infinity();

struct FitArgs {
  std::string data;
  std::vector<std::string> columns;
  bool plate = false;
  double indenter_radius_m = 0;
  std::vector<double> object_radius_m;
  double indenter_E_Pa = 0;
  double indenter_nu = 0.49;
  double nu = 0.35;
  double confidence = 0.95;
  double max_displacement_m = kInf;
  bool no_trim = false;
  std::string material;
  std::string preset;
  double E_star_Pa = 0, G_star_Pa = 0, mu = -1;
  double tolerance = 0.15;
  double fingertip_radius_m = 0;
  std::string out, plot;
  bool json = false;
  bool allow_implausible = false;
};

std::uint64_t fnv1a64(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) { h ^= c; h *= 1099511628211ull; }
  return h;
}

struct Loaded {
  CsvTable table;
  ColumnMap map;
  FitProvenance prov;
  nlohmann::json base;                 // --material document (null when none)
};

Loaded load(const FitArgs& a, const std::vector<std::string>& logical) {
  Loaded l;
  std::ifstream f(a.data, std::ios::binary);
  if (!f) throw InputError("", "cannot read '" + a.data + "'");
  std::ostringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  l.table = parse_csv_table(text, a.data);
  for (const std::string& c : a.columns) parse_column_map(c, "--columns", l.map);
  for (const auto& [name, src] : l.map) {
    bool known = false;
    for (const auto& n : logical) known = known || n == name;
    if (!known) {
      std::string names;
      for (const auto& n : logical) names += (names.empty() ? "" : ", ") + n;
      throw InputError("--columns", "'" + name + "' is not a column of this fit (its columns: " + names + ")");
    }
  }
  l.prov.data_file = a.data;
  l.prov.rows = l.table.rows.size();
  l.prov.confidence = a.confidence;
  char h[24];
  std::snprintf(h, sizeof h, "%016llx", static_cast<unsigned long long>(fnv1a64(text)));
  for (const auto& n : logical) {
    const auto it = l.map.find(n);
    if (it != l.map.end()) l.prov.columns[n] = (it->second.negate ? "-" : "") + it->second.header;
    else if (l.table.find(n)) l.prov.columns[n] = n;
  }
  l.prov.columns["fnv1a64"] = h;  // identifies the data file's bytes
  if (!a.material.empty()) {
    try {
      l.base = load_document(a.material);
    } catch (const InputError& e) {
      const std::string what = e.what();  // names the file already when the document reader threw
      throw InputError("--material", (what.find(a.material) == std::string::npos ? a.material + ": " : std::string()) + what);
    }
  }
  return l;
}

IndentationGeometry geometry_of(const FitArgs& a) {
  IndentationGeometry g;
  if (a.plate && a.indenter_radius_m > 0)
    throw InputError("--plate", "give --plate or --indenter-radius-m, not both");
  if (a.indenter_radius_m > 0) g.indenter_radius_m = a.indenter_radius_m;
  if (a.object_radius_m.size() == 1) {
    g.object_radius1_m = g.object_radius2_m = a.object_radius_m[0];
  } else if (a.object_radius_m.size() == 2) {
    g.object_radius1_m = a.object_radius_m[0];
    g.object_radius2_m = a.object_radius_m[1];
  }
  for (double r : a.object_radius_m)
    if (!(r > 0)) throw InputError("--object-radius-m", "radii must be > 0 m");
  if (a.indenter_E_Pa > 0) {
    try {
      g.indenter = make_elastic(a.indenter_E_Pa, a.indenter_nu);
    } catch (const std::invalid_argument& e) {
      throw InputError("--indenter-E-Pa", e.what());
    }
  }
  return g;
}

// The base document's object material (the normal fit's output, or any eval/plan input).
std::optional<ElasticMaterial> base_material(const nlohmann::json& base) {
  if (!base.is_object() || !base.contains("object") || !base["object"].is_object() || !base["object"].contains("material"))
    return std::nullopt;
  const nlohmann::json& m = base["object"]["material"];
  if (!m.is_object() || !m.contains("nu") || !m["nu"].is_number())
    throw InputError("--material: object.material", "expected {E_Pa, nu} or {G_Pa, nu}");
  const double nu = m["nu"].get<double>();
  try {
    if (m.contains("E_Pa") && m["E_Pa"].is_number()) return make_elastic(m["E_Pa"].get<double>(), nu);
    if (m.contains("G_Pa") && m["G_Pa"].is_number()) return make_elastic_from_shear(m["G_Pa"].get<double>(), nu);
  } catch (const std::invalid_argument& e) {
    throw InputError("--material: object.material", e.what());
  }
  throw InputError("--material: object.material", "expected {E_Pa, nu} or {G_Pa, nu}");
}

std::optional<double> base_mu(const nlohmann::json& base) {
  if (base.is_object() && base.contains("object") && base["object"].is_object() && base["object"].contains("mu") &&
      base["object"]["mu"].is_number())
    return base["object"]["mu"].get<double>();
  return std::nullopt;
}

void check_preset(const std::string& p) {
  if (!p.empty() && !find_object_preset(p)) {
    std::string names;
    for (const auto& q : object_presets()) names += (names.empty() ? "" : ", ") + q.name;
    throw InputError("--preset", "unknown preset '" + p + "' (known: " + names + ")");
  }
}

void write_outputs(const FitArgs& a, const nlohmann::json& doc, const std::string& what) {
  if (a.out.empty()) return;
  const bool json = a.out.size() >= 5 && a.out.substr(a.out.size() - 5) == ".json";
  const std::string text = json ? doc.dump(2) + "\n"
                                : "# " + what + "\n# written by `softgrasp fit`; the `fit` blocks are provenance, "
                                               "ignored by softgrasp eval/plan.\n" + to_yaml(doc);
  cli::write_file_atomically(a.out, text);
}

void write_plot(const FitArgs& a, const std::string& csv, const PlotSpec& spec) {
  if (a.plot.empty()) return;
  std::string stem = a.plot;
  if (stem.size() > 4 && stem.substr(stem.size() - 4) == ".png") stem = stem.substr(0, stem.size() - 4);
  const std::string csv_path = stem + ".csv";
  cli::write_file_atomically(csv_path, csv);
  plot_csv(csv_path, a.plot, spec);
}

// Checked before any work: the ranges CLI11's checks let NaN through, Poisson's ratios named by
// their option (a --nu of -1 used to surface as "E_Pa must be > 0"), every output writable.
void check_arguments(const FitArgs& a, bool nu_used) {
  if (!(a.confidence >= 0.5 && a.confidence <= 0.999))
    throw InputError("--confidence", strfmt("%g is not a confidence level in [0.5, 0.999] (e.g. 0.95)", a.confidence));
  if (nu_used && !(a.nu > -1.0 && a.nu < 0.5))
    throw InputError("--nu", strfmt("Poisson's ratio %g must lie in (-1, 0.5) (fruit flesh: about 0.3 to 0.49)", a.nu));
  if (!(a.indenter_nu > -1.0 && a.indenter_nu < 0.5))
    throw InputError("--indenter-nu", strfmt("Poisson's ratio %g must lie in (-1, 0.5)", a.indenter_nu));
  if (!a.out.empty()) cli::check_writable(a.out, "--out");
  if (!a.plot.empty()) {
    std::string stem = a.plot;
    if (stem.size() > 4 && stem.substr(stem.size() - 4) == ".png") stem = stem.substr(0, stem.size() - 4);
    cli::check_writable(a.plot, "--plot");
    cli::check_writable(stem + ".csv", "--plot");
  }
}

void add_common(CLI::App* s, FitArgs& a, const char* data_help) {
  s->add_option("DATA", a.data, data_help)->required();
  s->add_option("--columns", a.columns,
                "map the fit's column names to the file's: NAME=HEADER[,NAME=HEADER] (HEADER prefixed by - negates), e.g. "
                "force_N=fz_N or force_N=-fz_N for log2csv wrenches");
  s->add_option("--confidence", a.confidence, "level of the confidence intervals (default 0.95)")->check(CLI::Range(0.5, 0.999));
  s->add_option("--out", a.out, "write the material file (YAML; JSON when it ends in .json)");
  s->add_option("--plot", a.plot, "write a PNG of data against the model (and the CSV behind it, same name .csv)");
  s->add_flag("--json", a.json, "print one JSON document instead of the table");
  s->add_flag("--allow-implausible", a.allow_implausible,
              "fit columns (displacements over 50 mm, forces over 10 kN) or moduli outside their plausible ranges (a warning "
              "each) instead of exit 2");
}

// The data's magnitudes against what a contact experiment on a fruit measures (io/plausibility.hpp):
// millimetres under an `_m` header are a 1000x too large displacement, and a modulus 1e-9 x off.
void check_columns(const FitArgs& a, const Loaded& l, const std::vector<std::pair<std::string, const PlausibleRange*>>& cols) {
  std::vector<Implausible> found;
  for (const auto& [name, range] : cols) {
    if (!csv_has_column(l.table, name, l.map)) continue;
    const Eigen::VectorXd v = csv_column(l.table, name, l.map);
    check_column(name, v.data(), static_cast<long>(v.size()), *range, found);
  }
  enforce_plausible(found, a.allow_implausible, std::cerr);
}

void check_fitted_modulus(const FitArgs& a, const std::string& name, double value_Pa) {
  std::vector<Implausible> found;
  check_range(name + " (fitted)", value_Pa, plausible_modulus(), found);
  for (Implausible& f : found) f.message += ": check the data's units (displacements in m, forces in N)";
  enforce_plausible(found, a.allow_implausible, std::cerr);
}

void add_geometry(CLI::App* s, FitArgs& a) {
  s->add_flag("--plate", a.plate, "the fruit is pressed by a flat plate (default)");
  s->add_option("--indenter-radius-m", a.indenter_radius_m, "... or by a hemisphere of this radius [m]")->check(CLI::PositiveNumber);
  s->add_option("--object-radius-m", a.object_radius_m,
                "the fruit's principal radii of curvature at the contact [m]: one (sphere) or two (elliptical contact); "
                "none: a flat sample")
      ->expected(1, 2);
  s->add_option("--indenter-E-Pa", a.indenter_E_Pa, "a compliant indenter's Young's modulus [Pa] (default: rigid)")
      ->check(CLI::PositiveNumber);
  s->add_option("--indenter-nu", a.indenter_nu, "a compliant indenter's Poisson ratio (default 0.49)");
}

}  // namespace

softgrasp::cli::Command add_fit_command(CLI::App& parent) {
  auto a = std::make_shared<FitArgs>();
  cli::Command c;
  c.file = std::make_shared<std::string>();
  c.app = parent.add_subcommand("fit", "Identify material and friction from experiments; check the contact model");
  c.app->require_subcommand(1);

  CLI::App* normal = c.app->add_subcommand("normal", "Hertz fit of a force-displacement curve: E*, E, G, onset, yield knee");
  add_common(normal, *a, "CSV with displacement_m, force_N (compression positive)");
  add_geometry(normal, *a);
  normal->add_option("--nu", a->nu, "the fruit's Poisson ratio (default 0.35)");
  normal->add_option("--max-displacement-m", a->max_displacement_m, "fit only rows with displacement <= this [m]");
  normal->add_flag("--no-trim", a->no_trim, "fit the rows past a yield knee too (they are reported either way)");
  normal->add_option("--preset", a->preset, "object preset whose shape the material file uses (e.g. apple)");
  normal->add_option("--material", a->material, "base document to update (an earlier fit's output or an eval/plan input)");

  CLI::App* tang = c.app->add_subcommand("tangential", "Preload then tangential displacement to slip: G*, k_t, mu");
  add_common(tang, *a, "CSV with normal_force_N, tangential_displacement_m, tangential_force_N [, normal_displacement_m]");
  add_geometry(tang, *a);
  CLI::Option* nu_t = tang->add_option("--nu", a->nu, "the fruit's Poisson ratio (default: --material's, else 0.35)");
  tang->add_option("--E-star-Pa", a->E_star_Pa, "E* of the same contact (the normal fit's), for a and the consistency check")
      ->check(CLI::PositiveNumber);
  tang->add_option("--material", a->material, "the normal fit's material file (E*, and the base document updated in --out)");
  tang->add_option("--preset", a->preset, "object preset whose shape the material file uses");

  CLI::App* path = c.app->add_subcommand("path", "A recorded normal+tangential load path against the contact model");
  add_common(path, *a, "CSV with normal_displacement_m, tangential_displacement_m, normal_force_N, tangential_force_N "
                       "[, t_s, segment]");
  add_geometry(path, *a);
  path->add_option("--material", a->material, "material file (or eval/plan input) giving E, nu and mu");
  path->add_option("--E-star-Pa", a->E_star_Pa, "effective modulus (overrides --material)")->check(CLI::PositiveNumber);
  path->add_option("--G-star-Pa", a->G_star_Pa, "effective tangential modulus (overrides --material)")->check(CLI::PositiveNumber);
  path->add_option("--mu", a->mu, "friction coefficient (overrides --material)")->check(CLI::NonNegativeNumber);
  path->add_option("--tolerance", a->tolerance, "largest relative RMS residual of a segment for the model to hold (default 0.15)")
      ->check(CLI::PositiveNumber);

  CLI::App* tip = c.app->add_subcommand("fingertip", "Xydas-Kao power law a = c N^gamma of a soft fingertip");
  add_common(tip, *a, "CSV with contact_radius_m, normal_force_N");
  tip->add_option("--fingertip-radius-m", a->fingertip_radius_m, "hemisphere radius [m]: also gives its Hertz modulus")
      ->check(CLI::PositiveNumber);
  CLI::Option* nu_f = tip->add_option("--nu", a->nu, "the fingertip's Poisson ratio (default 0.49)");
  tip->add_option("--material", a->material, "base document to update");

  c.run = [a, file = c.file, normal, tang, path, tip, nu_t, nu_f]() -> int {
    *file = a->data;
    check_arguments(*a, normal->parsed() || nu_t->count() > 0 || nu_f->count() > 0);
    if (normal->parsed()) {
      check_preset(a->preset);
      const Loaded l = load(*a, {"displacement_m", "force_N"});
      const IndentationGeometry geo = geometry_of(*a);
      NormalFitOptions o;
      o.nu = a->nu;
      o.max_displacement_m = a->max_displacement_m;
      o.trim_at_knee = !a->no_trim;
      o.confidence = a->confidence;
      check_columns(*a, l, {{"displacement_m", &plausible_contact_travel()}, {"force_N", &plausible_contact_force()}});
      const Eigen::VectorXd d = csv_column(l.table, "displacement_m", l.map), F = csv_column(l.table, "force_N", l.map);
      const NormalFit fit = fit_normal(d, F, geo, o);
      check_fitted_modulus(*a, "E_Pa", fit.E_Pa.value);
      const nlohmann::json block = normal_fit_json(fit, geo, o.nu, l.prov);
      const nlohmann::json doc = material_document(l.base, "object", "normal", block,
                                                   make_elastic(fit.E_Pa.value, o.nu), std::nullopt, a->preset);
      write_outputs(*a, doc, "fruit material from the normal (Hertz) fit of " + a->data);
      Eigen::VectorXd used(d.size());
      for (Eigen::Index i = 0; i < d.size(); ++i) used[i] = fit.used[static_cast<size_t>(i)];
      write_plot(*a, csv_text({"displacement_m", "force_N", "model_force_N", "residual_N", "fitted"},
                              {d, F, fit.model_force_N, fit.model_force_N - F, used}),
                 PlotSpec{"Hertz fit: " + a->data, "displacement_m", "displacement (m)",
                          {{"force against displacement", "force (N)", {"model_force_N"}, {"force_N"}},
                           {"residual", "model - data (N)", {}, {"residual_N"}}}});
      cli::print(a->json ? block.dump(2) + "\n" : normal_fit_table(fit, l.prov));
      return cli::kExitOk;
    }
    if (tang->parsed()) {
      check_preset(a->preset);
      const Loaded l = load(*a, {"normal_force_N", "tangential_displacement_m", "tangential_force_N", "normal_displacement_m"});
      const IndentationGeometry geo = geometry_of(*a);
      TangentialFitOptions o;
      o.confidence = a->confidence;
      const std::optional<ElasticMaterial> bm = base_material(l.base);
      o.nu = nu_t->count() > 0 ? a->nu : (bm ? bm->nu : 0.35);
      if (a->E_star_Pa > 0) o.E_star_Pa = a->E_star_Pa;
      else if (bm) o.E_star_Pa = effective_modulus_Pa(*bm, geo.indenter);
      check_columns(*a, l, {{"normal_force_N", &plausible_contact_force()}, {"tangential_force_N", &plausible_contact_force()},
                            {"tangential_displacement_m", &plausible_contact_travel()},
                            {"normal_displacement_m", &plausible_contact_travel()}});
      const Eigen::VectorXd P = csv_column(l.table, "normal_force_N", l.map);
      const Eigen::VectorXd dt = csv_column(l.table, "tangential_displacement_m", l.map);
      const Eigen::VectorXd Q = csv_column(l.table, "tangential_force_N", l.map);
      const Eigen::VectorXd dn = csv_has_column(l.table, "normal_displacement_m", l.map)
                                     ? csv_column(l.table, "normal_displacement_m", l.map)
                                     : Eigen::VectorXd();
      const TangentialFit fit = fit_tangential(P, dt, Q, dn, geo, o);
      if (fit.contact_radius_known) check_fitted_modulus(*a, "G_Pa", fit.G_Pa.value);
      const nlohmann::json block = tangential_fit_json(fit, geo, o.nu, l.prov);
      // The material: the base's (the normal fit) when there is one, else E = 2 G (1 + nu).
      std::optional<ElasticMaterial> mat;
      if (!bm && fit.contact_radius_known && fit.G_Pa.value > 0) mat = make_elastic_from_shear(fit.G_Pa.value, o.nu);
      const nlohmann::json doc = material_document(l.base, "object", "tangential", block, mat, fit.mu.value, a->preset);
      write_outputs(*a, doc, "friction (and tangential stiffness) from the tangential fit of " + a->data);
      write_plot(*a, csv_text({"tangential_displacement_m", "tangential_force_N", "model_tangential_force_N", "normal_force_N"},
                              {dt, Q, fit.model_force_N, P}),
                 PlotSpec{"Tangential fit: " + a->data, "tangential_displacement_m", "tangential displacement (m)",
                          {{"tangential force", "force (N)", {"model_tangential_force_N"}, {"tangential_force_N"}},
                           {"normal preload", "force (N)", {}, {"normal_force_N"}}}});
      cli::print(a->json ? block.dump(2) + "\n" : tangential_fit_table(fit, l.prov));
      return cli::kExitOk;
    }
    if (path->parsed()) {
      const Loaded l = load(*a, {"t_s", "normal_displacement_m", "tangential_displacement_m", "normal_force_N",
                                 "tangential_force_N", "segment"});
      const IndentationGeometry geo = geometry_of(*a);
      const std::optional<ElasticMaterial> bm = base_material(l.base);
      PathModel m;
      if (bm) {
        m.E_star_Pa = effective_modulus_Pa(*bm, geo.indenter);
        m.G_star_Pa = effective_shear_modulus_Pa(*bm, geo.indenter);
      }
      if (a->E_star_Pa > 0) m.E_star_Pa = a->E_star_Pa;
      if (a->G_star_Pa > 0) m.G_star_Pa = a->G_star_Pa;
      const std::optional<double> bmu = base_mu(l.base);
      m.mu = a->mu >= 0 ? a->mu : (bmu ? *bmu : -1.0);
      if (!(m.E_star_Pa > 0) || !std::isfinite(m.E_star_Pa))
        throw InputError("--material", "the model needs E*: give --material FILE (with object.material) or --E-star-Pa");
      if (!(m.G_star_Pa > 0) || !std::isfinite(m.G_star_Pa))
        throw InputError("--material", "the model needs G*: give --material FILE (with object.material) or --G-star-Pa");
      if (m.mu < 0) throw InputError("--mu", "the model needs the friction coefficient: --mu or object.mu in --material");
      check_columns(*a, l, {{"normal_displacement_m", &plausible_contact_travel()},
                            {"tangential_displacement_m", &plausible_contact_travel()},
                            {"normal_force_N", &plausible_contact_force()}, {"tangential_force_N", &plausible_contact_force()}});
      const Eigen::VectorXd dn = csv_column(l.table, "normal_displacement_m", l.map);
      const Eigen::VectorXd dt = csv_column(l.table, "tangential_displacement_m", l.map);
      const Eigen::VectorXd Pn = csv_column(l.table, "normal_force_N", l.map);
      const Eigen::VectorXd Q = csv_column(l.table, "tangential_force_N", l.map);
      const Eigen::VectorXd seg = csv_has_column(l.table, "segment", l.map) ? csv_column(l.table, "segment", l.map)
                                                                             : Eigen::VectorXd();
      Eigen::VectorXd t;
      if (csv_has_column(l.table, "t_s", l.map)) {
        t = csv_column(l.table, "t_s", l.map);
      } else {
        t = Eigen::VectorXd::LinSpaced(dn.size(), 1.0, static_cast<double>(dn.size()));
      }
      const PathCheck pc = check_path(m, geo, dn, dt, Pn, Q, seg, a->tolerance);
      const nlohmann::json block = path_check_json(pc, m, geo, l.prov);
      if (!a->out.empty()) {
        write_outputs(*a, material_document(l.base, "object", "path", block, std::nullopt, std::nullopt, ""),
                      "load-path check of " + a->data);
      }
      const std::string x = csv_has_column(l.table, "t_s", l.map) ? "t_s" : "row";
      write_plot(*a, csv_text({x, "normal_force_N", "model_normal_force_N", "tangential_force_N", "model_tangential_force_N"},
                              {t, Pn, pc.model_normal_N, Q, pc.model_tangential_N}),
                 PlotSpec{"Load path: " + a->data, x, x == "t_s" ? "time (s)" : "row",
                          {{"normal force", "force (N)", {"model_normal_force_N"}, {"normal_force_N"}},
                           {"tangential force", "force (N)", {"model_tangential_force_N"}, {"tangential_force_N"}}}});
      cli::print(a->json ? block.dump(2) + "\n" : path_check_table(pc, m, l.prov));
      return pc.pass ? cli::kExitOk : cli::kExitInfeasible;
    }
    if (tip->parsed()) {
      const Loaded l = load(*a, {"contact_radius_m", "normal_force_N"});
      PowerLawFitOptions o;
      o.confidence = a->confidence;
      o.nu = nu_f->count() > 0 ? a->nu : 0.49;
      if (a->fingertip_radius_m > 0) o.fingertip_radius_m = a->fingertip_radius_m;
      check_columns(*a, l, {{"contact_radius_m", &plausible_contact_radius()}, {"normal_force_N", &plausible_contact_force()}});
      const Eigen::VectorXd r = csv_column(l.table, "contact_radius_m", l.map);
      const Eigen::VectorXd N = csv_column(l.table, "normal_force_N", l.map);
      const PowerLawFit fit = fit_power_law(r, N, o);
      const nlohmann::json block = power_law_json(fit, o, l.prov);
      std::optional<ElasticMaterial> mat;
      if (fit.E_Pa) mat = make_elastic(fit.E_Pa->value, o.nu);
      nlohmann::json doc = material_document(l.base, "fingertip", "fingertip", block, mat, std::nullopt, "");
      if (o.fingertip_radius_m) doc["fingertip"]["radius_m"] = *o.fingertip_radius_m;
      write_outputs(*a, doc, "soft fingertip calibration from " + a->data);
      write_plot(*a, csv_text({"normal_force_N", "contact_radius_m", "model_contact_radius_m"}, {N, r, fit.model_radius_m}),
                 PlotSpec{"Fingertip power law: " + a->data, "normal_force_N", "normal force (N)",
                          {{"contact radius", "radius (m)", {"model_contact_radius_m"}, {"contact_radius_m"}}}});
      cli::print(a->json ? block.dump(2) + "\n" : power_law_table(fit, l.prov));
      return cli::kExitOk;
    }
    return cli::kExitBadInput;
  };
  add_fit_shape_subcommand(*c.app, c);  // `fit shape` (sub_fit_shape.cpp: mesh/superquadric_fit.hpp)
  return c;
}
