#include "softgrasp/mesh/mesh_object.hpp"

#include "softgrasp/mesh/mesh_file.hpp"
#include "softgrasp/mesh/mesh_surface.hpp"

namespace softgrasp {

std::shared_ptr<const Surface> load_mesh_surface(const std::string& path, const std::string& units) {
  const double scale = unit_scale_m(units);
  TriangleMesh m = read_mesh_file(path, scale);
  return std::make_shared<MeshSurface>(std::move(m), MeshSource{path, units});
}

}  // namespace softgrasp
