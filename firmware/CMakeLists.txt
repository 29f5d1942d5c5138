# Host build of the firmware: the portable core as a static library (firmware_core, linked by
# every tests/firmware/test_fw_*.c suite), the POSIX port as a process, and the sanitized
# fuzz smoke runner (test_fw_fuzz_smoke, run by `make test`). The ARM cross builds are in
# firmware.mk (`make firmware`).
set(SG_FW_WARNINGS -Wall -Wextra -Werror -Wshadow -Wdouble-promotion -Wstrict-prototypes -Wmissing-prototypes)
set(SG_FW_CORE_SOURCES
  core/dynamixel.c core/ft_sensor.c core/hand.c core/hand_config.c core/kinematics.c
  core/pd_control.c core/servo_map.c core/slcan.c core/supervisor.c)
list(TRANSFORM SG_FW_CORE_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)

add_library(firmware_core STATIC ${SG_FW_CORE_SOURCES})
target_include_directories(firmware_core PUBLIC core/include ports)
target_compile_definitions(firmware_core PUBLIC SG_PORT=SG_PORT_POSIX)
target_compile_options(firmware_core PRIVATE ${SG_FW_WARNINGS})
set_target_properties(firmware_core PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_link_libraries(firmware_core PUBLIC m)

# hand_protocol.h is shared with the host tools (C++17): compile it as C++ with the strictest
# flags here, so a change that breaks C++ users breaks this build.
add_library(firmware_protocol_cxx_check OBJECT tools/hand_protocol_check.cpp)
target_include_directories(firmware_protocol_cxx_check PRIVATE core/include)
target_compile_options(firmware_protocol_cxx_check PRIVATE -Wall -Wextra -Werror -pedantic -Wconversion -Wno-sign-conversion)

# The core as a Linux process (ports/posix): CAN as SLCAN datagrams on a Unix socket, servo
# buses on Unix sockets. See ports/posix/port_posix.c.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/ports/posix/main_posix.c)
add_executable(softgrasp_fw_posix ports/posix/main_posix.c ports/posix/port_posix.c ports/posix/can_unix.c)
target_link_libraries(softgrasp_fw_posix PRIVATE firmware_core softgrasp_version)  # --version (host/softgrasp/common/version.h)
target_compile_options(softgrasp_fw_posix PRIVATE ${SG_FW_WARNINGS})
target_compile_definitions(softgrasp_fw_posix PRIVATE _GNU_SOURCE)
set_target_properties(softgrasp_fw_posix PROPERTIES C_STANDARD 11 RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endif()

# Fuzz smoke: every parser target driven by a deterministic mutator for a bounded number of
# inputs, the core compiled again with ASan + UBSan; a CMocka suite so run_suites.sh counts it.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_smoke.c)
add_executable(test_fw_fuzz_smoke fuzz/fuzz_smoke.c fuzz/fuzz_targets.c fuzz/fuzz_control.c fuzz/fuzz_seeds.c ${SG_FW_CORE_SOURCES})
# fw_sim.h (tests/firmware): the simulated devices the control target answers the hand with
target_include_directories(test_fw_fuzz_smoke PRIVATE core/include ports fuzz ${CMAKE_SOURCE_DIR}/tests/firmware)
target_compile_definitions(test_fw_fuzz_smoke PRIVATE SG_PORT=SG_PORT_POSIX)
target_compile_options(test_fw_fuzz_smoke PRIVATE ${SG_FW_WARNINGS} -O1 -g -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
target_link_options(test_fw_fuzz_smoke PRIVATE -fsanitize=address,undefined)
target_link_libraries(test_fw_fuzz_smoke PRIVATE PkgConfig::CMOCKA m)
set_target_properties(test_fw_fuzz_smoke PROPERTIES C_STANDARD 11 RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
endif()

# Cross builds (arm-none-eabi) when the toolchain is present, so `cmake --build` alone also
# produces build/firmware/*.elf for the QEMU boot test.
find_program(SG_ARM_GCC arm-none-eabi-gcc)
if(SG_ARM_GCC AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/firmware.mk)
  add_custom_target(firmware_cross ALL
    COMMAND ${CMAKE_COMMAND} -E env --unset=MAKEFLAGS --unset=MFLAGS
            make --no-print-directory -f ${CMAKE_CURRENT_SOURCE_DIR}/firmware.mk
            SRC=${CMAKE_SOURCE_DIR} OUT=${CMAKE_BINARY_DIR}/firmware
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
    COMMENT "cross-compiling firmware (firmware/firmware.mk)" VERBATIM)
endif()

# The CAN protocol as a DBC file (cantools, SavvyCAN, Vector tools), generated from
# hand_protocol.h at every build that changes it: ${CMAKE_BINARY_DIR}/telemetry/softgrasp_hand.dbc
# (tools/hand_protocol_dbc.cpp says how; a field it describes wrongly fails the build).
add_executable(hand_protocol_dbc tools/hand_protocol_dbc.cpp)
target_include_directories(hand_protocol_dbc PRIVATE core/include)
target_compile_options(hand_protocol_dbc PRIVATE -Wall -Wextra -Werror)
set(SOFTGRASP_DBC ${CMAKE_BINARY_DIR}/telemetry/softgrasp_hand.dbc)
add_custom_command(OUTPUT ${SOFTGRASP_DBC}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/telemetry
  COMMAND hand_protocol_dbc ${SOFTGRASP_DBC}
  DEPENDS hand_protocol_dbc ${CMAKE_CURRENT_SOURCE_DIR}/core/include/softgrasp_fw/hand_protocol.h
  COMMENT "softgrasp: CAN database ${SOFTGRASP_DBC} from hand_protocol.h")
add_custom_target(softgrasp_dbc ALL DEPENDS ${SOFTGRASP_DBC})
