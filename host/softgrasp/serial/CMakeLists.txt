# softgrasp_serial: serial_port.hpp implemented with libserialport (Debian libserialport-dev).
pkg_check_modules(LIBSERIALPORT REQUIRED IMPORTED_TARGET libserialport)
add_library(softgrasp_serial STATIC serial_port.cpp)
target_include_directories(softgrasp_serial PUBLIC ${CMAKE_SOURCE_DIR}/host)
target_link_libraries(softgrasp_serial PUBLIC PkgConfig::LIBSERIALPORT)
set(SOFTGRASP_MODULE_LIBS ${SOFTGRASP_MODULE_LIBS} softgrasp_serial PARENT_SCOPE)
