#include "softgrasp/mesh/mesh_curvature.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "softgrasp/geometry/surface.hpp"

namespace softgrasp {

std::vector<VertexCurvature> estimate_vertex_curvatures(const TriangleMesh& mesh, const CurvatureOptions& options) {
  const size_t nv = mesh.vertices_m.size();
  const std::vector<std::vector<int>> ring1 = vertex_neighbours(mesh);
  // First normals: area-weighted face normals (the cross product's length is twice the area).
  std::vector<Eigen::Vector3d> n0(nv, Eigen::Vector3d::Zero());
  for (const auto& f : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices_m[static_cast<size_t>(f[0])];
    const Eigen::Vector3d& b = mesh.vertices_m[static_cast<size_t>(f[1])];
    const Eigen::Vector3d& c = mesh.vertices_m[static_cast<size_t>(f[2])];
    const Eigen::Vector3d w = (b - a).cross(c - a);
    for (int v : f) n0[static_cast<size_t>(v)] += w;
  }
  std::vector<VertexCurvature> out(nv);
  std::vector<int> mark(nv, -1), hood, frontier, next;
  for (size_t v = 0; v < nv; ++v) {
    // Rings of v.
    hood.clear();
    frontier.assign(1, static_cast<int>(v));
    mark[v] = static_cast<int>(v);
    for (int r = 0; r < 8 && !frontier.empty(); ++r) {
      if (r >= options.rings && static_cast<int>(hood.size()) >= options.min_points) break;
      next.clear();
      for (int u : frontier)
        for (int w : ring1[static_cast<size_t>(u)])
          if (mark[static_cast<size_t>(w)] != static_cast<int>(v)) {
            mark[static_cast<size_t>(w)] = static_cast<int>(v);
            hood.push_back(w);
            next.push_back(w);
          }
      frontier.swap(next);
    }
    VertexCurvature& vc = out[v];
    const Eigen::Vector3d n = n0[v].normalized();
    Eigen::Vector3d t1, t2;
    chart_basis(n, t1, t2);
    const Eigen::Vector3d& p0 = mesh.vertices_m[v];
    Eigen::MatrixXd M(static_cast<Eigen::Index>(hood.size()), 5);
    Eigen::VectorXd rhs(static_cast<Eigen::Index>(hood.size()));
    double scale = 0;
    for (int w : hood) scale = std::max(scale, (mesh.vertices_m[static_cast<size_t>(w)] - p0).norm());
    if (!(scale > 0)) scale = 1;
    for (size_t i = 0; i < hood.size(); ++i) {
      // Scaled coordinates keep the normal equations well conditioned.
      const Eigen::Vector3d d = (mesh.vertices_m[static_cast<size_t>(hood[i])] - p0) / scale;
      const double x = d.dot(t1), y = d.dot(t2), w = d.dot(n);
      M.row(static_cast<Eigen::Index>(i)) << x * x, x * y, y * y, x, y;
      rhs[static_cast<Eigen::Index>(i)] = w;
    }
    Eigen::VectorXd c = Eigen::VectorXd::Zero(5);
    if (hood.size() >= 5) c = M.colPivHouseholderQr().solve(rhs);
    const double A = c[0] / scale, B = c[1] / scale, C = c[2] / scale, D = c[3], E = c[4];
    const double g = std::sqrt(1 + D * D + E * E);
    Eigen::Matrix2d I, II;
    I << 1 + D * D, D * E, D * E, 1 + E * E;
    II << 2 * A, B, B, 2 * C;
    II /= g;
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix2d> es(-II, I);
    const Eigen::Vector2d k = es.eigenvalues();          // ascending
    const Eigen::Matrix2d V = es.eigenvectors();
    vc.n_B = (n - D * t1 - E * t2).normalized();
    vc.kappa1_per_m = k[1];
    vc.kappa2_per_m = k[0];
    // Principal direction: the parameter-space eigenvector mapped by the graph's tangents.
    const Eigen::Vector3d Xx = t1 + D * n, Xy = t2 + E * n;
    Eigen::Vector3d d1 = V(0, 1) * Xx + V(1, 1) * Xy;
    d1 -= d1.dot(vc.n_B) * vc.n_B;
    if (!(d1.norm() > 0)) chart_basis(vc.n_B, d1, vc.d2_B);
    vc.d1_B = d1.normalized();
    vc.d2_B = vc.n_B.cross(vc.d1_B);
  }
  return out;
}

}  // namespace softgrasp
