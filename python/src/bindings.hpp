#pragma once
// The parts of the extension module softgrasp._softgrasp (python/src/module.cpp puts them together).
#include <pybind11/pybind11.h>

void bind_documents(pybind11::module_& m);
void bind_force_solver(pybind11::module_& m);
void bind_surface(pybind11::module_& m);
