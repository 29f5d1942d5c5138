#pragma once
// The seam between the object schema (io/eval_input.cpp, in softgrasp_core) and this module:
// `object: {mesh: {file: apple_scan.ply, units: mm}}` becomes a MeshSurface here. The core
// calls it; the link is declared in this folder's CMakeLists.txt (softgrasp_core links
// softgrasp_mesh, a cycle of static libraries that CMake resolves), so every program that reads
// object files can read meshes without knowing about assimp.

#include <memory>
#include <string>

#include "softgrasp/geometry/surface.hpp"

namespace softgrasp {

/// Reads, checks and prepares a mesh object. `units`: "m" or "mm". Throws std::invalid_argument
/// naming the problem (unknown units, unreadable file, empty, open, flipped, wrong size, ...).
std::shared_ptr<const Surface> load_mesh_surface(const std::string& path, const std::string& units);

}  // namespace softgrasp
