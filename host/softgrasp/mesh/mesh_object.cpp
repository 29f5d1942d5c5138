#include "softgrasp/mesh/mesh_object.hpp"

#include <filesystem>
#include <system_error>

#include "softgrasp/mesh/mesh_file.hpp"
#include "softgrasp/mesh/mesh_surface.hpp"

namespace softgrasp {

std::shared_ptr<const Surface> load_mesh_surface(const std::string& path, const std::string& units) {
  const double scale = unit_scale_m(units);
  TriangleMesh m = read_mesh_file(path, scale);
  // MeshSource::file is absolute (mesh_surface.hpp): plan files echo it, and a plan written to
  // another directory than its input must still find the mesh when eval or sim --hold re-read it.
  std::error_code ec;
  const std::filesystem::path abs = std::filesystem::absolute(path, ec);
  return std::make_shared<MeshSurface>(std::move(m), MeshSource{ec ? path : abs.lexically_normal().string(), units});
}

}  // namespace softgrasp
