// The engine's input errors as swarmnav._core.EngineError: a ValueError (so that existing
// handlers keep working) with the attributes what ("world", "robot", "obstacle"), index (−1 for
// world settings), field (the setting at fault, may be "") and reason (the message without the
// item's name), from which Python names the scenario key path; other_what and other_index name
// the item it conflicts with (a start overlap: "robot" or "obstacle"; "" and −1 if none).
#include <pybind11/pybind11.h>

#include "engine/errors.hpp"

namespace py = pybind11;

namespace {

PyObject* engine_error = nullptr;  // the type, kept for the interpreter's lifetime

}  // namespace

void register_errors(py::module_& m) {
  engine_error = PyErr_NewExceptionWithDoc(
      "swarmnav._core.EngineError",
      "A bad engine input: attributes what, index, field, reason, other_what, other_index; str() is the "
      "one-line message.",
      PyExc_ValueError, nullptr);
  if (!engine_error) throw py::error_already_set();
  m.add_object("EngineError", py::handle(engine_error));
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const swarmnav::EngineError& e) {
      py::object error = py::reinterpret_borrow<py::object>(engine_error)(e.what());
      error.attr("what") = e.item();
      error.attr("index") = e.index();
      error.attr("field") = e.field();
      error.attr("reason") = e.reason();
      error.attr("other_what") = e.otherItem();
      error.attr("other_index") = e.otherIndex();
      PyErr_SetObject(engine_error, error.ptr());
    }
  });
}
