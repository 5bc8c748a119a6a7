// The fair potential field as a controller kind.
#include "method_controller.hpp"
#include "swarmnav/control/potential_field.hpp"

namespace swarmnav {
namespace {

std::vector<ParamRow<PotentialFieldParams>> rows() {
  using P = PotentialFieldParams;
  return {
      numberRow<P>("attraction_gain", "1/s^2", "k_a, attraction per metre from the target", &P::attraction_gain, 0.0,
                   1e3),
      numberRow<P>("attraction_max", "m/s^2", "u_a, saturation of the attraction", &P::attraction_max, 0.0, 1e3),
      numberRow<P>("stop_fraction", "-", "no attraction within this fraction of the goal radius (robots stop there)",
                   &P::stop_fraction, 0.0, 1.0),
      numberRow<P>("obstacle_gain", "m^3/s^2", "eta_o, Khatib repulsion gain of an obstacle", &P::obstacle_gain, 0.0,
                   1e3),
      numberRow<P>("obstacle_influence", "m", "rho_0, an obstacle repels while its surface is closer than this to the body",
                   &P::obstacle_influence, 0.01, 20.0),
      numberRow<P>("robot_gain", "m^3/s^2", "eta_r, Khatib repulsion gain of a neighbour", &P::robot_gain, 0.0, 1e3),
      numberRow<P>("robot_influence", "m", "rho_0r, a neighbour repels while the surface gap is below this",
                   &P::robot_influence, 0.01, 20.0),
      numberRow<P>("damping", "1/s", "k_d, velocity damping", &P::damping, 0.0, 1e3),
      numberRow<P>("min_gap", "m", "the gap in the repulsion is never taken below this (keeps it finite)",
                   &P::min_gap, 1e-4, 1.0),
  };
}

class PotentialFieldController final : public MethodController<PotentialFieldController, PotentialFieldParams> {
 public:
  using MethodController::MethodController;
  Decision step(const Perception& pc, ClockMemory&) const {
    thread_local std::vector<ObstacleReading> walls;
    const PotentialFieldTerms t = potentialField(pc, p_, walls);
    Decision d;
    d.terms[int(PaperTerm::Target)] = t.attraction;
    d.terms[int(PaperTerm::Group)] = t.robots;
    d.terms[int(PaperTerm::Obstacle)] = t.obstacles;
    d.terms[int(PaperTerm::Damping)] = pc.velocity;
    d.weights = {1.0, 1.0, 1.0, p_.damping};
    d.force = t.attraction + t.robots + t.obstacles + t.damping;
    const bool stopped = t.attraction.squaredNorm() == 0.0;
    const bool repelled = t.robots.squaredNorm() > 0.0 || t.obstacles.squaredNorm() > 0.0;
    d.event = stopped ? 2 : (repelled ? 1 : 0);
    return d;
  }
  static std::vector<std::string> events() { return {"free", "repelled", "stopped"}; }
};

}  // namespace

ControllerKind potentialFieldKind() {
  return kindFromRows<PotentialFieldController>(
      "potential_field", "the fair potential field: attraction, Khatib repulsion of ray hits and neighbours, damping", rows());
}

}  // namespace swarmnav
