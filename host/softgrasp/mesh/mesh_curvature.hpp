#pragma once
// Per-vertex normals and principal curvatures of a triangle mesh by local quadric fits
// (Goldfeather & Interrante 2004, "A novel cubic-order algorithm for approximating principal
// direction vectors", section 3: the quadratic variant; Meek & Walton 2000 for its O(h^2)
// accuracy on regular meshes).
//
// At vertex v, with a first normal n0 (area-weighted face normals) and a tangent frame
// (t1, t2, n0), the vertices of the two-ring (more rings until at least 12 points) are fitted
// in least squares by the height function
//     w(x, y) = A x^2 + B x y + C y^2 + D x + E y        (x, y, w: coordinates in that frame)
// The linear terms absorb the error of n0. The surface normal at v is then (-D, -E, 1)
// normalised, the first and second fundamental forms are
//     I = [[1 + D^2, D E], [D E, 1 + E^2]],   II = [[2A, B], [B, 2C]] / sqrt(1 + D^2 + E^2)
// and the principal curvatures are the generalised eigenvalues of (-II, I): the sign makes a
// convex surface (w curving away from the outward normal) positive, as in geometry/superquadric.hpp.
// The fit uses every neighbour equally: on a noisy scan the two-ring averages the noise out
// (widen `rings` for coarser noise).

#include <Eigen/Core>
#include <vector>

#include "softgrasp/mesh/triangle_mesh.hpp"

namespace softgrasp {

struct VertexCurvature {
  Eigen::Vector3d n_B;               ///< unit outward normal
  double kappa1_per_m = 0;           ///< larger principal curvature [1/m]
  double kappa2_per_m = 0;           ///< smaller one [1/m]
  Eigen::Vector3d d1_B;              ///< unit principal direction of kappa1 (tangent)
  Eigen::Vector3d d2_B;              ///< = n x d1
};

struct CurvatureOptions {
  int rings = 2;                     ///< neighbourhood of the fit (rings of the vertex)
  int min_points = 12;               ///< add rings until this many neighbours
};

/// One entry per vertex (the mesh should be closed and oriented: check_closed_mesh).
std::vector<VertexCurvature> estimate_vertex_curvatures(const TriangleMesh& mesh, const CurvatureOptions& options = {});

}  // namespace softgrasp
