// Controllers by kind, from the registry (registry.hpp): kinds, their parameter tables, terms and
// events. Each value's Python type is checked here; its range by the registry, once.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <stdexcept>

#include "swarmnav/control/behaviours.hpp"
#include "swarmnav/control/registry.hpp"

namespace py = pybind11;
using namespace swarmnav;

namespace {

const char* typeName(ParameterSpec::Type t) {
  switch (t) {
    case ParameterSpec::Bool: return "bool";
    case ParameterSpec::Choice: return "choice";
    case ParameterSpec::Int: return "int";
    default: return "float";
  }
}

py::object toPython(const ParameterSpec& p, double v) {
  if (p.type == ParameterSpec::Bool) return py::bool_(v != 0.0);
  if (p.type == ParameterSpec::Choice) return py::str(p.choices.at(static_cast<std::size_t>(v)));
  if (p.type == ParameterSpec::Int) return py::int_(static_cast<long>(v));
  return py::float_(v);
}

/// A {name: value} mapping (bools, numbers, choice names) as the registry's (name, number) pairs.
std::vector<std::pair<std::string, double>> toValues(const ControllerKind& kind, const py::dict& values) {
  std::vector<std::pair<std::string, double>> out;
  for (auto item : values) {
    const std::string name = py::str(item.first);
    py::handle v = item.second;
    const ParameterSpec* p = findParameter(kind, name);
    if (!p) {  // the registry says so (or that the kind takes none)
      out.emplace_back(name, 0.0);
      continue;
    }
    double x = 0.0;
    if (p->type == ParameterSpec::Choice) {
      if (!py::isinstance<py::str>(v))
        throw std::invalid_argument("controller." + name + ": must be one of the names listed for it");
      const std::string s = py::str(v);
      auto it = std::find(p->choices.begin(), p->choices.end(), s);
      if (it == p->choices.end()) {
        std::string all;
        for (const auto& c : p->choices) all += (all.empty() ? "" : ", ") + c;
        throw std::invalid_argument("controller." + name + ": '" + s + "' is not one of " + all);
      }
      x = static_cast<double>(it - p->choices.begin());
    } else if (p->type == ParameterSpec::Bool) {
      if (!py::isinstance<py::bool_>(v)) throw std::invalid_argument("controller." + name + ": must be true or false");
      x = v.cast<bool>() ? 1.0 : 0.0;
    } else {
      if (py::isinstance<py::bool_>(v) || !(py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v)))
        throw std::invalid_argument("controller." + name + ": must be a number");
      x = v.cast<double>();
    }
    out.emplace_back(name, x);
  }
  return out;
}

std::vector<std::string> termNames(const std::vector<TermInfo>& terms) {
  std::vector<std::string> names;
  for (const auto& t : terms) names.push_back(t.name);
  return names;
}

std::vector<double> termSigns(const std::vector<TermInfo>& terms) {
  std::vector<double> signs;
  for (const auto& t : terms) signs.push_back(t.sign);
  return signs;
}

}  // namespace

void register_controller(py::module_& m) {
  py::class_<Controller, std::shared_ptr<Controller>>(m, "Controller", "A navigation controller (opaque).")
      .def("event_names", &Controller::eventNames)
      .def("term_names", [](const Controller& c) { return termNames(c.terms()); },
           "Names of the force terms its decisions carry, in order.")
      .def("term_signs", [](const Controller& c) { return termSigns(c.terms()); },
           "The sign each term enters the force with (u = Σ sign·weight·term).");

  m.def("make_controller",
        [](const std::string& kind, const py::dict& values) -> std::shared_ptr<Controller> {
          return makeController(kind, toValues(controllerKind(kind), values));
        },
        py::arg("kind") = "paper", py::arg("params") = py::dict(),
        "Makes a controller of a registered kind (controller_kinds()) with parameter overrides.");

  m.def("controller_kinds", []() { return controllerKindNames(); }, "Every controller kind, the default first.");

  m.def("controller_parameters",
        [](const std::string& kind) {
          py::list out;
          for (const auto& p : controllerKind(kind).parameters) {
            py::dict d;
            d["name"] = p.name;
            d["kind"] = typeName(p.type);
            d["default"] = toPython(p, p.default_value);
            d["unit"] = p.unit;
            d["choices"] = p.choices;
            d["min"] = p.min;
            d["max"] = p.max;
            d["description"] = p.description;
            out.append(d);
          }
          return out;
        },
        py::arg("kind") = "paper", "A kind's parameters: name, kind, default, unit, choices, range, description.");

  m.def("controller_description", [](const std::string& kind) { return controllerKind(kind).description; },
        py::arg("kind") = "paper", "One line about the kind.");
  m.def("controller_terms", [](const std::string& kind) { return termNames(controllerKind(kind).terms); },
        py::arg("kind") = "paper", "Names of the kind's force terms, in the order of its decisions' term table.");
  m.def("controller_term_signs", [](const std::string& kind) { return termSigns(controllerKind(kind).terms); },
        py::arg("kind") = "paper", "The sign each of the kind's terms enters the force with.");
  m.def("controller_event_names", [](const std::string& kind) { return controllerKind(kind).events; },
        py::arg("kind") = "paper", "Names of the kind's events (the paper's: in order of precedence).");
  m.def("phi", [](double n, double a, double b, double c) { return phi(n, PhiShape{a, b, c}); },
        py::arg("n"), py::arg("a") = 3.0, py::arg("b") = 45.0, py::arg("c") = 1.807, "φ(n) of eq. 4.");
  m.def("phi_derivative", [](double n, double a, double b, double c) { return phiDerivative(n, PhiShape{a, b, c}); },
        py::arg("n"), py::arg("a") = 3.0, py::arg("b") = 45.0, py::arg("c") = 1.807, "dφ/dn.");
}
