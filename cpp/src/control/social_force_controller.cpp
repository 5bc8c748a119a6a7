// The social force model as a controller kind: f_i is the force (unit mass).
#include "method_controller.hpp"
#include "swarmnav/control/social_force.hpp"

namespace swarmnav {
namespace {

std::vector<ParamRow<SocialForceParams>> rows() {
  using P = SocialForceParams;
  return {
      numberRow<P>("desired_speed", "m/s", "v0, the speed the robot wants (the engine clamps to its max speed)",
                   &P::desired_speed, 0.0, 100.0),
      numberRow<P>("relaxation_time", "s", "tau, relaxation time towards the desired velocity", &P::relaxation_time,
                   0.01, 100.0),
      numberRow<P>("arrive_time", "s", "near the target the desired speed is distance / this (it stops on the target)",
                   &P::arrive_time, 0.01, 100.0),
      numberRow<P>("robot_strength", "m/s^2", "A, robot-robot repulsion at contact", &P::robot_strength, 0.0, 1e4),
      numberRow<P>("robot_range", "m", "B, decay length of the robot-robot repulsion", &P::robot_range, 0.01, 10.0),
      numberRow<P>("wall_strength", "m/s^2", "A_w, wall repulsion at contact", &P::wall_strength, 0.0, 1e4),
      numberRow<P>("wall_range", "m", "B_w, decay length of the wall repulsion", &P::wall_range, 0.01, 10.0),
      numberRow<P>("anisotropy", "-", "lambda: weight of neighbours behind the robot (1: isotropic, HFV2000)",
                   &P::anisotropy, 0.0, 1.0),
      flagRow<P>("body_force", "add the body force k*g and the sliding friction kappa*g (they act on overlap only)",
                 &P::body_force),
      numberRow<P>("body_stiffness", "1/s^2", "k per unit mass (HFV2000: 1.2e5 kg/s^2 / 80 kg)", &P::body_stiffness,
                   0.0, 1e6),
      numberRow<P>("friction_stiffness", "1/(m*s)", "kappa per unit mass (HFV2000: 2.4e5 kg/(m*s) / 80 kg)",
                   &P::friction_stiffness, 0.0, 1e6),
  };
}

class SocialForceController final : public MethodController<SocialForceController, SocialForceParams> {
 public:
  using MethodController::MethodController;
  Decision step(const Perception& pc, ClockMemory&) const {
    thread_local std::vector<ObstacleReading> walls;
    const SocialForceTerms t = socialForce(pc, p_, walls);
    Decision d;
    d.terms[int(PaperTerm::Target)] = t.driving;
    d.terms[int(PaperTerm::Group)] = t.robots;
    d.terms[int(PaperTerm::Obstacle)] = t.walls;
    d.weights = {1.0, 1.0, 1.0, 0.0};
    d.force = t.driving + t.robots + t.walls;
    d.event = walls.empty() ? (pc.neighbours.empty() ? 0 : 1) : 2;
    return d;
  }
  static std::vector<std::string> events() { return {"free", "robots_in_view", "walls_in_view"}; }
};

}  // namespace

ControllerKind socialForceKind() {
  return kindFromRows<SocialForceController>(
      "social_force", "the social force model (Helbing, Farkas & Vicsek 2000)", rows());
}

}  // namespace swarmnav
