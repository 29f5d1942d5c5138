// softgrasp fit shape: see sub_fit_shape.hpp and README "Meshes, scans and composite objects".
#include "sub_fit_shape.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <vector>

#include "softgrasp/common/error.hpp"
#include "softgrasp/fit/fit_report.hpp"
#include "softgrasp/io/plausibility.hpp"
#include "softgrasp/io/presets.hpp"
#include "softgrasp/mesh/mesh_file.hpp"
#include "softgrasp/mesh/superquadric_fit.hpp"

namespace {

struct ShapeArgs {
  std::string scan, units, out, like;
  double mass_kg = 0, mu = -1;
  std::vector<double> up;
  bool json = false, allow_implausible = false;
};

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

int run_fit_shape(const ShapeArgs& a) {
  using namespace softgrasp;
  if (a.units.empty()) throw InputError("--units", "missing: say what the scan's numbers are, m or mm");
  if (!a.out.empty()) cli::check_writable(a.out, "--out");
  double scale = 1;
  try {
    scale = unit_scale_m(a.units);
  } catch (const std::invalid_argument& e) {
    throw InputError("--units", e.what());
  }
  const ObjectPreset* like = nullptr;
  if (!a.like.empty()) {
    like = find_object_preset(a.like);
    if (!like) throw InputError("--like", "unknown preset '" + a.like + "' (`softgrasp presets` lists them)");
  }
  TriangleMesh m;
  try {
    m = read_mesh_file(a.scan, scale);
  } catch (const std::invalid_argument& e) {
    throw InputError("", e.what());
  }
  ShapeFitOptions fo;
  if (!a.up.empty()) {
    for (int i = 0; i < 3; ++i) fo.up_scan[i] = a.up[static_cast<size_t>(i)];
    if (!fo.up_scan.allFinite() || !(fo.up_scan.norm() > 0))
      throw InputError("--up", "expected a non-zero direction X,Y,Z in the scan's coordinates (the stem end), e.g. 0,0,1");
  }
  ShapeFit fit;
  try {
    fit = fit_superquadric(m.vertices_m, fo);
  } catch (const std::invalid_argument& e) {
    throw InputError("", e.what());
  }
  const Superquadric& sq = fit.shape;
  // A scan in millimetres read with --units m is a 40 m pepper (io/plausibility.hpp).
  std::vector<Implausible> found;
  for (int i = 0; i < 3; ++i)
    check_range("superquadric.semi_axes_m[" + std::to_string(i) + "]", sq.semi_axes_m[i], plausible_semi_axis(), found);
  for (Implausible& f : found) f.message += " (--units " + a.units + ")";
  enforce_plausible(found, a.allow_implausible, std::cerr);
  nlohmann::json obj;
  std::string name = a.scan.substr(a.scan.find_last_of('/') == std::string::npos ? 0 : a.scan.find_last_of('/') + 1);
  name = name.substr(0, name.find_last_of('.'));
  obj["name"] = name;
  obj["superquadric"] = {{"semi_axes_m", vec(sq.semi_axes_m)}, {"exponents", {sq.e1, sq.e2}}};
  if (like) {
    obj["material"] = {{"E_Pa", like->material.E_Pa}, {"nu", like->material.nu}};
    obj["density_kg_m3"] = like->mass_kg / volume_m3(like->shape);  // the preset's density, the fitted volume
    obj["mu"] = like->mu;
    nlohmann::json d = nlohmann::json::object();
    if (std::isfinite(like->damage.max_pressure_Pa)) d["max_pressure_Pa"] = like->damage.max_pressure_Pa;
    if (std::isfinite(like->damage.max_normal_force_N)) d["max_normal_force_N"] = like->damage.max_normal_force_N;
    if (!d.empty()) obj["damage"] = d;
  }
  if (a.mass_kg > 0) {
    obj.erase("density_kg_m3");
    obj["mass_kg"] = a.mass_kg;
  }
  if (a.mu >= 0) obj["mu"] = a.mu;
  nlohmann::json axes = nlohmann::json::array();
  for (int c = 0; c < 3; ++c) axes.push_back(vec(fit.R_scan_object.col(c)));
  const nlohmann::json report = {{"source", a.scan},
                                 {"units", a.units},
                                 {"points", fit.points},
                                 {"triangles", m.triangles.size()},
                                 {"rms_residual_m", fit.rms_residual_m},
                                 {"max_residual_m", fit.max_residual_m},
                                 {"converged", fit.converged},
                                 {"iterations", fit.iterations},
                                 {"position_m", vec(fit.t_scan_m)},
                                 {"axes", axes},
                                 {"z_towards", a.up.empty() ? "the scan's largest z component positive" : "--up"}};
  obj["fit"] = {{"shape", report}};
  if (!a.out.empty()) {
    std::ostringstream s;
    s << "# softgrasp fit shape: superquadric least-squares fit (radial distance) of " << a.scan << "\n"
      << "# " << fit.points << " points, rms residual " << fit.rms_residual_m << " m, max " << fit.max_residual_m << " m\n"
      << "# fit.shape.position_m / axes: the object frame in the scan's coordinates (axes = columns of R)\n";
    const bool json = a.out.size() >= 5 && a.out.substr(a.out.size() - 5) == ".json";
    if (json) s.str("");  // JSON has no comments: the provenance is in fit.shape
    s << (json ? nlohmann::json({{"object", obj}}).dump(2) + "\n" : to_yaml(nlohmann::json({{"object", obj}})));
    softgrasp::cli::write_file_atomically(a.out, s.str());
  }
  if (a.json) {
    softgrasp::cli::print(nlohmann::json({{"object", obj}}).dump(2) + "\n");
  } else {
    char b[600];
    std::snprintf(b, sizeof b,
                  "fit shape  %s: %d points (%zu triangles), units %s\n"
                  "superquadric semi-axes %.5g %.5g %.5g m, exponents e1 %.4g e2 %.4g\n"
                  "residual   rms %.4g m, max %.4g m (radial distance)%s\n"
                  "frame      origin (%.5g, %.5g, %.5g) m in the scan, z axis (%.4f, %.4f, %.4f)\n",
                  a.scan.c_str(), fit.points, m.triangles.size(), a.units.c_str(), sq.semi_axes_m.x(), sq.semi_axes_m.y(),
                  sq.semi_axes_m.z(), sq.e1, sq.e2, fit.rms_residual_m, fit.max_residual_m,
                  fit.converged ? "" : " [not converged]", fit.t_scan_m.x(), fit.t_scan_m.y(), fit.t_scan_m.z(),
                  fit.R_scan_object(0, 2), fit.R_scan_object(1, 2), fit.R_scan_object(2, 2));
    std::string text = b;
    if (!a.up.empty()) {
      std::snprintf(b, sizeof b, "           z towards --up: %.3g degrees from it%s\n", fit.up_angle_deg,
                    fit.up_angle_deg > 60 ? " (the fitted axis is far from --up: the stem end may not be at +z)" : "");
      text += b;
    }
    if (!a.out.empty()) text += "object     written to " + a.out + (like ? "" : " (add material, mass and mu, or use --like PRESET)") + "\n";
    softgrasp::cli::print(text);
  }
  return softgrasp::cli::kExitOk;
}

}  // namespace

