// Bug2 as a controller kind; its memory (m-line, hit point, mode) lives in the robot's own memory.
#include "method_controller.hpp"
#include "swarmnav/control/bug.hpp"

namespace swarmnav {
namespace {

std::vector<ParamRow<BugParams>> rows() {
  using P = BugParams;
  return {
      numberRow<P>("speed", "m/s", "cruise speed (the engine clamps to the robot's max speed)", &P::speed, 0.0, 100.0),
      numberRow<P>("relaxation_time", "s", "tau of the velocity tracking", &P::relaxation_time, 0.01, 100.0),
      numberRow<P>("arrive_time", "s", "near the target the speed is distance / this (it stops on the target)",
                   &P::arrive_time, 0.01, 100.0),
      numberRow<P>("hit_distance", "m", "an obstacle within this free travel on the way to the target is a hit",
                   &P::hit_distance, 0.01, 20.0),
      numberRow<P>("follow_distance", "m", "surface gap kept from the boundary while following it",
                   &P::follow_distance, 0.01, 10.0),
      numberRow<P>("follow_gain", "1/m", "sideways correction per metre of gap error while following",
                   &P::follow_gain, 0.0, 100.0),
      choiceRow<P>("follow_side", "turn at a hit: left (the boundary on the right) or right", &P::follow_side,
                   {"left", "right"}, {1, -1}),
      numberRow<P>("mline_tolerance", "m", "on the m-line when closer to it than this", &P::mline_tolerance, 0.0,
                   10.0),
      numberRow<P>("leave_margin", "m", "leave the boundary only this much closer to the target than at the hit point",
                   &P::leave_margin, 0.0, 100.0),
      numberRow<P>("repulsion_strength", "m/s^2", "robot-robot repulsion A*exp((2r - d)/B) at contact",
                   &P::repulsion_strength, 0.0, 1e4),
      numberRow<P>("repulsion_range", "m", "B, decay length of the robot-robot repulsion", &P::repulsion_range, 0.01,
                   10.0),
  };
}

class BugController final : public MethodController<BugController, BugParams, Bug2Memory> {
 public:
  using MethodController::MethodController;
  Decision step(const Perception& pc, Bug2Memory& memory) const {
    const BugOutcome o = bugStep(pc, memory.bug, p_);
    Decision d;
    d.terms[int(o.following ? PaperTerm::Obstacle : PaperTerm::Target)] = o.tracking;
    d.terms[int(PaperTerm::Group)] = o.repulsion;
    d.weights = {1.0, 1.0, 1.0, 0.0};
    d.force = o.force;
    d.event = o.left_boundary ? 2 : (o.following ? 1 : 0);
    return d;
  }
  static std::vector<std::string> events() { return {"go_to_goal", "follow_boundary", "leave"}; }
};

}  // namespace

ControllerKind bug2Kind() {
  return kindFromRows<BugController>(
      "bug2", "Bug2 (Lumelsky & Stepanov 1987) with robot repulsion and a wall guard", rows());
}

}  // namespace swarmnav
