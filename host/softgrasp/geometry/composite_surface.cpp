#include "softgrasp/geometry/composite_surface.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "softgrasp/geometry/surface_chart.hpp"

namespace softgrasp {
namespace {

constexpr double kInsideTol = 1e-6;  // r_j below 1 - this: strictly inside part j
constexpr int kGrid = 64;

SurfacePoint shifted(SurfacePoint sp, const Eigen::Vector3d& c) {
  sp.p_B_m += c;
  return sp;
}

}  // namespace

CompositeSurface::CompositeSurface(std::vector<CompositePart> parts) : parts_(std::move(parts)) {
  if (parts_.empty()) throw std::invalid_argument("composite: give at least one part");
  std::set<std::string> names;
  bool any = false;
  for (const auto& p : parts_) {
    if (!p.name.empty() && !names.insert(p.name).second) throw std::invalid_argument("composite: part name '" + p.name + "' given twice");
    any = any || !p.exclude;
  }
  if (!any) throw std::invalid_argument("composite: every part is excluded, so no contact is possible");
  // Bounding box, extent, volume, centroid and second moment by grid quadrature.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& p : parts_) {
    // A superquadric with exponents <= 2 lies in its box |x| <= a, |y| <= b, |z| <= c.
    lo = lo.cwiseMin(p.centre_m - p.shape.semi_axes_m);
    hi = hi.cwiseMax(p.centre_m + p.shape.semi_axes_m);
  }
  const Eigen::Vector3d h = (hi - lo) / kGrid;
  const double dv = h.prod();
  Eigen::Vector3d s1 = Eigen::Vector3d::Zero();
  for (int i = 0; i < kGrid; ++i)
    for (int j = 0; j < kGrid; ++j)
      for (int k = 0; k < kGrid; ++k) {
        const Eigen::Vector3d x = lo + Eigen::Vector3d((i + 0.5) * h.x(), (j + 0.5) * h.y(), (k + 0.5) * h.z());
        bool in = false;
        for (const auto& p : parts_) if (inside_outside(p.shape, x - p.centre_m) <= 1) { in = true; break; }
        if (!in) continue;
        volume_m3_ += dv;
        s1 += dv * x;
        second_moment_ += dv * x * x.transpose();
      }
  centroid_ = s1 / volume_m3_;
  for (const Eigen::Vector3d& q : candidates(4000)) extent_m_ = std::max(extent_m_, q.norm());
}

double CompositeSurface::radial_scale(int i, const Eigen::Vector3d& p) const {
  const CompositePart& c = parts_[static_cast<size_t>(i)];
  return std::pow(inside_outside(c.shape, p - c.centre_m), 0.5 * c.shape.e1);
}

int CompositeSurface::part_of(const Eigen::Vector3d& p) const {
  int best = 0;
  double bd = std::numeric_limits<double>::infinity();
  for (int i = 0; i < static_cast<int>(parts_.size()); ++i) {
    const double d = std::fabs(radial_scale(i, p) - 1);
    if (d < bd) { bd = d; best = i; }
  }
  return best;
}

SurfacePoint CompositeSurface::point_at(const Eigen::Vector3d& p) const {
  const int i = part_of(p);
  const CompositePart& c = parts_[static_cast<size_t>(i)];
  return shifted(surface_point_at(c.shape, p - c.centre_m), c.centre_m);
}

bool CompositeSurface::admissible(const SurfacePoint& sp) const {
  const int i = part_of(sp.p_B_m);
  if (parts_[static_cast<size_t>(i)].exclude) return false;
  for (int j = 0; j < static_cast<int>(parts_.size()); ++j)
    if (j != i && radial_scale(j, sp.p_B_m) < 1 - kInsideTol) return false;
  return true;
}

ClosestPoint CompositeSurface::closest(const Eigen::Vector3d& q) const {
  ClosestPoint best;
  best.signed_distance_m = std::numeric_limits<double>::infinity();
  bool inside = false;
  for (int i = 0; i < static_cast<int>(parts_.size()); ++i) inside = inside || radial_scale(i, q) < 1;
  double bd = std::numeric_limits<double>::infinity();
  for (int i = 0; i < static_cast<int>(parts_.size()); ++i) {
    const CompositePart& c = parts_[static_cast<size_t>(i)];
    ClosestPoint cp = closest_point(c.shape, q - c.centre_m);
    cp.p_B_m += c.centre_m;
    bool covered = false;  // the part's point lies inside another part: not on the union's surface
    for (int j = 0; j < static_cast<int>(parts_.size()) && inside; ++j)
      if (j != i && radial_scale(j, cp.p_B_m) < 1 - kInsideTol) covered = true;
    if (covered) continue;
    const double d = (cp.p_B_m - q).norm();
    if (d < bd) {
      bd = d;
      best = cp;
    }
  }
  best.signed_distance_m = inside ? -bd : bd;
  best.uv_rad = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  return best;
}

