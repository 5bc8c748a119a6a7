// Controllers and their parameter registry, by name.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <stdexcept>

#include "swarmnav/control/behaviours.hpp"
#include "swarmnav/control/controller_params.hpp"
#include "swarmnav/control/paper_controller.hpp"
#include "swarmnav/control/target_controller.hpp"

namespace py = pybind11;
using namespace swarmnav;

namespace {

const char* kindName(ParamInfo::Kind k) {
  switch (k) {
    case ParamInfo::Bool: return "bool";
    case ParamInfo::Choice: return "choice";
    default: return "float";
  }
}

py::object toPython(const ParamInfo& p, double v) {
  if (p.kind == ParamInfo::Bool) return py::bool_(v != 0.0);
  if (p.kind == ParamInfo::Choice) return py::str(p.choices.at(static_cast<std::size_t>(v)));
  return py::float_(v);
}

const ParamInfo& info(const std::string& name) {
  for (const auto& p : controllerParameters())
    if (p.name == name) return p;
  throw std::invalid_argument("controller." + name + ": unknown controller parameter");
}

/// Builds parameters from a kind preset and a {name: value} mapping (bools, floats, choice names).
ControllerParams buildParams(const std::string& kind, const py::dict& values) {
  ControllerParams params = kind == "potential_field" ? potentialFieldParams() : ControllerParams{};
  for (auto item : values) {
    const std::string name = py::str(item.first);
    const ParamInfo& p = info(name);
    py::handle v = item.second;
    double x = 0.0;
    if (p.kind == ParamInfo::Choice) {
      if (!py::isinstance<py::str>(v))
        throw std::invalid_argument("controller." + name + ": must be one of the names listed for it");
      const std::string s = py::str(v);
      auto it = std::find(p.choices.begin(), p.choices.end(), s);
      if (it == p.choices.end()) {
        std::string all;
        for (const auto& c : p.choices) all += (all.empty() ? "" : ", ") + c;
        throw std::invalid_argument("controller." + name + ": '" + s + "' is not one of " + all);
      }
      x = static_cast<double>(it - p.choices.begin());
    } else if (p.kind == ParamInfo::Bool) {
      if (!py::isinstance<py::bool_>(v)) throw std::invalid_argument("controller." + name + ": must be true or false");
      x = v.cast<bool>() ? 1.0 : 0.0;
    } else {
      if (py::isinstance<py::bool_>(v) || !(py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v)))
        throw std::invalid_argument("controller." + name + ": must be a number");
      x = v.cast<double>();
    }
    setParameter(params, name, x);
  }
  return params;
}

}  // namespace

void register_controller(py::module_& m) {
  py::class_<Controller, std::shared_ptr<Controller>>(m, "Controller", "A navigation controller (opaque).")
      .def("event_names", &Controller::eventNames);

  m.def("make_controller",
        [](const std::string& kind, const py::dict& values) -> std::shared_ptr<Controller> {
          if (kind == "target_only") {
            if (!values.empty()) throw std::invalid_argument("controller: target_only takes no parameters");
            return std::make_shared<TargetController>();
          }
          if (kind != "paper" && kind != "potential_field")
            throw std::invalid_argument("controller.kind: '" + kind +
                                        "' is not one of paper, potential_field, target_only");
          return std::make_shared<PaperController>(buildParams(kind, values));
        },
        py::arg("kind") = "paper", py::arg("params") = py::dict(),
        "Makes a controller: kind 'paper' (default), 'potential_field' (classic baseline) or 'target_only'.");

  m.def("controller_parameters",
        [](const std::string& kind) {
          const ControllerParams defaults = kind == "potential_field" ? potentialFieldParams() : ControllerParams{};
          py::list out;
          for (const auto& p : controllerParameters()) {
            py::dict d;
            d["name"] = p.name;
            d["kind"] = kindName(p.kind);
            d["default"] = toPython(p, p.get(defaults));
            d["unit"] = p.unit;
            d["choices"] = p.choices;
            d["min"] = p.min;
            d["max"] = p.max;
            d["description"] = p.description;
            out.append(d);
          }
          return out;
        },
        py::arg("kind") = "paper", "Every controller parameter: name, kind, default, unit, range, description.");

  m.def("controller_event_names", []() { return swarmnav::eventNames(); },
        "Names of the priority events, in order of precedence.");
  m.def("phi", [](double n, double a, double b, double c) { return phi(n, PhiShape{a, b, c}); },
        py::arg("n"), py::arg("a") = 3.0, py::arg("b") = 45.0, py::arg("c") = 1.807, "φ(n) of eq. 4.");
  m.def("phi_derivative", [](double n, double a, double b, double c) { return phiDerivative(n, PhiShape{a, b, c}); },
        py::arg("n"), py::arg("a") = 3.0, py::arg("b") = 45.0, py::arg("c") = 1.807, "dφ/dn.");
}
