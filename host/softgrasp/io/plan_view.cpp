#include "softgrasp/io/plan_view.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "softgrasp/io/plan_view_page.hpp"

namespace softgrasp {
namespace {

constexpr double kPi = 3.14159265358979323846;

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// |f_t| / (mu fn) of force f on the object at a contact pushing along n (0 without friction or force).
double friction_use(const Eigen::Vector3d& f, const Eigen::Vector3d& push_n, double mu) {
  const double fn = f.dot(push_n), ft = (f - fn * push_n).norm();
  if (fn <= 0) return ft > 0 ? kInf : 0;
  return mu > 0 ? ft / (mu * fn) : (ft > 0 ? kInf : 0);
}

// JSON has no infinity: a large finite stand-in the page prints as is.
double finite(double x) { return std::isfinite(x) ? x : 1e9; }

}  // namespace

std::string plan_view_html(const PlanSetup& setup, const Plan& plan) {
  const std::shared_ptr<const Surface> surf = object_surface(setup.problem.object);
  const SurfaceTriangles st = surf->triangles();
  nlohmann::json verts = nlohmann::json::array(), tris = nlohmann::json::array();
  for (const auto& v : st.vertices_m) verts.push_back({v.x(), v.y(), v.z()});
  // The page's winding convention is the reverse of SurfaceTriangles' (counter-clockwise outside).
  for (const auto& t : st.triangles) tris.push_back({t[0], t[2], t[1]});
  const GraspEvaluation& ev = plan.evaluation;
  const LoadResult* worst = ev.worst_load >= 0 ? &ev.loads[static_cast<size_t>(ev.worst_load)] : nullptr;
  const size_t k = plan.points.size();
  const double extent = surf->superquadric() ? surf->superquadric()->semi_axes_m.maxCoeff() : surf->extent_m();
  const double r_tip = setup.problem.tip.radius_m;
  const bool sphere = std::isfinite(r_tip) && r_tip > 0;
  auto mu_of = [&](size_t i) { return i < plan.model.contacts.size() ? plan.model.contacts[i].frame.mu : setup.problem.mu; };
  nlohmann::json cs = nlohmann::json::array();
  for (size_t i = 0; i < k; ++i) {
    const SurfacePoint& sp = plan.points[i];  // n_B: outward normal (the push direction is -n)
    nlohmann::json c = {{"point_m", vec(sp.p_B_m)}, {"normal", vec(sp.n_B)}, {"mu", mu_of(i)},
                        {"cone_half_angle_rad", std::atan(mu_of(i))}};
    if (sphere) c["tip_center_m"] = vec(sp.p_B_m + r_tip * sp.n_B);
    cs.push_back(c);
  }
  // Every load: the eq. 3.4 forces; with the hold prediction, held or slipped and the response
  // at the setpoints (hold's loads are the model's, in the same order).
  const bool hold = plan.hold.evaluated && plan.hold.prediction.loads.size() == ev.loads.size();
  nlohmann::json loads = nlohmann::json::array();
  double fmax = 1e-9;
  for (size_t j = 0; j < ev.loads.size(); ++j) {
    const LoadResult& l = ev.loads[j];
    nlohmann::json lc = nlohmann::json::array();
    for (size_t i = 0; i < k; ++i) {
      const Eigen::Vector3d f = l.feasible && i < l.contacts.size() ? l.contacts[i].f_B_N : Eigen::Vector3d::Zero();
      fmax = std::fmax(fmax, f.norm());
      nlohmann::json c = {{"f_N", vec(f)}, {"fn_N", l.feasible ? l.contacts[i].fn_N : 0.0},
                          {"friction_use", finite(friction_use(f, -plan.points[i].n_B, mu_of(i)))}};
      if (hold && i < plan.hold.prediction.loads[j].response.contacts.size()) {
        const ContactResponse& r = plan.hold.prediction.loads[j].response.contacts[i];
        c["hold_fn_N"] = r.fn_N;
        c["hold_friction_use"] = finite(r.friction_use);
      }
      lc.push_back(c);
    }
    nlohmann::json jl = {{"label", l.label}, {"feasible", l.feasible}, {"reason", l.reason}, {"contacts", lc}};
    jl["held"] = hold ? nlohmann::json(plan.hold.prediction.loads[j].response.held) : nlohmann::json(nullptr);
    loads.push_back(jl);
  }
  nlohmann::json ex = nlohmann::json::array();
  std::string ex_words;
  for (const ExclusionZone& z : setup.problem.exclusions) {
    ex.push_back({{"label", z.label}, {"axis", vec(z.axis_B.normalized())}, {"half_angle_rad", z.half_angle_rad}});
    char w[120];
    std::snprintf(w, sizeof w, "%s%s %.0f deg", ex_words.empty() ? "" : ", ", z.label.empty() ? "zone" : z.label.c_str(),
                  z.half_angle_rad * 180 / kPi);
    ex_words += w;
  }
  nlohmann::json scene;
  scene["vertices"] = verts;
  scene["triangles"] = tris;
  scene["contacts"] = cs;
  scene["loads"] = loads;
  scene["worst_load"] = ev.worst_load;
  scene["exclusions"] = ex;
  scene["min_distance_m"] = setup.problem.min_distance_m;
  scene["tip_radius_m"] = sphere ? nlohmann::json(r_tip) : nlohmann::json(nullptr);
  scene["disc_radius_m"] = 0.12 * extent;
  scene["extent_m"] = extent * 1.6;
  scene["axis_length_m"] = extent * 1.4;
  scene["cone_height_m"] = sphere ? std::fmin(3.2 * r_tip, extent) : 0.4 * extent;  // beyond the fingertip
  scene["arrow_m_per_N"] = 0.6 * extent / fmax;  // the largest arrow is 0.6 of the object's size
  std::string cap;
  char line[400];
  std::snprintf(line, sizeof line, "%s: %d contacts, %s, quality %.4g N (worst load %s)\n", setup.problem.object.name.c_str(),
                setup.problem.k, to_string(plan.method), ev.quality, worst ? worst->label.c_str() : "-");
  cap += line;
  char tip[80] = "flat pad (disc)";
  if (sphere) std::snprintf(tip, sizeof tip, "sphere of %.1f mm radius", r_tip * 1000);
  char spacing[60] = "no min spacing";
  if (setup.problem.min_distance_m > 0) std::snprintf(spacing, sizeof spacing, "min spacing %.1f mm", setup.problem.min_distance_m * 1000);
  std::snprintf(line, sizeof line, "fingertip %s; %s; exclusion zones (blue): %s\n", tip, spacing,
                ex_words.empty() ? "none" : ex_words.c_str());
  cap += line;
  if (hold) {
    std::snprintf(line, sizeof line, "hold at the setpoints: %d of %zu loads held\n", plan.hold.prediction.held, ev.loads.size());
    cap += line;
  }
  cap += "cones: friction cones atan(mu); arrows: contact forces of the selected load; drag to rotate, wheel to zoom";
  scene["caption"] = cap;
  std::string page = plan_view_detail::kPage;
  const std::string key = "%DATA%";
  // Inside <script>, "</" could close the element early (a label of the user's): escape it.
  std::string data = scene.dump();
  for (size_t at = data.find("</"); at != std::string::npos; at = data.find("</", at + 3)) data.replace(at, 2, "<\\/");
  page.replace(page.find(key), key.size(), data);
  return page;
}

}  // namespace softgrasp
