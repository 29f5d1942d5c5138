# softgrasp_can: host CAN access (can_bus.hpp) with its three backends (SocketCAN, SLCAN over
# libserialport, the simulated bus and its hub), candump logs, and the tools softgrasp-canhub,
# softgrasp-candump and softgrasp-canplayer. The SLCAN codec is the firmware's own
# (firmware/core/slcan.c, compiled in here because firmware/ is configured after host/).
find_package(Threads REQUIRED)
add_library(softgrasp_can STATIC
  can_bus.cpp can_hub.cpp can_log.cpp sim_bus.cpp slcan_bus.cpp socketcan_bus.cpp
  ${CMAKE_SOURCE_DIR}/firmware/core/slcan.c)
target_include_directories(softgrasp_can PUBLIC ${CMAKE_SOURCE_DIR}/host ${CMAKE_SOURCE_DIR}/firmware/core/include)
target_link_libraries(softgrasp_can PUBLIC softgrasp_serial Threads::Threads)

foreach(tool canhub candump canplayer)
  add_executable(softgrasp-${tool} ${CMAKE_SOURCE_DIR}/host/apps/softgrasp_${tool}.cpp)
  target_link_libraries(softgrasp-${tool} PRIVATE softgrasp_can softgrasp_version CLI11::CLI11)
  set_target_properties(softgrasp-${tool} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endforeach()

set(SOFTGRASP_MODULE_LIBS ${SOFTGRASP_MODULE_LIBS} softgrasp_can PARENT_SCOPE)
