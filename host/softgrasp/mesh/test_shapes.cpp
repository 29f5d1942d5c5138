#include "softgrasp/mesh/test_shapes.hpp"

#include <cmath>
#include <map>
#include <stdexcept>

namespace softgrasp {
namespace {
constexpr double kPiT = 3.14159265358979323846;
}  // namespace

TriangleMesh icosphere(int subdivisions) {
  if (subdivisions < 0 || subdivisions > 8) throw std::invalid_argument("icosphere: subdivisions in 0..8");
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  TriangleMesh m;
  const double v[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                           {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (const auto& p : v) m.vertices_m.push_back(Eigen::Vector3d(p[0], p[1], p[2]).normalized());
  m.triangles = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                 {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const std::pair<int, int> key(std::min(a, b), std::max(a, b));
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      const int id = static_cast<int>(m.vertices_m.size());
      m.vertices_m.push_back((m.vertices_m[static_cast<size_t>(a)] + m.vertices_m[static_cast<size_t>(b)]).normalized());
      mid.emplace(key, id);
      return id;
    };
    std::vector<std::array<int, 3>> next;
    for (const auto& f : m.triangles) {
      const int a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
      next.push_back({f[0], a, c});
      next.push_back({f[1], b, a});
      next.push_back({f[2], c, b});
      next.push_back({a, b, c});
    }
    m.triangles.swap(next);
  }
  return m;
}

TriangleMesh radial_mesh(const std::function<double(const Eigen::Vector3d&)>& r_m, int subdivisions) {
  TriangleMesh m = icosphere(subdivisions);
  for (auto& v : m.vertices_m) {
    const double r = r_m(v);
    if (!(r > 0) || !std::isfinite(r)) throw std::invalid_argument("radial_mesh: the radius must be finite and > 0");
    v *= r;
  }
  return m;
}

TriangleMesh superquadric_mesh(const Superquadric& sq, int subdivisions) {
  return radial_mesh([&](const Eigen::Vector3d& d) { return std::pow(inside_outside(sq, d), -0.5 * sq.e1); }, subdivisions);
}

TriangleMesh lobed_pepper_mesh(int subdivisions) {
  const Superquadric body = make_superquadric({0.040, 0.040, 0.045}, 0.8, 0.6);
  return radial_mesh(
      [&](const Eigen::Vector3d& d) {
        const double r0 = std::pow(inside_outside(body, d), -0.5 * body.e1);
        const double eta = std::asin(std::max(-1.0, std::min(1.0, d.z())));
        const double omega = std::atan2(d.y(), d.x());
        const double theta = std::acos(std::max(-1.0, std::min(1.0, d.z())));
        const double c = std::cos(eta);
        const double lobes = 1 + 0.07 * std::cos(4 * omega + kPiT / 4) * c * c;
        const double shoulder = 1 - 0.12 * std::exp(-(theta / 0.45) * (theta / 0.45));
        return r0 * lobes * shoulder;
      },
      subdivisions);
}

TriangleMesh dimpled_apple_mesh(int subdivisions) {
  const Superquadric body = make_superquadric({0.040, 0.040, 0.036}, 1.0, 1.0);
  return radial_mesh(
      [&](const Eigen::Vector3d& d) {
        const double r0 = std::pow(inside_outside(body, d), -0.5);
        const double theta = std::acos(std::max(-1.0, std::min(1.0, d.z())));
        const double stem = 0.18 * std::exp(-(theta / 0.40) * (theta / 0.40));
        const double calyx = 0.08 * std::exp(-((kPiT - theta) / 0.35) * ((kPiT - theta) / 0.35));
        return r0 * (1 - stem - calyx);
      },
      subdivisions);
}

}  // namespace softgrasp
