// The comparison methods by kind name: their parameter tables and factories.
#include "swarmnav/control/method_kinds.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>

#include "method_controllers.hpp"

namespace swarmnav {

const std::vector<std::string>& methodKinds() {
  static const std::vector<std::string> kinds = {"orca", "social_force", "bug2", "potential_field"};
  return kinds;
}

bool isMethodKind(const std::string& kind) {
  const auto& k = methodKinds();
  return std::find(k.begin(), k.end(), kind) != k.end();
}

const std::vector<MethodParameter>& methodParameters(const std::string& kind) {
  static const std::map<std::string, std::vector<MethodParameter>> tables = {
      {"orca", orcaParameters()},
      {"social_force", socialForceParameters()},
      {"bug2", bugParameters()},
      {"potential_field", potentialFieldParameters()}};
  auto it = tables.find(kind);
  if (it == tables.end()) throw std::invalid_argument("controller.kind: '" + kind + "' is not a method kind");
  return it->second;
}

std::shared_ptr<Controller> makeMethodController(const std::string& kind, const ParameterValues& values) {
  if (kind == "orca") return makeOrcaController(values);
  if (kind == "social_force") return makeSocialForceController(values);
  if (kind == "bug2") return makeBugController(values);
  if (kind == "potential_field") return makePotentialFieldController(values);
  throw std::invalid_argument("controller.kind: '" + kind + "' is not a method kind");
}

}  // namespace swarmnav