void add_fit_shape_subcommand(CLI::App& fit, softgrasp::cli::Command& command) {
  auto a = std::make_shared<ShapeArgs>();
  CLI::App* s = fit.add_subcommand("shape", "Superquadric fitted to a scan (OBJ, STL, PLY mesh or point cloud): an object file");
  s->add_option("SCAN", a->scan, "the scan: OBJ, STL or PLY, mesh or point cloud")->required();
  s->add_option("--units", a->units, "the scan's length unit: m or mm (required)");
  s->add_option("--out", a->out, "write the object as a plan/eval input to this file (YAML; JSON when it ends in .json)");
  s->add_option("--like", a->like, "copy material, density, friction and damage from this object preset (e.g. sweet_pepper)");
  s->add_option("--mass-kg", a->mass_kg, "the object's mass [kg]")->check(CLI::PositiveNumber);
  s->add_option("--mu", a->mu, "friction coefficient")->check(CLI::NonNegativeNumber);
  s->add_option("--up", a->up, "the object's +z side (the stem end) as a direction X,Y,Z in the scan's coordinates "
                               "(default: the fitted axis's largest scan component positive, a scan taken stem up)")
      ->delimiter(',')->expected(3);
  s->add_flag("--json", a->json, "print the object document as JSON instead of the summary");
  s->add_flag("--allow-implausible", a->allow_implausible,
              "write a fit whose size is outside 5 mm .. 1 m (a warning) instead of exit 2 (usually --units is wrong)");
  auto inner = command.run;
  auto file = command.file;
  command.run = [s, a, inner, file]() -> int {
    if (s->parsed()) {
      if (file) *file = a->scan;
      return run_fit_shape(*a);
    }
    return inner();
  };
}
