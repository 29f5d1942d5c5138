# softgrasp_hil: hardware-in-the-loop runs (the plan executed by the real firmware on the
# simulated plant): process supervision and the private network namespace, the firmware
# targets (POSIX process; QEMU in qemu_target.cpp), object placement, the scenarios, the chain
# that runs one, and the report. Every *.cpp of this folder is compiled (qemu_target.cpp is
# another helper's file). softgrasp-hil is the executable (host/apps/softgrasp_hil.cpp).
file(GLOB SOFTGRASP_HIL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(softgrasp_hil STATIC ${SOFTGRASP_HIL_SOURCES})
target_include_directories(softgrasp_hil PUBLIC ${CMAKE_SOURCE_DIR}/host ${CMAKE_SOURCE_DIR}/firmware/core/include)
# firmware/ports/*/port_bounds.h: the bounds each firmware target is judged by (one source).
target_include_directories(softgrasp_hil PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(softgrasp_hil PUBLIC softgrasp_comm softgrasp_can softgrasp_plant softgrasp_core)

add_executable(softgrasp-hil ${CMAKE_SOURCE_DIR}/host/apps/softgrasp_hil.cpp)
target_link_libraries(softgrasp-hil PRIVATE softgrasp_hil CLI11::CLI11)
set_target_properties(softgrasp-hil PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# Without --plan it plans examples/apple_plan.yaml of this source tree.
target_compile_definitions(softgrasp-hil PRIVATE SOFTGRASP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

set(SOFTGRASP_MODULE_LIBS ${SOFTGRASP_MODULE_LIBS} softgrasp_hil PARENT_SCOPE)
