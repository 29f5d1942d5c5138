// softgrasp._softgrasp: the compiled half of the Python package (python/softgrasp/ is the other:
// the documented functions, which turn dicts into the JSON text these take).
// Errors: softgrasp::InputError and std::invalid_argument (the CLI's exit 2) become
// softgrasp.InputError (a ValueError) with the dotted path of the offending field in `.field`
// ("" when the message is about the document as a whole).
#include <pybind11/pybind11.h>

#include <stdexcept>

#include "bindings.hpp"
#include "softgrasp/common/error.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_softgrasp, m) {
  m.doc() = "softgrasp's C++ library (the package softgrasp wraps it; import that)";
  static py::exception<softgrasp::InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    auto raise = [](const std::string& field, const char* what) {
      py::object e = py::reinterpret_borrow<py::object>(input_error.ptr())(what);
      e.attr("field") = field;
      PyErr_SetObject(input_error.ptr(), e.ptr());
    };
    try {
      if (p) std::rethrow_exception(p);
    } catch (const softgrasp::InputError& e) {
      raise(e.field(), e.what());
    } catch (const std::invalid_argument& e) {
      raise("", e.what());
    }
  });
  bind_documents(m);
  bind_force_solver(m);
  bind_surface(m);
}
