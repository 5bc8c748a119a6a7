// The extension module swarmnav._core: a thin layer; the Python package wraps it.
#include <pybind11/pybind11.h>

namespace py = pybind11;

void register_world(py::module_& m);
void register_controller(py::module_& m);
void register_errors(py::module_& m);
void register_python_controller(py::module_& m);
void register_terms(py::module_& m);

PYBIND11_MODULE(_core, m) {
  m.doc() = "swarmnav engine (C++): world, sensing, controllers";
  register_errors(m);
  register_controller(m);
  register_world(m);
  register_python_controller(m);
  register_terms(m);
}
