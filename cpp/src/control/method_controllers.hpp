#pragma once
// The comparison methods' controllers, one file each; method_kinds.cpp dispatches on the kind.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "swarmnav/control/method_kinds.hpp"

namespace swarmnav {

using ParameterValues = std::vector<std::pair<std::string, double>>;

std::vector<MethodParameter> orcaParameters();
std::shared_ptr<Controller> makeOrcaController(const ParameterValues& values);
std::vector<MethodParameter> socialForceParameters();
std::shared_ptr<Controller> makeSocialForceController(const ParameterValues& values);
std::vector<MethodParameter> bugParameters();
std::shared_ptr<Controller> makeBugController(const ParameterValues& values);
std::vector<MethodParameter> potentialFieldParameters();
std::shared_ptr<Controller> makePotentialFieldController(const ParameterValues& values);

}  // namespace swarmnav