SurfaceChart CompositeSurface::chart_at(const Eigen::Vector3d& p) const {
  const int i = part_of(p);
  const CompositePart& c = parts_[static_cast<size_t>(i)];
  SurfaceChart ch = make_chart(p - c.centre_m);
  ch.centre_B = c.centre_m;
  ch.part = i;
  return ch;
}

ChartPoint CompositeSurface::chart_point(const SurfaceChart& chart, double a, double b) const {
  const CompositePart& c = parts_[static_cast<size_t>(std::max(0, std::min<int>(chart.part, static_cast<int>(parts_.size()) - 1)))];
  ChartPoint cp = softgrasp::chart_point(c.shape, chart, a, b);
  cp.sp.p_B_m += c.centre_m;
  return cp;
}

std::vector<Eigen::Vector3d> CompositeSurface::candidates(int m) const {
  // Each part's share by its area, from Knud Thomsen's approximation of an ellipsoid's area
  // (within ~1 % for ellipsoids; adequate for splitting a candidate budget).
  std::vector<double> area;
  double total = 0;
  for (const auto& p : parts_) {
    const double a = p.shape.semi_axes_m.x(), b = p.shape.semi_axes_m.y(), c = p.shape.semi_axes_m.z(), k = 1.6075;
    area.push_back(4 * 3.14159265358979323846 *
                   std::pow((std::pow(a * b, k) + std::pow(a * c, k) + std::pow(b * c, k)) / 3, 1 / k));
    total += area.back();
  }
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < static_cast<int>(parts_.size()); ++i) {
    const CompositePart& c = parts_[static_cast<size_t>(i)];
    const int mi = std::max(64, static_cast<int>(m * area[static_cast<size_t>(i)] / total));
    for (const Eigen::Vector3d& q : SuperquadricSurface(c.shape).candidates(mi)) {
      const Eigen::Vector3d p = q + c.centre_m;
      bool covered = false;
      for (int j = 0; j < static_cast<int>(parts_.size()) && !covered; ++j)
        if (j != i && radial_scale(j, p) < 1 - kInsideTol) covered = true;
      if (!covered) out.push_back(p);
    }
  }
  return out;
}

Eigen::Matrix3d CompositeSurface::inertia_kg_m2(double mass_kg) const {
  const Eigen::Matrix3d C = (mass_kg / volume_m3_) * second_moment_;
  return C.trace() * Eigen::Matrix3d::Identity() - C;
}

SurfaceTriangles CompositeSurface::triangles() const {
  SurfaceTriangles t;
  for (int i = 0; i < static_cast<int>(parts_.size()); ++i) {
    const CompositePart& c = parts_[static_cast<size_t>(i)];
    const SurfaceTriangles pt = superquadric_triangles(c.shape, 24, 48);
    const int base = static_cast<int>(t.vertices_m.size());
    for (const auto& v : pt.vertices_m) t.vertices_m.push_back(v + c.centre_m);
    for (const auto& tr : pt.triangles) {
      const Eigen::Vector3d g = (t.vertices_m[static_cast<size_t>(base + tr[0])] + t.vertices_m[static_cast<size_t>(base + tr[1])] +
                                 t.vertices_m[static_cast<size_t>(base + tr[2])]) / 3;
      bool covered = false;
      for (int j = 0; j < static_cast<int>(parts_.size()) && !covered; ++j)
        if (j != i && radial_scale(j, g) < 1) covered = true;
      if (!covered) t.triangles.push_back({base + tr[0], base + tr[1], base + tr[2]});
    }
  }
  return t;
}

nlohmann::json CompositeSurface::schema_json() const {
  nlohmann::json parts = nlohmann::json::array();
  for (const auto& p : parts_) {
    nlohmann::json j = SuperquadricSurface(p.shape).schema_json();
    if (!p.name.empty()) j["name"] = p.name;
    j["position_m"] = {p.centre_m.x(), p.centre_m.y(), p.centre_m.z()};
    if (p.exclude) j["exclude"] = true;
    parts.push_back(j);
  }
  return {{"composite", parts}};
}

}  // namespace softgrasp
