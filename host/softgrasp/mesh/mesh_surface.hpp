#pragma once
// A closed triangle mesh behind the Surface interface (geometry/surface.hpp).
//
// Geometry between the vertices. Positions are the flat triangles' (piecewise linear, exact to
// the mesh); normals and curvatures are interpolated from the vertices' quadric fits
// (mesh_curvature.hpp) with the barycentric coordinates lambda of the point (Phong):
//   n = normalize(sum lambda_i n_i),   S = P (sum lambda_i S_i) P,   S_i = k1 d1 d1^T + k2 d2 d2^T
// (P = I - n n^T), so the normal and the Hertz radii move continuously over the surface.
//
// Chart (continuous synthesis). The mesh is star-shaped about its centroid c (checked): the
// contact at chart coordinates (a, b) is where the ray from c along q = s0 + a e1 + b e2 crosses
// the mesh, found by the AABB tree below. Inside the crossed triangle (normal n_f):
//   p = c + t s,  t = n_f . (v0 - c) / (n_f . s),   dp = t (ds - s (n_f . ds) / (n_f . s)),
//   ds/da = (I - s s^T) e1 / |q|,   dn = (I - n n^T) (sum dlambda_i n_i) / |sum lambda_i n_i|
// with dlambda the barycentric coordinates' (constant) gradient on the triangle: exact first
// derivatives of the piecewise-smooth functions the program evaluates. They jump across
// triangle edges by O(h) (position) and O(h^2) (normal): the planner re-evaluates every local
// optimum exactly and keeps the start when the program does not improve it.
//
// Closest point: an axis-aligned bounding-box tree over the triangles (median split), exact
// point-triangle distances (Ericson, Real-Time Collision Detection, 5.1.5); the sign from the
// interpolated normal at the closest point. Sampling candidates: the vertices plus the
// centroids of an L x L barycentric subdivision of every triangle (near-uniform when the
// triangles are).

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "softgrasp/geometry/surface.hpp"
#include "softgrasp/mesh/mesh_curvature.hpp"
#include "softgrasp/mesh/triangle_mesh.hpp"

namespace softgrasp {

/// Where the mesh came from (written back into plan files).
struct MeshSource {
  std::string file;          ///< absolute path
  std::string units = "m";   ///< as declared: m or mm
};

class MeshSurface final : public Surface {
 public:
  /// Checks the mesh (check_closed_mesh: throws std::invalid_argument) and estimates its
  /// vertex curvatures.
  MeshSurface(TriangleMesh mesh, MeshSource source, const CurvatureOptions& curvature = {});

  const char* kind() const override { return "mesh"; }
  SurfacePoint point_at(const Eigen::Vector3d& p_B_m) const override;
  ClosestPoint closest(const Eigen::Vector3d& q_B_m) const override;
  SurfaceChart chart_at(const Eigen::Vector3d& p_B_m) const override;
  ChartPoint chart_point(const SurfaceChart& chart, double a, double b) const override;
  std::vector<Eigen::Vector3d> candidates(int m) const override;
  double volume_m3() const override { return volume_m3_; }
  Eigen::Matrix3d inertia_kg_m2(double mass_kg) const override;
  double extent_m() const override { return extent_m_; }
  SurfaceTriangles triangles() const override;
  nlohmann::json schema_json() const override;

  const TriangleMesh& mesh() const { return mesh_; }
  const std::vector<VertexCurvature>& vertex_curvatures() const { return curv_; }
  const Eigen::Vector3d& centre_m() const { return centre_; }
  /// The object frame is the file's, moved to the solid's centroid: this is that centroid in
  /// the file's coordinates [m] (after units).
  const Eigen::Vector3d& centroid_in_file_m() const { return source_centroid_; }
  /// Geometry at barycentric coordinates (l0, l1, l2) of triangle t.
  SurfacePoint point_on_triangle(int t, const Eigen::Vector3d& lambda) const;
  /// The triangle a ray from the centre along d crosses, and the crossing's barycentric
  /// coordinates (false only if none is found, which a checked mesh rules out).
  bool ray_from_centre(const Eigen::Vector3d& d, int& triangle, Eigen::Vector3d& lambda, double& t) const;

 private:
  struct Node {
    Eigen::Vector3d lo, hi;
    int left = -1, right = -1;   // children, or -1 for a leaf
    int begin = 0, end = 0;      // leaf: range in order_
  };
  int build(int begin, int end);
  void nearest(int node, const Eigen::Vector3d& q, double& best_d2, int& best_t, Eigen::Vector3d& best_p) const;
  bool ray(int node, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& best_t, int& tri, Eigen::Vector3d& lambda) const;
  Eigen::Vector3d barycentric(int t, const Eigen::Vector3d& p) const;

  TriangleMesh mesh_;
  MeshSource source_;
  std::vector<VertexCurvature> curv_;
  std::vector<Eigen::Matrix3d> shape_op_;   // per vertex S_i
  std::vector<Eigen::Vector3d> face_n_;
  std::vector<double> face_area_;
  std::vector<Node> nodes_;
  std::vector<int> order_;
  Eigen::Vector3d centre_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d source_centroid_ = Eigen::Vector3d::Zero();
  double volume_m3_ = 0, extent_m_ = 0;
  Eigen::Matrix3d second_moment_ = Eigen::Matrix3d::Zero();
};

}  // namespace softgrasp
