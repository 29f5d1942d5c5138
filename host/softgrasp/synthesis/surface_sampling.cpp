#include "softgrasp/synthesis/surface_sampling.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "softgrasp/grasp/loads.hpp"

namespace softgrasp {
namespace {

constexpr double kHalfPi = 1.57079632679489661923;

// Radial projection of a unit direction onto the surface (F homogeneous of degree 2/e1).
Eigen::Vector3d radial_point(const Superquadric& sq, const Eigen::Vector3d& d) {
  return d * std::pow(inside_outside(sq, d), -0.5 * sq.e1);
}

// Surface point with exact zeros: where a coordinate of p is exactly zero (a mirror plane),
// the normal's coordinate is zero too, so the reflected copy is the same node.
SurfacePoint point_on_surface(const Superquadric& sq, const Eigen::Vector3d& p) {
  SurfacePoint sp = surface_point_at(sq, p);
  bool fixed = false;
  for (int c = 0; c < 3; ++c)
    if (p[c] == 0.0) { sp.p_B_m[c] = 0.0; sp.n_B[c] = 0.0; fixed = true; }
  if (fixed) sp.n_B.normalize();
  return sp;
}

SurfacePoint reflect_point(const SurfacePoint& sp, int g) {
  const Eigen::Vector3d s = reflection_signs(g);
  SurfacePoint r = sp;
  r.p_B_m = sp.p_B_m.cwiseProduct(s);
  r.n_B = sp.n_B.cwiseProduct(s);
  r.d1_B = sp.d1_B.cwiseProduct(s);
  r.d2_B = r.n_B.cross(r.d1_B);  // keeps (d1, d2, n) right-handed
  r.dp_duv = s.asDiagonal() * sp.dp_duv;
  r.dn_duv = s.asDiagonal() * sp.dn_duv;
  return r;
}

// Bit mask of the coordinates of p that are exactly zero.
int zero_mask(const Eigen::Vector3d& p) {
  return (p.x() == 0.0 ? 1 : 0) | (p.y() == 0.0 ? 2 : 0) | (p.z() == 0.0 ? 4 : 0);
}

// Farthest-point selection of n nodes among the candidates; point(q) gives a node's geometry.
template <typename PointFn>
SurfaceNodes farthest_points(const std::vector<Eigen::Vector3d>& cand, int n, PointFn&& point) {
  std::vector<double> d2(cand.size(), std::numeric_limits<double>::infinity());
  SurfaceNodes out;
  if (cand.empty()) return out;
  n = std::min<int>(n, static_cast<int>(cand.size()));
  size_t next = 0;  // the first candidate (the first Fibonacci direction, near the -z pole) starts
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d q = cand[next];
    out.points.push_back(point(q));
    size_t best = 0;
    double best_d = -1;
    for (size_t i = 0; i < cand.size(); ++i) {
      d2[i] = std::min(d2[i], (cand[i] - q).squaredNorm());
      if (d2[i] > best_d) { best_d = d2[i]; best = i; }
    }
    next = best;
  }
  return out;
}

SurfaceNodes sample_plain(const Superquadric& sq, int n, int M) {
  const std::vector<Eigen::Vector3d> dirs = sphere_directions(M);
  std::vector<Eigen::Vector3d> cand(dirs.size());
  for (size_t i = 0; i < dirs.size(); ++i) cand[i] = radial_point(sq, dirs[i]);
  return farthest_points(cand, n, [&](const Eigen::Vector3d& q) { return point_on_surface(sq, q); });
}

SurfaceNodes sample_symmetric(const Superquadric& sq, int n, int M) {
  // Fundamental-domain candidates: folded Fibonacci directions, arcs on the planes, axes.
  std::vector<Eigen::Vector3d> cand;
  const std::vector<Eigen::Vector3d> dirs = sphere_directions(std::max(M / 8, 64));
  for (const auto& d : dirs) cand.push_back(radial_point(sq, d.cwiseAbs()));
  const int arc = std::max(16, static_cast<int>(std::sqrt(kHalfPi * static_cast<double>(cand.size())) * 1.5));
  for (int plane = 0; plane < 3; ++plane) {
    for (int i = 1; i < arc; ++i) {
      const double phi = kHalfPi * i / arc;
      Eigen::Vector3d d = Eigen::Vector3d::Zero();
      d[(plane + 1) % 3] = std::cos(phi);
      d[(plane + 2) % 3] = std::sin(phi);
      cand.push_back(radial_point(sq, d));
    }
  }
  for (int a = 0; a < 3; ++a) cand.push_back(radial_point(sq, Eigen::Vector3d::Unit(a)));
  for (auto& c : cand)  // exact zeros on the mirrors
    for (int j = 0; j < 3; ++j) if (std::fabs(c[j]) < 1e-300) c[j] = 0.0;

  // Self distance^2 of each candidate's orbit: (2 min |nonzero coordinate|)^2.
  std::vector<double> self2(cand.size()), d2(cand.size(), std::numeric_limits<double>::infinity());
  for (size_t i = 0; i < cand.size(); ++i) {
    double m = std::numeric_limits<double>::infinity();
    for (int j = 0; j < 3; ++j) if (cand[i][j] != 0.0) m = std::min(m, 2.0 * std::fabs(cand[i][j]));
    self2[i] = m * m;
  }
  SurfaceNodes out;
  out.symmetric = true;
  // Start from the +z axis point (an orbit of two nodes).
  size_t next = cand.size() - 1;
  while (static_cast<int>(out.points.size()) < n) {
    const Eigen::Vector3d q = cand[next];
    const int zm = zero_mask(q);
    const SurfacePoint rep = point_on_surface(sq, q);
    const int base = static_cast<int>(out.points.size());
    out.orbit_start.push_back(base);
    std::array<int, kReflectionCount> slot{};  // distinct flip pattern -> offset in the orbit
    int count = 0;
    for (int g = 0; g < kReflectionCount; ++g)
      if ((g & zm) == 0) { slot[static_cast<size_t>(g)] = count++; out.points.push_back(reflect_point(rep, g)); }
    for (int f = 0; f < kReflectionCount; ++f) {
      if ((f & zm) != 0) continue;
      std::array<int, kReflectionCount> im{};
      for (int g = 0; g < kReflectionCount; ++g) im[static_cast<size_t>(g)] = base + slot[static_cast<size_t>((f ^ g) & ~zm)];
      out.image.push_back(im);
    }
    // Distance update with every image of the new orbit, then the next farthest candidate.
    size_t best = 0;
    double best_d = -1;
    for (size_t i = 0; i < cand.size(); ++i) {
      for (int t = base; t < base + count; ++t)
        d2[i] = std::min(d2[i], (cand[i] - out.points[static_cast<size_t>(t)].p_B_m).squaredNorm());
      const double s = std::min(d2[i], self2[i]);
      if (s > best_d) { best_d = s; best = i; }
    }
    next = best;
  }
  out.orbit_start.push_back(static_cast<int>(out.points.size()));
  return out;
}

}  // namespace

