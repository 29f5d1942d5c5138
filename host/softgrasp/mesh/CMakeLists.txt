# Triangle meshes (scans): reading OBJ/STL/PLY with Debian's assimp, checks, curvature, the mesh
# surface of synthesis, superquadric fitting, generated test shapes. Its own library because it
# links assimp.
#
# The object schema (io/eval_input.cpp, part of softgrasp_core) reads `object: {mesh: ...}`
# through mesh_object.hpp, so softgrasp_core links this library too: a cycle of two static
# libraries, which CMake supports (it repeats them on the link line). Every program linking
# softgrasp_core can then read mesh objects without naming this library.
find_package(assimp REQUIRED)
file(GLOB SOFTGRASP_MESH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(softgrasp_mesh STATIC ${SOFTGRASP_MESH_SOURCES})
target_include_directories(softgrasp_mesh PUBLIC ${CMAKE_SOURCE_DIR}/host)
target_link_libraries(softgrasp_mesh PUBLIC softgrasp_core PRIVATE assimp::assimp)
target_link_libraries(softgrasp_core PUBLIC softgrasp_mesh)

# softgrasp-shapes: writes the generated test objects (examples/objects/*.ply).
add_executable(softgrasp-shapes ${CMAKE_SOURCE_DIR}/host/apps/softgrasp_shapes.cpp)
target_link_libraries(softgrasp-shapes PRIVATE softgrasp_mesh CLI11::CLI11)
set_target_properties(softgrasp-shapes PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

set(SOFTGRASP_MODULE_LIBS ${SOFTGRASP_MODULE_LIBS} softgrasp_mesh PARENT_SCOPE)
