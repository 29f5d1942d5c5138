# softgrasp_plant: the hand's hardware in the loop. The simulated devices (ax12_servo,
# dynamixel_bus_device, ft_sensor_device: the device side of Dynamixel Protocol 1.0 and of the
# ATI NETCANOEM-style F/T protocol, docs/plant.md) and the coupling to the simulator.
# Every *.cpp of this folder is in the library (glob), so several authors add files without
# editing each other's lines; the softgrasp-plant executable and its LCM link lines follow below.
file(GLOB SOFTGRASP_PLANT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(softgrasp_plant STATIC ${SOFTGRASP_PLANT_SOURCES})
target_include_directories(softgrasp_plant PUBLIC ${CMAKE_SOURCE_DIR}/host ${CMAKE_SOURCE_DIR}/firmware/core/include)
target_link_libraries(softgrasp_plant PUBLIC softgrasp_core softgrasp_can)

set(SOFTGRASP_MODULE_LIBS ${SOFTGRASP_MODULE_LIBS} softgrasp_plant PARENT_SCOPE)

# ---- helper "plant": the plant model (plant.cpp, servo_controller.cpp, timing_stats.cpp) reads
# the firmware's hand_config.c (firmware_core, through softgrasp_comm) and fills the LCM types
# plant_command_t / plant_state_t (softgrasp_lcm_cpp, through softgrasp_comm).
target_link_libraries(softgrasp_plant PUBLIC softgrasp_comm)
add_executable(softgrasp-plant ${CMAKE_SOURCE_DIR}/host/apps/softgrasp_plant.cpp)
target_link_libraries(softgrasp-plant PRIVATE softgrasp_plant softgrasp_comm CLI11::CLI11)
set_target_properties(softgrasp-plant PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
if(SOFTGRASP_SANITIZE)
  target_compile_options(softgrasp-plant PRIVATE -fno-sanitize=vptr)  # LCM's member subscribe, as comm/CMakeLists.txt says
endif()