Eigen::Vector3d reflection_signs(int g) {
  return Eigen::Vector3d((g & 1) ? -1.0 : 1.0, (g & 2) ? -1.0 : 1.0, (g & 4) ? -1.0 : 1.0);
}

Vector6d reflect_wrench(int g, const Vector6d& w) {
  const Eigen::Vector3d s = reflection_signs(g);
  const double det = s.x() * s.y() * s.z();
  Vector6d r;
  r.head<3>() = w.head<3>().cwiseProduct(s);
  r.tail<3>() = det * w.tail<3>().cwiseProduct(s);
  return r;
}

SurfaceNodes sample_surface(const Superquadric& sq, int n, bool symmetric, const SamplingOptions& options) {
  if (n < 1) throw std::invalid_argument("sample_surface: n = " + std::to_string(n) + ", give at least one node");
  const long m = std::max<long>(options.min_candidates, static_cast<long>(options.candidates_per_node) * n);
  const int M = static_cast<int>(std::min<long>(m, 4'000'000));
  return symmetric ? sample_symmetric(sq, n, M) : sample_plain(sq, n, M);
}

SurfaceNodes sample_surface(const Surface& surface, int n, bool symmetric, const SamplingOptions& options) {
  if (const Superquadric* sq = surface.superquadric()) return sample_surface(*sq, n, symmetric, options);
  if (n < 1) throw std::invalid_argument("sample_surface: n = " + std::to_string(n) + ", give at least one node");
  const long m = std::max<long>(options.min_candidates, static_cast<long>(options.candidates_per_node) * n);
  const std::vector<Eigen::Vector3d> cand = surface.candidates(static_cast<int>(std::min<long>(m, 4'000'000)));
  return farthest_points(cand, n, [&](const Eigen::Vector3d& q) { return surface.point_at(q); });
}

std::vector<double> nearest_neighbour_distances_m(const SurfaceNodes& nodes) {
  const size_t n = nodes.points.size();
  std::vector<double> d(n, std::numeric_limits<double>::infinity());
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < i; ++j) {
      const double r = (nodes.points[i].p_B_m - nodes.points[j].p_B_m).norm();
      d[i] = std::min(d[i], r);
      d[j] = std::min(d[j], r);
    }
  return d;
}

}  // namespace softgrasp
