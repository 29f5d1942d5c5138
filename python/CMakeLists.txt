# The Python package softgrasp (distribution softgrasp-deformable): the extension module
# softgrasp._softgrasp (pybind11, Debian's pybind11-dev) linked with softgrasp_core, and the
# pure-Python half python/softgrasp/*.py. The build lays the importable package out as
# ${CMAKE_BINARY_DIR}/python/softgrasp (PYTHONPATH=build/python), which the pytest suite
# (tests/python, run as build/tests/test_python) imports; `pip install ./python` builds the same
# module through python/setup.py.
# Python: Debian's /usr/bin/python3 by default (it sees Debian's numpy; the pyenv python3 on PATH
# does not): -DPython_EXECUTABLE=... chooses another.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.8 COMPONENTS Interpreter Development.Module QUIET)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "softgrasp: Python package not built (needs pybind11-dev and python3-dev: make deps)")
  set(SOFTGRASP_PYTHON_BUILT OFF PARENT_SCOPE)
  return()
endif()
message(STATUS "softgrasp: Python package for ${Python_EXECUTABLE} (${Python_VERSION}), pybind11 ${pybind11_VERSION}")
set(SOFTGRASP_PYTHON_BUILT ON PARENT_SCOPE)
set(SOFTGRASP_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)

# The extension links the static core (and the mesh library the core uses): their objects must
# be position-independent.
foreach(lib softgrasp_core softgrasp_mesh)
  if(TARGET ${lib})
    set_property(TARGET ${lib} PROPERTY POSITION_INDEPENDENT_CODE ON)
  endif()
endforeach()
file(GLOB SOFTGRASP_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(_softgrasp ${SOFTGRASP_PY_SOURCES})
target_link_libraries(_softgrasp PRIVATE softgrasp_core)
set(SOFTGRASP_PY_PKG_DIR ${CMAKE_BINARY_DIR}/python/softgrasp)
set_target_properties(_softgrasp PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${SOFTGRASP_PY_PKG_DIR})
# The pure-Python files, copied beside the module at every build.
file(GLOB SOFTGRASP_PY_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/softgrasp/*)
add_custom_command(TARGET _softgrasp POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E make_directory ${SOFTGRASP_PY_PKG_DIR}
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${SOFTGRASP_PY_FILES} ${SOFTGRASP_PY_PKG_DIR}
  COMMENT "softgrasp: Python package in ${SOFTGRASP_PY_PKG_DIR}")
# The pure-Python files also when only they changed.
add_custom_target(softgrasp_python_files ALL
  COMMAND ${CMAKE_COMMAND} -E make_directory ${SOFTGRASP_PY_PKG_DIR}
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${SOFTGRASP_PY_FILES} ${SOFTGRASP_PY_PKG_DIR}
  DEPENDS ${SOFTGRASP_PY_FILES})
