// The controller registry: the one table of kinds. A new kind is one line here (and its own file).
#include "swarmnav/control/registry.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "kinds.hpp"

namespace swarmnav {
namespace {

const std::vector<ControllerKind>& kinds() {
  static const std::vector<ControllerKind> all = [] {
    std::vector<ControllerKind> k = {paperKind(),   orcaKind(),           socialForceKind(),
                                     bug2Kind(),    potentialFieldKind(), targetOnlyKind()};
    for (const auto& kind : k)
      if (kind.terms.size() > static_cast<std::size_t>(kMaxTerms) || !kind.make)
        throw std::logic_error("controller kind " + kind.name + ": more than kMaxTerms terms or no factory");
    return k;
  }();
  return all;
}

std::string shortNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

const std::vector<std::string>& controllerKindNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& k : kinds()) n.push_back(k.name);
    return n;
  }();
  return names;
}

bool isControllerKind(const std::string& name) {
  for (const auto& k : kinds())
    if (k.name == name) return true;
  return false;
}

const ControllerKind& controllerKind(const std::string& name) {
  for (const auto& k : kinds())
    if (k.name == name) return k;
  std::string all;
  for (const auto& k : kinds()) all += (all.empty() ? "" : ", ") + k.name;
  throw std::invalid_argument("controller.kind: '" + name + "' is not one of " + all);
}

const ParameterSpec* findParameter(const ControllerKind& kind, const std::string& name) {
  for (const auto& p : kind.parameters)
    if (p.name == name) return &p;
  return nullptr;
}

std::string parameterProblem(const ParameterSpec& p, double v) {
  if (!std::isfinite(v)) return "must be finite (got " + shortNumber(v) + ")";
  if (v < p.min || v > p.max) {
    const bool named = p.unit != "-" && p.unit != "bool" && p.unit != "choice" && !p.unit.empty();
    return "must be within [" + shortNumber(p.min) + ", " + shortNumber(p.max) + "]" + (named ? " " + p.unit : "") +
           " (got " + shortNumber(v) + ")";
  }
  if (p.type != ParameterSpec::Float && v != std::floor(v)) return "must be a whole number (got " + shortNumber(v) + ")";
  return "";
}

void checkParameter(const ParameterSpec& spec, double value) {
  const std::string problem = parameterProblem(spec, value);
  if (!problem.empty()) throw std::invalid_argument("controller." + spec.name + ": " + problem);
}

std::shared_ptr<Controller> makeController(const std::string& name,
                                           const std::vector<std::pair<std::string, double>>& values) {
  const ControllerKind& kind = controllerKind(name);
  if (kind.parameters.empty() && !values.empty())
    throw std::invalid_argument("controller: " + name + " takes no parameters");
  ParameterValues v;
  for (const auto& p : kind.parameters) v.push_back(p.default_value);
  for (const auto& [key, value] : values) {
    const ParameterSpec* p = findParameter(kind, key);
    if (!p) throw std::invalid_argument("controller." + key + ": unknown parameter of controller kind " + name);
    checkParameter(*p, value);
    v[static_cast<std::size_t>(p - kind.parameters.data())] = value;
  }
  return kind.make(v);
}

}  // namespace swarmnav
