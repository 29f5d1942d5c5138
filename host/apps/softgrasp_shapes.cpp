// softgrasp-shapes: writes the test objects the project generates itself (no downloads), as
// binary PLY in millimetres: pepper_lobed.ply and apple_dimpled.ply (mesh/test_shapes.hpp).
//   softgrasp-shapes --out-dir examples/objects [--subdivisions 4]
// Exit 0, or 2 with a message when the directory cannot be written.
#include <CLI/CLI.hpp>

#include <iostream>
#include <stdexcept>

#include "softgrasp/mesh/mesh_file.hpp"
#include "softgrasp/mesh/test_shapes.hpp"
#include "tool_main.hpp"

int main(int argc, char** argv) {
  CLI::App app{"softgrasp-shapes: write the generated produce meshes (pepper_lobed.ply, apple_dimpled.ply)"};
  softgrasp::tool::prepare_app(app, "softgrasp-shapes");
  std::string dir = ".";
  int sub = 4;
  app.add_option("--out-dir", dir, "directory to write into (default .)");
  app.add_option("--subdivisions", sub, "icosphere subdivisions: 20 4^s triangles (default 4: 5120)")->check(CLI::Range(1, 6));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return softgrasp::tool::parse_exit("softgrasp-shapes", app, e);
  }
  try {
    softgrasp::write_ply(dir + "/pepper_lobed.ply", softgrasp::lobed_pepper_mesh(sub), 1e-3);
    softgrasp::write_ply(dir + "/apple_dimpled.ply", softgrasp::dimpled_apple_mesh(sub), 1e-3);
  } catch (const std::invalid_argument& e) {
    std::cerr << "softgrasp-shapes: " << e.what() << "\n";
    return 2;
  }
  std::cout << "wrote " << dir << "/pepper_lobed.ply and " << dir << "/apple_dimpled.ply (units mm)\n";
  return 0;
}
