#include "swarmnav/control/target_controller.hpp"

#include <memory>

#include "swarmnav/control/behaviours.hpp"
#include "kinds.hpp"
#include "swarmnav/control/paper_terms.hpp"

namespace swarmnav {

Decision TargetController::decide(const Perception& p, ClockMemory& memory) const {
  memory.time += p.dt;
  Decision d;
  d.terms[int(PaperTerm::Target)] = targetForce(p.position, p.target, u_max_);
  d.terms[int(PaperTerm::Damping)] = p.velocity;
  d.weights[0] = 1.0, d.weights[3] = damping_;
  d.force = d.terms[int(PaperTerm::Target)] - damping_ * d.terms[int(PaperTerm::Damping)];
  return d;
}

std::vector<TermInfo> TargetController::terms() const { return paperTerms(); }

ControllerKind targetOnlyKind() {
  ControllerKind k;
  k.name = "target_only";
  k.description = "the target term alone with damping (a sanity check; collides freely)";
  k.terms = paperTerms();
  k.events = {"target_only"};
  k.make = [](const ParameterValues&) -> std::shared_ptr<Controller> { return std::make_shared<TargetController>(); };
  return k;
}

}  // namespace swarmnav
