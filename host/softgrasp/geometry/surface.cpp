#include "softgrasp/geometry/surface.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "softgrasp/geometry/sphere_directions.hpp"
#include "softgrasp/geometry/surface_chart.hpp"

namespace softgrasp {
namespace {
constexpr double kPiS = 3.14159265358979323846;
}  // namespace

void chart_basis(const Eigen::Vector3d& s0, Eigen::Vector3d& e1, Eigen::Vector3d& e2) {
  Eigen::Index axis = 0;
  s0.cwiseAbs().minCoeff(&axis);
  const Eigen::Vector3d e = Eigen::Vector3d::Unit(axis);
  e1 = (e - e.dot(s0) * s0).normalized();
  e2 = s0.cross(e1);
}

SurfacePoint SuperquadricSurface::point_at(const Eigen::Vector3d& p_B_m) const { return surface_point_at(sq_, p_B_m); }

ClosestPoint SuperquadricSurface::closest(const Eigen::Vector3d& q_B_m) const { return closest_point(sq_, q_B_m); }

SurfaceChart SuperquadricSurface::chart_at(const Eigen::Vector3d& p_B_m) const { return make_chart(p_B_m); }

ChartPoint SuperquadricSurface::chart_point(const SurfaceChart& chart, double a, double b) const {
  return softgrasp::chart_point(sq_, chart, a, b);
}

std::vector<Eigen::Vector3d> SuperquadricSurface::candidates(int m) const {
  // Radial projection of Fibonacci directions (F is homogeneous of degree 2/e1).
  std::vector<Eigen::Vector3d> c;
  for (const Eigen::Vector3d& d : sphere_directions(m)) c.push_back(d * std::pow(inside_outside(sq_, d), -0.5 * sq_.e1));
  return c;
}

double SuperquadricSurface::volume_m3() const { return softgrasp::volume_m3(sq_); }

Eigen::Matrix3d SuperquadricSurface::inertia_kg_m2(double mass_kg) const { return softgrasp::inertia_kg_m2(sq_, mass_kg); }

double SuperquadricSurface::extent_m() const {
  // The farthest point is at most |(a, b, c)| away (a box corner); the axes bound it below.
  double r = sq_.semi_axes_m.maxCoeff();
  for (const Eigen::Vector3d& p : candidates(2000)) r = std::max(r, p.norm());
  return r;
}

SurfaceTriangles SuperquadricSurface::triangles() const { return superquadric_triangles(sq_, 24, 48); }

nlohmann::json SuperquadricSurface::schema_json() const {
  return {{"superquadric",
           {{"semi_axes_m", {sq_.semi_axes_m.x(), sq_.semi_axes_m.y(), sq_.semi_axes_m.z()}},
            {"exponents", {sq_.e1, sq_.e2}}}}};
}

SurfaceTriangles superquadric_triangles(const Superquadric& sq, int nu, int nv) {
  SurfaceTriangles t;
  for (int i = 0; i <= nu; ++i)
    for (int j = 0; j < nv; ++j)
      t.vertices_m.push_back(surface_point(sq, -kPiS / 2 + kPiS * i / nu, -kPiS + 2 * kPiS * j / nv).p_B_m);
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const int a = i * nv + j, b = i * nv + (j + 1) % nv, c = (i + 1) * nv + j, d = (i + 1) * nv + (j + 1) % nv;
      t.triangles.push_back({a, b, c});
      t.triangles.push_back({b, d, c});
    }
  return t;
}

}  // namespace softgrasp
