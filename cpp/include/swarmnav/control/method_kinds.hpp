#pragma once
/// @file method_kinds.hpp
/// The comparison methods as controller kinds: orca, social_force, bug2 and the fair
/// potential_field. Each kind has a parameter table (name, unit, range, default, doc) and a factory.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "swarmnav/control/controller.hpp"

namespace swarmnav {

/// One parameter of a method kind, for scenario files, Python and the docs.
struct MethodParameter {
  enum Type { Float, Int, Bool, Choice };
  std::string name, unit, description;
  Type type = Float;
  std::vector<std::string> choices;  ///< for Choice: the value names, index = stored value
  double min = 0.0, max = 0.0;       ///< allowed range (Float, Int)
  double default_value = 0.0;        ///< bools 0/1, choices by index
};

/// The method kinds, in documentation order.
const std::vector<std::string>& methodKinds();
/// True for a kind listed by methodKinds().
bool isMethodKind(const std::string& kind);
/// The parameter table of a method kind. @throws std::invalid_argument for an unknown kind.
const std::vector<MethodParameter>& methodParameters(const std::string& kind);
/// Makes a controller of a method kind with its defaults overridden by (name, value) pairs
/// (bools 0/1, choices by index). @throws std::invalid_argument naming controller.<name> for an
/// unknown name, a non-finite value, a value out of range or a non-integer count.
std::shared_ptr<Controller> makeMethodController(const std::string& kind,
                                                 const std::vector<std::pair<std::string, double>>& values);

}  // namespace swarmnav
