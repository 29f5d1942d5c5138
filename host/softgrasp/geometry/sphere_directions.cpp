#include "softgrasp/geometry/sphere_directions.hpp"

#include <cmath>

namespace softgrasp {

std::vector<Eigen::Vector3d> sphere_directions(int n) {
  std::vector<Eigen::Vector3d> d;
  if (n < 1) return d;
  d.reserve(static_cast<size_t>(n));
  if (n == 1) { d.emplace_back(0, 0, -1); return d; }
  // Golden-angle spiral; z from -1 + 1/n to 1 - 1/n in equal steps (equal-area bands), which
  // includes neither pole exactly but places points with a near-constant spacing.
  const double golden = 3.14159265358979323846 * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = -1.0 + (2.0 * i + 1.0) / n;
    const double r = std::sqrt(std::fmax(0.0, 1.0 - z * z));
    const double phi = golden * i;
    d.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
  }
  if (n == 2) { d[0] = Eigen::Vector3d(0, 0, -1); d[1] = Eigen::Vector3d(0, 0, 1); }
  return d;
}

}  // namespace softgrasp
