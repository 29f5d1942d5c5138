#pragma once
// The object's surface as analysis and synthesis see it: one interface, three shapes.
//
//   SuperquadricSurface (below)            the proposal's model (section 3.2)
//   mesh/mesh_surface.hpp  MeshSurface     a closed triangle mesh (a scan: OBJ, STL, PLY)
//   geometry/composite_surface.hpp         a union of superquadrics (fruit + peduncle, two fruit)
//
// What synthesis needs of a surface, and nothing more:
//   - differential geometry at a point (position, outward normal, principal curvatures and
//     directions: the Hertz radii of grasp/grasp_object.hpp),
//   - closest-point queries (explicit eval contacts; the simulator's fingertip-surface query),
//   - dense near-uniform candidate points (surface_sampling.hpp selects the exhaustive search's
//     nodes among them by farthest-point selection),
//   - a smooth local chart (a, b) -> surface point with first derivatives, on which the Ipopt
//     program of continuous_synthesis.hpp moves the contacts,
//   - admissibility of a point (a composite forbids its excluded parts and the seams inside
//     other parts), volume and inertia (density, angular-acceleration loads), a triangulation
//     for the 3D view, and the schema fields that describe it (plan files are re-read by eval).
// Charts are radial: q(a, b) = s0 + a e1 + b e2, the contact is where the ray from the chart's
// centre along q leaves the surface (surface_chart.hpp); a composite's chart lives on one part.

#include <Eigen/Core>
#include <array>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "softgrasp/geometry/superquadric.hpp"

namespace softgrasp {

/// A radial chart: direction s0 and tangent basis e1, e2 (orthonormal), rays from centre_B.
struct SurfaceChart {
  Eigen::Vector3d s0_B{0, 0, 1};      ///< unit centre direction
  Eigen::Vector3d e1_B{1, 0, 0};      ///< unit tangent basis of the chart, orthogonal to s0
  Eigen::Vector3d e2_B{0, 1, 0};
  Eigen::Vector3d centre_B{0, 0, 0};  ///< the point the rays start from [m] (a star centre)
  int part = 0;                       ///< composite: index of the part the chart lives on
};

struct ChartPoint {
  SurfacePoint sp;                      ///< position, normal, curvatures (dp_duv/dn_duv: chart-free)
  Eigen::Matrix<double, 3, 2> dp_dab;   ///< d p / d(a, b) [m]
  Eigen::Matrix<double, 3, 2> dn_dab;   ///< d n / d(a, b) [1]
};

/// Triangles for drawing (outward-facing, counter-clockwise seen from outside).
struct SurfaceTriangles {
  std::vector<Eigen::Vector3d> vertices_m;
  std::vector<std::array<int, 3>> triangles;
};

class Surface {
 public:
  virtual ~Surface() = default;
  /// "superquadric", "mesh" or "composite".
  virtual const char* kind() const = 0;
  /// Differential geometry at a point on the surface (a point off it is projected first).
  virtual SurfacePoint point_at(const Eigen::Vector3d& p_B_m) const = 0;
  /// Closest surface point to q, signed distance (> 0 outside). uv_rad is NaN unless a superquadric.
  virtual ClosestPoint closest(const Eigen::Vector3d& q_B_m) const = 0;
  /// A chart centred at (near) the surface point p.
  virtual SurfaceChart chart_at(const Eigen::Vector3d& p_B_m) const = 0;
  /// Surface point at chart coordinates (a, b), with derivatives.
  virtual ChartPoint chart_point(const SurfaceChart& chart, double a, double b) const = 0;
  /// About m points on the surface, near-uniform by area (candidates of the node selection).
  virtual std::vector<Eigen::Vector3d> candidates(int m) const = 0;
  /// May a contact touch this surface point? (composite: not on an excluded part, not inside
  /// another part). Normal-cone exclusions and patches are the synthesis problem's business.
  virtual bool admissible(const SurfacePoint& sp) const { (void)sp; return true; }
  virtual double volume_m3() const = 0;
  /// Inertia about the origin of the object frame of a uniform solid of this mass [kg m^2].
  virtual Eigen::Matrix3d inertia_kg_m2(double mass_kg) const = 0;
  /// Largest |p| over the surface [m] (scale of tolerances and views).
  virtual double extent_m() const = 0;
  virtual SurfaceTriangles triangles() const = 0;
  /// The shape's fields of the object schema: {"superquadric": ...}, {"mesh": ...}, ...
  virtual nlohmann::json schema_json() const = 0;
  /// The superquadric when this surface is one (its (eta, omega) coordinates, its symmetry).
  virtual const Superquadric* superquadric() const { return nullptr; }
};

/// The superquadric of geometry/superquadric.hpp behind the interface.
class SuperquadricSurface final : public Surface {
 public:
  explicit SuperquadricSurface(const Superquadric& sq) : sq_(sq) {}
  const char* kind() const override { return "superquadric"; }
  SurfacePoint point_at(const Eigen::Vector3d& p_B_m) const override;
  ClosestPoint closest(const Eigen::Vector3d& q_B_m) const override;
  SurfaceChart chart_at(const Eigen::Vector3d& p_B_m) const override;
  ChartPoint chart_point(const SurfaceChart& chart, double a, double b) const override;
  std::vector<Eigen::Vector3d> candidates(int m) const override;
  double volume_m3() const override;
  Eigen::Matrix3d inertia_kg_m2(double mass_kg) const override;
  double extent_m() const override;
  SurfaceTriangles triangles() const override;
  nlohmann::json schema_json() const override;
  const Superquadric* superquadric() const override { return &sq_; }

 private:
  Superquadric sq_;
};

/// Orthonormal chart basis (e1, e2) for the unit direction s0 (deterministic choice).
void chart_basis(const Eigen::Vector3d& s0, Eigen::Vector3d& e1, Eigen::Vector3d& e2);

/// Triangles of a superquadric on an (eta, omega) grid (nu x nv quads, poles closed).
SurfaceTriangles superquadric_triangles(const Superquadric& sq, int nu, int nv);

}  // namespace softgrasp
