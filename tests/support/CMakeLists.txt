# Test support that must be compiled: the pseudo-terminal harness for libserialport
# (serial_pty/README.md). Outputs land in <build>/tests/support/.
add_library(sg_pty_shim SHARED serial_pty/modem_shim.c)
target_link_libraries(sg_pty_shim PRIVATE ${CMAKE_DL_LIBS})
add_executable(sg-pty-ns serial_pty/pty_ns.c)
# Never sanitized: the shim is preloaded into every process of a test, sanitized or not, and a
# preloaded libasan-linked object would have to come first in the library list.
foreach(t sg_pty_shim sg-pty-ns)
  set_target_properties(${t} PROPERTIES COMPILE_OPTIONS "-Wall;-Wextra;-Werror" LINK_OPTIONS ""
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/support
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/support)
endforeach()
# Paths are built with snprintf into PATH_MAX buffers: a truncated path makes the following
# syscall fail with a message, which is the wanted behaviour.
target_compile_options(sg-pty-ns PRIVATE -Wno-format-truncation)

