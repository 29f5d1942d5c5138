# softgrasp_flash: firmware images, the AN3155 client, the chip table, the flash procedure and the
# simulated bootloader; executables softgrasp-flash and softgrasp-sim-bootloader (bin/).
# Links softgrasp_serial (../serial): module folders are added alphabetically, so that target is
# defined after this one; CMake resolves target names at generate time.
add_library(softgrasp_flash STATIC image.cpp chips.cpp stm32_bootloader.cpp flasher.cpp sim_bootloader.cpp)
target_include_directories(softgrasp_flash PUBLIC ${CMAKE_SOURCE_DIR}/host)
# Only headers of softgrasp_core (common/error.hpp): no Eigen/Ipopt behind the flasher.
target_link_libraries(softgrasp_flash PUBLIC softgrasp_serial)

# The progress bar's one source file (also in softgrasp_core) compiled in, so that the tool does
# not pull in the numerics library.
add_executable(softgrasp-flash ${CMAKE_SOURCE_DIR}/host/apps/softgrasp_flash.cpp ${CMAKE_SOURCE_DIR}/host/softgrasp/common/progress_bar.cpp)
target_link_libraries(softgrasp-flash PRIVATE softgrasp_flash softgrasp_version CLI11::CLI11)
add_executable(softgrasp-sim-bootloader ${CMAKE_SOURCE_DIR}/host/apps/softgrasp_sim_bootloader.cpp)
target_link_libraries(softgrasp-sim-bootloader PRIVATE softgrasp_flash softgrasp_version CLI11::CLI11)
set_target_properties(softgrasp-flash softgrasp-sim-bootloader PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

set(SOFTGRASP_MODULE_LIBS ${SOFTGRASP_MODULE_LIBS} softgrasp_flash PARENT_SCOPE)
