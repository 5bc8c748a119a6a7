#pragma once
// What the comparison kinds (orca, social_force, bug2, potential_field) share: the controller
// skeleton (its parameters, the paper's term layout, its events, its clock) and the registry
// entry made from its parameter rows. A kind writes its rows, its events and its step.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "param_table.hpp"
#include "swarmnav/control/controller.hpp"
#include "swarmnav/control/paper_terms.hpp"
#include "swarmnav/control/registry.hpp"

namespace swarmnav {

/// A comparison kind's controller: Derived provides
///   static std::vector<std::string> events();
///   Decision step(const Perception&, M& memory) const;   (the robot's clock already advanced)
/// and reads its parameters as p_. M keeps the robot's clock in `time`.
template <class Derived, class P, class M = ClockMemory>
class MethodController : public ControllerWithMemory<Derived, M> {
 public:
  explicit MethodController(const P& p) : p_(p) {}
  Decision decide(const Perception& pc, M& memory) const {
    memory.time += pc.dt;
    return static_cast<const Derived*>(this)->step(pc, memory);
  }
  std::vector<TermInfo> terms() const override { return paperTerms(); }
  std::vector<std::string> eventNames() const override { return Derived::events(); }

 protected:
  P p_;
};

/// The registry entry of a kind whose controller C is made from its parameter struct P: the
/// parameter table from the rows, the paper's term layout, C's events, the factory.
template <class C, class P>
ControllerKind kindFromRows(std::string name, std::string description, std::vector<ParamRow<P>> rows) {
  ControllerKind k;
  k.name = std::move(name);
  k.description = std::move(description);
  k.parameters = tableInfo(rows);
  k.terms = paperTerms();
  k.events = C::events();
  k.make = [rows = std::move(rows)](const ParameterValues& values) -> std::shared_ptr<Controller> {
    return std::make_shared<C>(fromValues(rows, values));
  };
  return k;
}

}  // namespace swarmnav
