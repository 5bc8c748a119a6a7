#pragma once
/// @file registry.hpp
/// The controller registry: every controller kind by name, with its factory, its parameter table
/// (name, unit, range, default, doc), its force terms and its events. The bindings, and through
/// them the scenario loader, the CLI and the generated docs, read it; a kind's name and each
/// parameter value are checked here, once.
///
/// A new kind: one file in cpp/src/control/ with a function that returns its ControllerKind,
/// declared in cpp/src/control/kinds.hpp and listed once in registry.cpp's table.
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "swarmnav/control/controller.hpp"

namespace swarmnav {

/// One parameter of a controller kind.
struct ParameterSpec {
  enum Type { Float, Int, Bool, Choice };
  std::string name, unit, description;
  Type type = Float;
  std::vector<std::string> choices;  ///< for Choice: the value names, index = stored value
  double min = 0.0, max = 0.0;       ///< allowed range (Bool: 0..1, Choice: 0..choices−1)
  double default_value = 0.0;        ///< the kind's default (bools 0/1, choices by index)
};

/// A complete set of a kind's parameter values, in the order of its table (bools 0/1, choices by
/// index), each already checked.
using ParameterValues = std::vector<double>;

/// Everything the registry knows about one controller kind.
struct ControllerKind {
  std::string name;
  std::string description;                ///< one line, for the CLI and the docs
  std::vector<ParameterSpec> parameters;  ///< in documentation order
  std::vector<TermInfo> terms;            ///< the force terms its decisions carry, in order
  std::vector<std::string> events;        ///< the events its decisions index
  /// Makes the controller from a complete, checked set of values.
  std::function<std::shared_ptr<Controller>(const ParameterValues&)> make;
};

/// Every kind's name, in documentation order (the default, "paper", first).
const std::vector<std::string>& controllerKindNames();
/// Whether `name` is a registered kind.
bool isControllerKind(const std::string& name);
/// The kind of that name. @throws std::invalid_argument("controller.kind: 'x' is not one of ...").
const ControllerKind& controllerKind(const std::string& name);
/// The kind's parameter `name`, or null.
const ParameterSpec* findParameter(const ControllerKind& kind, const std::string& name);
/// Why `value` is not a valid value of `spec` (finite, within range, whole for counts, bools and
/// choices), or "" when it is.
std::string parameterProblem(const ParameterSpec& spec, double value);
/// @throws std::invalid_argument("controller.<name>: <problem>") when parameterProblem finds one.
void checkParameter(const ParameterSpec& spec, double value);
/// A controller of `kind` with its defaults overridden by {name, value} pairs, each checked.
/// @throws std::invalid_argument naming controller.kind or controller.<name>.
std::shared_ptr<Controller> makeController(const std::string& kind,
                                           const std::vector<std::pair<std::string, double>>& values = {});

}  // namespace swarmnav
