# Test support: shared helpers that are built (e.g. the pseudo-terminal shims), when present.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/support/CMakeLists.txt)
  add_subdirectory(support)
endif()

# One CMocka suite per source module: tests/host/<module>/test_<name>.cpp mirrors
# host/softgrasp/<module>/<name>.{hpp,cpp}. Every test_*.cpp becomes one executable, linked with
# the core and every module library (SOFTGRASP_MODULE_LIBS, see host/CMakeLists.txt).
file(GLOB_RECURSE SOFTGRASP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/host/test_*.cpp)
foreach(src ${SOFTGRASP_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE softgrasp_core ${SOFTGRASP_MODULE_LIBS} PkgConfig::CMOCKA)
  # Host suites may call the firmware's portable core (e.g. the simulated hand vs its kinematics).
  if(TARGET firmware_core)
    target_link_libraries(${name} PRIVATE firmware_core)
    target_compile_definitions(${name} PRIVATE SOFTGRASP_WITH_FIRMWARE_CORE=1)
  endif()
  target_compile_definitions(${name} PRIVATE
    SOFTGRASP_BIN="${CMAKE_BINARY_DIR}/bin/softgrasp"
    SOFTGRASP_EXAMPLES="${CMAKE_SOURCE_DIR}/examples"
    SOFTGRASP_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    SOFTGRASP_BENCH_DIR="${CMAKE_BINARY_DIR}/bench"
    SOFTGRASP_BUILD_DIR="${CMAKE_BINARY_DIR}"
    SOFTGRASP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_test(NAME ${name} COMMAND ${name})
endforeach()

# Firmware suites (C11): tests/firmware/test_<module>.c mirrors firmware/core/<module>.c and
# links the host build of the portable core (target firmware_core, from firmware/CMakeLists.txt).
if(TARGET firmware_core)
  file(GLOB_RECURSE SOFTGRASP_FW_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/firmware/test_*.c)
  foreach(src ${SOFTGRASP_FW_TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/firmware)
    target_link_libraries(${name} PRIVATE firmware_core PkgConfig::CMOCKA m)
    target_compile_definitions(${name} PRIVATE SOFTGRASP_BUILD_DIR="${CMAKE_BINARY_DIR}" SOFTGRASP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
    add_test(NAME ${name} COMMAND ${name})
  endforeach()
endif()

# The Python package's pytest suite (python/tests), when the package is built: one executable
# script build/tests/test_python that tests/run_suites.sh runs and counts like the others.
if(SOFTGRASP_PYTHON_BUILT)
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/python_suite.sh.in ${CMAKE_BINARY_DIR}/tests/test_python @ONLY
                 FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
  add_test(NAME test_python COMMAND ${CMAKE_BINARY_DIR}/tests/test_python)
endif()

# The documentation check (tests/docs/check_docs.py): every relative link and anchor of README.md
# and docs/ resolves, no machine-local paths, and every command of their sh blocks runs (or its
# program's --help lists the options it uses). One script, build/tests/test_docs, that
# tests/run_suites.sh runs and counts like the others (a CMocka-style summary).
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/docs/test_docs.sh.in ${CMAKE_BINARY_DIR}/tests/test_docs @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
add_test(NAME test_docs COMMAND ${CMAKE_BINARY_DIR}/tests/test_docs)

# The module layers (tools/check_layers.py, docs/architecture.md): no include against the
# declared direction, the firmware core free of port, vendor and OS headers; the check itself is
# tested on planted violations. One script, build/tests/test_layers.
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/layers/test_layers.sh.in ${CMAKE_BINARY_DIR}/tests/test_layers @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
add_test(NAME test_layers COMMAND ${CMAKE_BINARY_DIR}/tests/test_layers)
