#pragma once
// A union of superquadrics behind the Surface interface (geometry/surface.hpp): a fruit with
// its peduncle, two touching fruit, the multi-level decomposition the proposal cites (2.4).
//
// Part i is a superquadric sq_i centred at c_i (axes along the object frame's). The solid is
// the union of the parts; its surface is every part's surface outside all other parts. With
// the radial scale r_i(p) = F_i(p - c_i)^(e1_i / 2) (< 1 inside part i, 1 on it):
//   - a point belongs to the part whose r_i is nearest 1;
//   - it is admissible for a contact unless that part is excluded (`exclude: true`: the
//     synthesis never touches a peduncle) or it lies inside another part (r_j < 1 - 1e-6): the
//     seam where two parts meet is the boundary of what is allowed;
//   - differential geometry and charts are those of its part (contacts move on one part's
//     surface in the Ipopt program; one leaving into another part is rejected by the exact
//     re-evaluation, which then keeps the start);
//   - closest point, outside: the nearest of the parts' closest points (for a union that point
//     is on the union's surface); inside: the nearest part-surface point not inside another part;
//   - candidates: each part's radial Fibonacci points in proportion to its area, minus those
//     inside other parts;
//   - volume and inertia: midpoint quadrature of the union's indicator on a 64^3 grid over the
//     bounding box (overlaps counted once; error ~ 1 % on fruit-sized parts).
// The object frame's origin should be the union's centroid (loads act at the origin): the
// schema reader moves the parts so (centroid_m()).

#include <string>
#include <vector>

#include "softgrasp/geometry/surface.hpp"

namespace softgrasp {

struct CompositePart {
  std::string name;
  Superquadric shape;
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();
  bool exclude = false;   ///< no contact may touch this part
};

class CompositeSurface final : public Surface {
 public:
  /// Throws std::invalid_argument for no parts, every part excluded, or repeated names.
  explicit CompositeSurface(std::vector<CompositePart> parts);

  const char* kind() const override { return "composite"; }
  SurfacePoint point_at(const Eigen::Vector3d& p_B_m) const override;
  ClosestPoint closest(const Eigen::Vector3d& q_B_m) const override;
  SurfaceChart chart_at(const Eigen::Vector3d& p_B_m) const override;
  ChartPoint chart_point(const SurfaceChart& chart, double a, double b) const override;
  std::vector<Eigen::Vector3d> candidates(int m) const override;
  bool admissible(const SurfacePoint& sp) const override;
  double volume_m3() const override { return volume_m3_; }
  Eigen::Matrix3d inertia_kg_m2(double mass_kg) const override;
  double extent_m() const override { return extent_m_; }
  SurfaceTriangles triangles() const override;
  nlohmann::json schema_json() const override;

  const std::vector<CompositePart>& parts() const { return parts_; }
  /// Part a surface point belongs to (r_i nearest 1).
  int part_of(const Eigen::Vector3d& p_B_m) const;
  /// Radial scale r_i(p) of part i (1 on its surface).
  double radial_scale(int i, const Eigen::Vector3d& p_B_m) const;
  /// Centroid of the union [m].
  const Eigen::Vector3d& centroid_m() const { return centroid_; }

 private:
  std::vector<CompositePart> parts_;
  double volume_m3_ = 0, extent_m_ = 0;
  Eigen::Vector3d centroid_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second_moment_ = Eigen::Matrix3d::Zero();  // integral x x^T dV about the origin [m^5]
};

}  // namespace softgrasp
