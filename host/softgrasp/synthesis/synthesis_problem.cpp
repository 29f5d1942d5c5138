#include "softgrasp/synthesis/synthesis_problem.hpp"

#include <cstdio>

#include <cmath>
#include <stdexcept>

namespace softgrasp {

void check_synthesis_problem(const SynthesisProblem& p) {
  if (p.k < 1) throw std::invalid_argument("k = " + std::to_string(p.k) + ": give at least one contact");
  if (p.loads.empty()) throw std::invalid_argument("loads: empty, give at least one load");
  if (!(p.mu >= 0) || !std::isfinite(p.mu)) throw std::invalid_argument("mu must be a finite number >= 0");
  if (!(p.min_distance_m >= 0)) throw std::invalid_argument("min_distance_m must be >= 0");
  if (!p.patches.empty() && static_cast<int>(p.patches.size()) != p.k)
    throw std::invalid_argument("patches: give one entry per contact (" + std::to_string(p.k) + "), null for none");
  for (const auto& z : p.exclusions)
    if (!(z.half_angle_rad > 0 && z.half_angle_rad < 3.14159265358979323846) || std::fabs(z.axis_B.norm() - 1) > 1e-6)
      throw std::invalid_argument("exclusion '" + z.label + "': needs a unit axis and a half angle in (0, pi) rad");
  try {
    check_hand(p.hand, static_cast<size_t>(p.k));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("hand.") + e.what());
  }
  if (!(p.friction_safety >= 1.0) || !std::isfinite(p.friction_safety))
    throw std::invalid_argument("safety.friction = " + std::to_string(p.friction_safety) +
                                ": must be >= 1 (the friction use allowed is 1/factor)");
  std::vector<bool> seen(static_cast<size_t>(p.k), false);
  for (const auto& f : p.fixed) {
    if (f.index < 0 || f.index >= p.k) throw std::invalid_argument("fixed contact index " + std::to_string(f.index) + " outside 0.." + std::to_string(p.k - 1));
    if (seen[static_cast<size_t>(f.index)]) throw std::invalid_argument("fixed contact index " + std::to_string(f.index) + " given twice");
    seen[static_cast<size_t>(f.index)] = true;
    if (!f.point_B_m && p.object.surface && !p.object.surface->superquadric())
      throw std::invalid_argument("fixed contact " + std::to_string(f.index) + ": surface coordinates need a superquadric object; give point_m for a " +
                                  p.object.surface->kind());
  }
}

GraspModel make_grasp_model(const SynthesisProblem& p, const std::vector<SurfacePoint>& points) {
  GraspModel m;
  m.contacts.reserve(points.size());
  for (const SurfacePoint& sp : points) m.contacts.push_back(make_surface_contact(p.object, p.tip, sp, p.mu, p.model));
  m.loads = p.loads;
  m.criterion = p.criterion;
  return m;
}

bool contact_allowed(const SynthesisProblem& p, int index, const Eigen::Vector3d& n_B) {
  for (const auto& z : p.exclusions)
    if (n_B.dot(z.axis_B) > std::cos(z.half_angle_rad)) return false;
  if (!p.patches.empty() && index >= 0 && index < static_cast<int>(p.patches.size()) && p.patches[static_cast<size_t>(index)]) {
    const FingerPatch& f = *p.patches[static_cast<size_t>(index)];
    if (n_B.dot(f.axis_B) < std::cos(f.half_angle_rad)) return false;
  }
  return true;
}

bool contact_allowed(const SynthesisProblem& p, const Surface& surface, int index, const SurfacePoint& sp) {
  return contact_allowed(p, index, sp.n_B) && surface.admissible(sp);
}

SurfacePoint fixed_contact_point(const SynthesisProblem& p, const Surface& surface, const FixedContact& f) {
  (void)p;
  if (f.point_B_m) return surface.point_at(surface.closest(*f.point_B_m).p_B_m);
  const Superquadric* sq = surface.superquadric();
  if (!sq)
    throw std::invalid_argument("fixed contact " + std::to_string(f.index) + ": surface coordinates need a superquadric object; give point_m for a " +
                                surface.kind());
  return surface_point(*sq, f.uv_rad.x(), f.uv_rad.y());
}

std::string layout_violation(const SynthesisProblem& pr, const std::vector<SurfacePoint>& pts) {
  char buf[200];
  if (pr.min_distance_m > 0)
    for (size_t i = 0; i < pts.size(); ++i)
      for (size_t l = 0; l < i; ++l) {
        const double d = (pts[i].p_B_m - pts[l].p_B_m).norm();
        if (d < pr.min_distance_m * (1 - kLayoutTolerance)) {
          std::snprintf(buf, sizeof buf, "contacts %zu and %zu are %.6g m apart, under min_distance_m %.6g m", l, i, d, pr.min_distance_m);
          return buf;
        }
      }
  const std::shared_ptr<const Surface> surf = object_surface(pr.object);
  for (size_t i = 0; i < pts.size(); ++i) {
    if (!surf->admissible(pts[i])) return "contact " + std::to_string(i) + " is on an excluded part or seam of the surface";
    for (const auto& z : pr.exclusions)
      if (pts[i].n_B.dot(z.axis_B) > std::cos(z.half_angle_rad) + kLayoutTolerance)
        return "contact " + std::to_string(i) + " is inside exclusion zone " + (z.label.empty() ? std::string("(unnamed)") : "'" + z.label + "'");
    if (!pr.patches.empty() && pr.patches[i]) {
      const FingerPatch& f = *pr.patches[i];
      if (pts[i].n_B.dot(f.axis_B) < std::cos(f.half_angle_rad) - kLayoutTolerance)
        return "contact " + std::to_string(i) + " is outside its finger patch";
    }
  }
  return "";
}

bool layout_admissible(const SynthesisProblem& pr, const std::vector<SurfacePoint>& pts) {
  return layout_violation(pr, pts).empty();
}

double min_pairwise_distance_m(const std::vector<SurfacePoint>& points) {
  double d = kInf;
  for (size_t i = 0; i < points.size(); ++i)
    for (size_t j = 0; j < i; ++j) d = std::fmin(d, (points[i].p_B_m - points[j].p_B_m).norm());
  return d;
}

}  // namespace softgrasp
