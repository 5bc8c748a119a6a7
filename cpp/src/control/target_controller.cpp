#include "swarmnav/control/target_controller.hpp"

#include "swarmnav/control/behaviours.hpp"

namespace swarmnav {

Decision TargetController::decide(const Perception& p, RobotMemory& memory) const {
  memory.time += p.dt;
  Decision d;
  d.terms[int(Term::Target)] = targetForce(p.position, p.target, u_max_);
  d.terms[int(Term::Damping)] = p.velocity;
  d.weights = {1.0, 0.0, 0.0, damping_};
  d.force = d.terms[int(Term::Target)] - damping_ * d.terms[int(Term::Damping)];
  return d;
}

}  // namespace swarmnav
