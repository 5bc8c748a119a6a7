// Controllers and their parameter registry, by name.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <stdexcept>

#include "swarmnav/control/behaviours.hpp"
#include "swarmnav/control/controller_params.hpp"
#include "swarmnav/control/method_kinds.hpp"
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

/// The paper controller's parameters from a {name: value} mapping (bools, floats, choice names).
ControllerParams buildParams(const py::dict& values) {
  ControllerParams params{};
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

const char* typeName(MethodParameter::Type t) {
  switch (t) {
    case MethodParameter::Bool: return "bool";
    case MethodParameter::Choice: return "choice";
    case MethodParameter::Int: return "int";
    default: return "float";
  }
}

/// A method kind's {name: value} mapping as (name, number) pairs: bools 0/1, choices by index.
std::vector<std::pair<std::string, double>> methodValues(const std::string& kind, const py::dict& values) {
  const auto& table = methodParameters(kind);
  std::vector<std::pair<std::string, double>> out;
  for (auto item : values) {
    const std::string name = py::str(item.first);
    py::handle v = item.second;
    const MethodParameter* p = nullptr;
    for (const auto& row : table)
      if (row.name == name) p = &row;
    if (!p) throw std::invalid_argument("controller." + name + ": unknown parameter of controller kind " + kind);
    double x = 0.0;
    if (p->type == MethodParameter::Choice) {
      if (!py::isinstance<py::str>(v))
        throw std::invalid_argument("controller." + name + ": must be one of the names listed for it");
      const std::string s = py::str(v);
      auto it = std::find(p->choices.begin(), p->choices.end(), s);
      if (it == p->choices.end()) throw std::invalid_argument("controller." + name + ": '" + s + "' is not a choice");
      x = static_cast<double>(it - p->choices.begin());
    } else if (p->type == MethodParameter::Bool) {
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

py::object methodDefault(const MethodParameter& p) {
  if (p.type == MethodParameter::Bool) return py::bool_(p.default_value != 0.0);
  if (p.type == MethodParameter::Choice) return py::str(p.choices.at(static_cast<std::size_t>(p.default_value)));
  if (p.type == MethodParameter::Int) return py::int_(static_cast<long>(p.default_value));
  return py::float_(p.default_value);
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
          if (isMethodKind(kind)) return makeMethodController(kind, methodValues(kind, values));
          if (kind != "paper") {
            std::string all = "paper, target_only";
            for (const auto& k : methodKinds()) all += ", " + k;
            throw std::invalid_argument("controller.kind: '" + kind + "' is not one of " + all);
          }
          return std::make_shared<PaperController>(buildParams(values));
        },
        py::arg("kind") = "paper", py::arg("params") = py::dict(),
        "Makes a controller: kind 'paper' (default), 'target_only', or a comparison method "
        "(orca, social_force, bug2, potential_field).");

  m.def("controller_kinds",
        []() {
          std::vector<std::string> kinds = {"paper"};
          for (const auto& k : methodKinds()) kinds.push_back(k);
          kinds.push_back("target_only");
          return kinds;
        },
        "Every controller kind, the default first.");

  m.def("controller_parameters",
        [](const std::string& kind) {
          py::list out;
          if (kind == "target_only") return out;
          if (isMethodKind(kind)) {
            for (const auto& p : methodParameters(kind)) {
              py::dict d;
              d["name"] = p.name;
              d["kind"] = typeName(p.type);
              d["default"] = methodDefault(p);
              d["unit"] = p.unit;
              d["choices"] = p.choices;
              d["min"] = p.min;
              d["max"] = p.max;
              d["description"] = p.description;
              out.append(d);
            }
            return out;
          }
          if (kind != "paper") throw std::invalid_argument("controller.kind: '" + kind + "' is not a controller kind");
          const ControllerParams defaults{};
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
