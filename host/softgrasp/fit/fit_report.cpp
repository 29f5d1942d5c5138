#include "softgrasp/fit/fit_report.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "softgrasp/common/error.hpp"
#include "softgrasp/io/format.hpp"
#include "softgrasp/io/build_info.hpp"

namespace softgrasp {
namespace {

std::string g(double v) { return format_number("%.6g", v); }
std::string pm(const ParamEstimate& p) {
  return g(p.value) + "  [" + g(p.ci_low) + ", " + g(p.ci_high) + "]";
}

nlohmann::json base_block(const std::string& kind, const FitProvenance& p) {
  nlohmann::json j;
  j["format"] = "softgrasp-fit/1";
  j["softgrasp"] = build_info_json();
  j["kind"] = kind;
  j["data"] = {{"file", p.data_file}, {"rows", p.rows}, {"columns", p.columns}};
  if (!p.command.empty()) j["command"] = p.command;
  j["confidence"] = p.confidence;
  return j;
}

void emit(YAML::Emitter& e, const nlohmann::json& j) {
  if (j.is_object()) {
    // The readable values first, the provenance block (`fit`) last.
    e << YAML::BeginMap;
    for (int pass = 0; pass < 2; ++pass)
      for (auto it = j.begin(); it != j.end(); ++it) {
        if ((it.key() == "fit") != (pass == 1)) continue;
        e << YAML::Key << it.key() << YAML::Value;
        emit(e, it.value());
      }
    e << YAML::EndMap;
  } else if (j.is_array()) {
    bool scalars = true;
    for (const auto& x : j) scalars = scalars && !x.is_structured();
    e << (scalars ? YAML::Flow : YAML::Block) << YAML::BeginSeq;
    for (const auto& x : j) emit(e, x);
    e << YAML::EndSeq;
  } else if (j.is_string()) {
    e << j.get<std::string>();
  } else if (j.is_boolean()) {
    e << j.get<bool>();
  } else if (j.is_number_integer() || j.is_number_unsigned()) {
    e << j.get<long long>();
  } else if (j.is_number()) {
    e << j.get<double>();
  } else {
    e << YAML::Null;
  }
}

std::string warnings_text(const std::vector<std::string>& w) {
  std::string s;
  for (const auto& x : w) s += "warning: " + x + "\n";
  return s;
}

}  // namespace

nlohmann::json param_json(const ParamEstimate& p) {
  return {{"value", json_number(p.value)}, {"std_error", json_number(p.std_error)},
          {"ci", {json_number(p.ci_low), json_number(p.ci_high)}}};
}

nlohmann::json geometry_json(const IndentationGeometry& geo) {
  nlohmann::json j;
  j["indenter"] = std::isinf(geo.indenter_radius_m) ? nlohmann::json("plate") : nlohmann::json("hemisphere");
  j["indenter_radius_m"] = json_number(geo.indenter_radius_m);
  j["object_radii_m"] = {json_number(geo.object_radius1_m), json_number(geo.object_radius2_m)};
  if (geo.indenter.rigid()) j["indenter_material"] = "rigid";
  else j["indenter_material"] = {{"E_Pa", geo.indenter.E_Pa}, {"nu", geo.indenter.nu}};
  return j;
}

nlohmann::json stats_json(const FitStatistics& s) {
  return {{"n", s.n}, {"params", s.n_params}, {"rmse", json_number(s.rmse)}, {"s", json_number(s.s)},
          {"r2", json_number(s.r2)}};
}

nlohmann::json normal_fit_json(const NormalFit& f, const IndentationGeometry& geo, double nu, const FitProvenance& p) {
  nlohmann::json j = base_block("normal", p);
  j["data"]["rows_used"] = f.rows_used;
  j["data"]["rows_unloading"] = f.rows_unloading;
  j["geometry"] = geometry_json(geo);
  j["model"] = "F = E* kappa (d - d0)^(3/2) (Hertz, proposal A.5)";
  j["kappa_m0_5"] = f.kappa;
  j["nu_assumed"] = nu;
  j["E_star_Pa"] = param_json(f.E_star_Pa);
  j["onset_m"] = param_json(f.onset_m);
  j["E_Pa"] = param_json(f.E_Pa);
  j["G_Pa"] = param_json(f.G_Pa);
  j["exponent"] = param_json(f.exponent);
  j["stats"] = stats_json(f.stats);
  j["force_offset_N"] = f.force_offset_N;
  if (f.knee)
    j["yield_knee"] = {{"row", f.knee->row + 1}, {"displacement_m", f.knee->displacement_m}, {"force_N", f.knee->force_N},
                       {"local_exponent", f.knee->local_exponent}};
  else
    j["yield_knee"] = nullptr;
  j["warnings"] = f.warnings;
  return j;
}

nlohmann::json tangential_fit_json(const TangentialFit& f, const IndentationGeometry& geo, double nu,
                                   const FitProvenance& p) {
  nlohmann::json j = base_block("tangential", p);
  j["data"]["rows_used"] = f.stats.n;
  j["geometry"] = geometry_json(geo);
  j["model"] = "Cattaneo-Mindlin partial slip at the preload, k_t = 8 G* a";
  j["nu_assumed"] = nu;
  j["preload_N"] = f.preload_N;
  j["kt_N_per_m"] = param_json(f.kt_N_per_m);
  if (f.contact_radius_known) {
    j["contact_radius_m"] = f.contact_radius_m;
    j["G_star_Pa"] = param_json(f.G_star_Pa);
    j["G_Pa"] = param_json(f.G_Pa);
  }
  j["mu"] = param_json(f.mu);
  j["slip"] = {{"row", f.slip_row + 1}, {"peak_row", f.peak_row + 1}, {"mu_at_onset", f.mu_slip},
               {"mu_at_onset_std_error", f.mu_slip_std},
               {"mu_kinetic", f.mu_kinetic ? nlohmann::json(*f.mu_kinetic) : nlohmann::json(nullptr)}};
  j["noise_N"] = f.noise_N;
  if (f.G_star_ratio) j["G_star_fitted_over_predicted"] = param_json(*f.G_star_ratio);
  if (f.implied_nu) j["nu_implied"] = param_json(*f.implied_nu);
  j["stats"] = stats_json(f.stats);
  j["warnings"] = f.warnings;
  return j;
}

nlohmann::json path_check_json(const PathCheck& c, const PathModel& m, const IndentationGeometry& geo,
                               const FitProvenance& p) {
  nlohmann::json j = base_block("path", p);
  j["geometry"] = geometry_json(geo);
  j["model"] = {{"E_star_Pa", m.E_star_Pa}, {"G_star_Pa", m.G_star_Pa}, {"mu", m.mu},
                {"law", "Hertz normal, incremental Mindlin tangential (Walton on proportional paths), Coulomb bound"}};
  j["tolerance"] = c.tolerance;
  j["pass"] = c.pass;
  j["rel_rms_normal"] = c.rel_rms_normal;
  j["rel_rms_tangential"] = c.rel_rms_tangential;
  j["worst_rel_rms"] = c.worst_rel_rms;
  nlohmann::json segs = nlohmann::json::array();
  for (const PathSegment& s : c.segments) {
    segs.push_back({{"label", s.label}, {"first_row", s.first_row + 1}, {"last_row", s.last_row + 1},
                    {"normal", {{"rms_N", s.rms_normal_N}, {"mean_N", s.mean_normal_N}, {"max_N", s.max_normal_N},
                                {"rel_rms", s.rel_rms_normal}}},
                    {"tangential", {{"rms_N", s.rms_tangential_N}, {"mean_N", s.mean_tangential_N},
                                    {"max_N", s.max_tangential_N}, {"rel_rms", s.rel_rms_tangential}}}});
  }
  j["segments"] = segs;
  return j;
}

nlohmann::json power_law_json(const PowerLawFit& f, const PowerLawFitOptions& o, const FitProvenance& p) {
  nlohmann::json j = base_block("fingertip", p);
  j["model"] = "a = c N^gamma (Xydas-Kao), least squares on ln a";
  j["gamma"] = param_json(f.gamma);
  j["c_m_per_N_gamma"] = param_json(f.c);
  j["stats_log"] = stats_json(f.stats);
  if (o.fingertip_radius_m) {
    j["fingertip_radius_m"] = *o.fingertip_radius_m;
    j["nu_assumed"] = o.nu;
    j["hertz"] = {{"E_star_Pa", param_json(*f.E_star_Pa)}, {"E_Pa", param_json(*f.E_Pa)},
                  {"note", "gamma fixed at 1/3, hemisphere on a rigid flat"}};
  }
  j["warnings"] = f.warnings;
  return j;
}

nlohmann::json material_document(nlohmann::json base, const std::string& section, const std::string& kind,
                                 const nlohmann::json& fit_block, const std::optional<ElasticMaterial>& material,
                                 const std::optional<double>& mu, const std::string& preset) {
  if (base.is_null()) base = nlohmann::json::object();
  if (!base.is_object()) throw InputError("--material", "the base document is not a mapping");
  nlohmann::json& sec = base[section];
  if (sec.is_null()) sec = nlohmann::json::object();
  if (!sec.is_object()) throw InputError("--material", "'" + section + "' in the base document is not a mapping");
  if (!preset.empty()) {
    sec.erase("superquadric");
    sec["preset"] = preset;
  }
  if (material) sec["material"] = {{"E_Pa", material->E_Pa}, {"nu", material->nu}};
  if (mu) sec["mu"] = *mu;
  if (!sec.contains("fit") || !sec["fit"].is_object()) sec["fit"] = nlohmann::json::object();
  sec["fit"][kind] = fit_block;
  return base;
}

std::string to_yaml(const nlohmann::json& doc) {
  YAML::Emitter e;
  e.SetDoublePrecision(10);
  emit(e, doc);
  return std::string(e.c_str()) + "\n";
}

std::string normal_fit_table(const NormalFit& f, const FitProvenance& p) {
  std::ostringstream o;
  o << "softgrasp fit normal: " << p.data_file << " (" << f.rows_used << " of " << p.rows << " rows fitted, "
    << static_cast<int>(100 * p.confidence + 0.5) << " % intervals)\n";
  o << "  E*        " << pm(f.E_star_Pa) << " Pa\n";
  o << "  onset d0  " << pm(f.onset_m) << " m\n";
  o << "  E         " << pm(f.E_Pa) << " Pa\n";
  o << "  G         " << pm(f.G_Pa) << " Pa\n";
  o << "  exponent  " << pm(f.exponent) << " (Hertz: 1.5)\n";
  o << "  R^2 " << format_number("%.6f", f.stats.r2) << ", RMSE " << g(f.stats.rmse) << " N\n";
  if (f.knee) o << "  yield knee at data row " << f.knee->row + 1 << ": d = " << g(f.knee->displacement_m) << " m, F = " << g(f.knee->force_N) << " N\n";
  return o.str() + warnings_text(f.warnings);
}

std::string tangential_fit_table(const TangentialFit& f, const FitProvenance& p) {
  std::ostringstream o;
  o << "softgrasp fit tangential: " << p.data_file << " (" << f.stats.n << " rows up to slip, preload "
    << g(f.preload_N) << " N, " << static_cast<int>(100 * p.confidence + 0.5) << " % intervals)\n";
  o << "  k_t       " << pm(f.kt_N_per_m) << " N/m (Mindlin, at the preload)\n";
  if (f.contact_radius_known) {
    o << "  a         " << g(f.contact_radius_m) << " m\n";
    o << "  G*        " << pm(f.G_star_Pa) << " Pa\n";
    o << "  G         " << pm(f.G_Pa) << " Pa\n";
  }
  o << "  mu        " << pm(f.mu) << " (partial-slip fit)\n";
  o << "  slip at data row " << f.slip_row + 1 << ": mu = " << g(f.mu_slip) << " +- " << g(f.mu_slip_std)
    << (f.mu_kinetic ? ", kinetic " + g(*f.mu_kinetic) : std::string()) << "\n";
  if (f.G_star_ratio) o << "  G* fitted / predicted by the normal fit  " << pm(*f.G_star_ratio) << "\n";
  if (f.implied_nu) o << "  nu implied by E* and G*  " << pm(*f.implied_nu) << "\n";
  o << "  R^2 " << format_number("%.6f", f.stats.r2) << ", RMSE " << g(f.stats.rmse) << " N\n";
  return o.str() + warnings_text(f.warnings);
}

std::string path_check_table(const PathCheck& c, const PathModel& m, const FitProvenance& p) {
  std::ostringstream o;
  o << "softgrasp fit path: " << p.data_file << " against E* = " << g(m.E_star_Pa) << " Pa, G* = " << g(m.G_star_Pa)
    << " Pa, mu = " << g(m.mu) << "\n";
  char line[256];
  std::snprintf(line, sizeof line, "  %-16s %11s  %10s %10s %9s  %10s %10s %9s\n", "segment", "rows", "rms Fn", "mean Fn",
                "rel", "rms Ft", "mean Ft", "rel");
  o << line;
  for (const PathSegment& s : c.segments) {
    const std::string rows = std::to_string(s.first_row + 1) + "-" + std::to_string(s.last_row + 1);
    std::snprintf(line, sizeof line, "  %-16s %11s  %10.4g %10.4g %9.4f  %10.4g %10.4g %9.4f\n", s.label.c_str(),
                  rows.c_str(), s.rms_normal_N, s.mean_normal_N, s.rel_rms_normal, s.rms_tangential_N,
                  s.mean_tangential_N, s.rel_rms_tangential);
    o << line;
  }
  o << "  residuals are model - measured [N]; rel = RMS / largest measured force of that kind\n";
  o << "  worst relative RMS " << format_number("%.4f", c.worst_rel_rms) << (c.pass ? " <= " : " > ") << "tolerance "
    << g(c.tolerance) << ": " << (c.pass ? "the model holds" : "the model does NOT hold on this path") << "\n";
  return o.str();
}

std::string power_law_table(const PowerLawFit& f, const FitProvenance& p) {
  std::ostringstream o;
  o << "softgrasp fit fingertip: " << p.data_file << " (" << f.stats.n << " rows, "
    << static_cast<int>(100 * p.confidence + 0.5) << " % intervals)\n";
  o << "  a = c N^gamma\n";
  o << "  gamma     " << pm(f.gamma) << " (Hertz: 1/3)\n";
  o << "  c         " << pm(f.c) << " m N^-gamma\n";
  o << "  R^2 (log) " << format_number("%.6f", f.stats.r2) << "\n";
  if (f.E_star_Pa) {
    o << "  Hertz (gamma = 1/3): E* " << pm(*f.E_star_Pa) << " Pa, E " << pm(*f.E_Pa) << " Pa\n";
  }
  return o.str() + warnings_text(f.warnings);
}

std::string csv_text(const std::vector<std::string>& header, const std::vector<Eigen::VectorXd>& columns) {
  std::ostringstream o;
  for (size_t c = 0; c < header.size(); ++c) o << (c ? "," : "") << header[c];
  o << "\n";
  const Eigen::Index n = columns.empty() ? 0 : columns[0].size();
  char b[40];
  for (Eigen::Index i = 0; i < n; ++i) {
    for (size_t c = 0; c < columns.size(); ++c) {
      if (c) o << ",";
      const double v = columns[c][i];
      if (std::isfinite(v)) {
        std::snprintf(b, sizeof b, "%.10g", v);
        o << b;
      }
    }
    o << "\n";
  }
  return o.str();
}

}  // namespace softgrasp
