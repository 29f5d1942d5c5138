#pragma once
// A triangle mesh as the object model of a scanned fruit, and the checks that make it one.
//
// Synthesis needs a closed, consistently oriented, outward-facing surface that every ray from
// one centre crosses once (its charts are radial: geometry/surface.hpp). check_closed_mesh
// rejects, with a message naming the triangle or edge and the fix:
//   - no triangles (an empty file, or a point cloud: use `softgrasp fit shape` for those),
//   - degenerate triangles (a repeated vertex or zero area),
//   - an open boundary: an edge used by one triangle only (a hole in the scan),
//   - a non-manifold edge (used by more than two triangles),
//   - inconsistent orientation: an edge traversed twice in the same direction (a flipped
//     triangle: its normal points the other way from its neighbour's),
//   - inside-out winding (negative enclosed volume),
//   - more than one connected piece,
//   - a size that is implausible for produce in metres (the units were wrong),
//   - a surface not star-shaped about its centroid (some triangle faces away from it).

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace softgrasp {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices_m;       ///< positions [m]
  std::vector<std::array<int, 3>> triangles;     ///< vertex indices, counter-clockwise seen from outside
};

/// Plausible overall size of a grasped object [m]: the bounding box diagonal must lie within.
inline constexpr double kMeshMinSize_m = 0.005;
inline constexpr double kMeshMaxSize_m = 1.0;

/// Merges vertices at identical positions (STL stores every triangle's corners separately) and
/// drops vertices no triangle uses; triangle indices are remapped.
TriangleMesh weld_vertices(const TriangleMesh& mesh);

/// Throws std::invalid_argument naming the first problem of the list above.
void check_closed_mesh(const TriangleMesh& mesh);

/// Enclosed volume [m^3] (divergence theorem; negative when the winding is inside-out).
double mesh_volume_m3(const TriangleMesh& mesh);

/// Centroid of the enclosed solid [m].
Eigen::Vector3d mesh_centroid_m(const TriangleMesh& mesh);

/// Second moment  integral of x x^T dV  of the enclosed solid about the origin [m^5].
Eigen::Matrix3d mesh_second_moment_m5(const TriangleMesh& mesh);

/// Unit outward normal and area [m^2] of triangle t.
Eigen::Vector3d triangle_normal(const TriangleMesh& mesh, int t);
double triangle_area_m2(const TriangleMesh& mesh, int t);

/// Vertex neighbours (one ring), sorted, for each vertex.
std::vector<std::vector<int>> vertex_neighbours(const TriangleMesh& mesh);

/// Mean edge length [m] (the mesh size h of convergence statements).
double mean_edge_length_m(const TriangleMesh& mesh);

}  // namespace softgrasp
