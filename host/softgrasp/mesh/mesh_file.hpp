#pragma once
// Mesh files: OBJ, STL (ASCII and binary) and PLY (ASCII and binary) read through Debian's
// assimp (libassimp-dev 5.2), and written as binary little-endian PLY by a small writer of our
// own (the generated test objects, examples/objects/).
//
// Units are the caller's: a scan says nothing reliable about them, so the object schema
// requires `units: m | mm` and the reader scales by it (unit_scale_m). Every triangle of every
// mesh in the file is kept; assimp's node transforms are applied and coincident vertices
// merged (weld_vertices). A file with vertices but no triangles is read
// as a point cloud (a TriangleMesh without triangles), which `softgrasp fit shape` accepts.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "softgrasp/mesh/triangle_mesh.hpp"

namespace softgrasp {

/// Metres per file unit for "m" or "mm"; throws std::invalid_argument for anything else.
double unit_scale_m(const std::string& units);

/// Reads every vertex and triangle of the file, scaled to metres, welded. Throws
/// std::invalid_argument naming the problem ("cannot read ...: assimp's message", "empty").
/// The result may have no triangles (a point cloud); it is not checked (check_closed_mesh).
TriangleMesh read_mesh_file(const std::string& path, double scale_m);

/// Writes binary little-endian PLY (vertices in metres times 1/scale_m, triangles). Throws
/// std::invalid_argument when the file cannot be written.
void write_ply(const std::string& path, const TriangleMesh& mesh, double scale_m = 1.0);

}  // namespace softgrasp
