// ORCA as a controller kind: the preferred velocity, the ORCA velocity, and the force that reaches it
// in one step (a = (v_new − v)/dt: the engine's semi-implicit Euler then sets v = v_new exactly).
#include <cmath>
#include <cstdint>
#include <cstring>

#include "method_controller.hpp"
#include "swarmnav/control/orca.hpp"

namespace swarmnav {
namespace {

struct OrcaKindParams : OrcaParams {
  double perturbation = 1e-4;  ///< size of the symmetry-breaking offset of the preferred velocity, m/s
};

std::vector<ParamRow<OrcaKindParams>> rows() {
  using P = OrcaKindParams;
  return {
      numberRow<P>("time_horizon", "s", "tau: robots are avoided for this long ahead (RVO2's timeHorizon)",
                   &P::time_horizon, 0.05, 100.0),
      numberRow<P>("obstacle_time_horizon", "s", "tau_obst: ray hits are avoided for this long ahead (RVO2's timeHorizonObst)",
                   &P::obstacle_time_horizon, 0.05, 100.0),
      numberRow<P>("neighbour_distance", "m", "neighbours farther than this are ignored; 0 = the vision radius (RVO2's neighborDist)",
                   &P::neighbour_distance, 0.0, 1e3),
      countRow<P>("max_neighbours", "the nearest this many neighbours make half-planes (RVO2's maxNeighbors)",
                  &P::max_neighbours, 0.0, 1000.0),
      numberRow<P>("safety_margin", "r", "this many robot radii are added to 2r between robots and to r against "
                   "ray hits (RVO2: 0; it keeps robots out of the one-step contact lines' range)",
                   &P::safety_margin, 0.0, 4.0),
      numberRow<P>("perturbation", "m/s",
                   "a pseudo-random offset of this size (from the robot's own position) on the preferred velocity: "
                   "breaks perfectly symmetric deadlocks, as RVO2's examples do",
                   &P::perturbation, 0.0, 0.1),
  };
}

/// A direction from the bits of the robot's own position (splitmix64): deterministic and local.
Vec2 hashedDirection(const Vec2& q) {
  std::uint64_t a, b;
  std::memcpy(&a, &q.x(), 8);
  std::memcpy(&b, &q.y(), 8);
  std::uint64_t z = a ^ (b * 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  const double angle = static_cast<double>(z >> 11) * (6.283185307179586 / 9007199254740992.0);
  return Vec2(std::cos(angle), std::sin(angle));
}

class OrcaController final : public MethodController<OrcaController, OrcaKindParams> {
 public:
  using MethodController::MethodController;
  Decision step(const Perception& pc, ClockMemory&) const {
    thread_local std::vector<OrcaLine> lines, scratch;
    Vec2 preferred = orcaPreferredVelocity(pc.position, pc.target, pc.max_speed, pc.dt);
    if (p_.perturbation > 0.0) preferred += p_.perturbation * hashedDirection(pc.position);
    const OrcaOutcome o = orcaVelocity(pc, preferred, p_, lines, scratch);
    Decision d;
    d.force = (o.velocity - pc.velocity) / pc.dt;
    d.terms[int(PaperTerm::Target)] = (preferred - pc.velocity) / pc.dt;  // what the goal alone asks for
    d.terms[int(PaperTerm::Obstacle)] = (o.velocity - preferred) / pc.dt;  // ORCA's correction of it
    d.weights = {1.0, 0.0, 1.0, 0.0};
    d.event = o.infeasible ? 2 : (o.changed ? 1 : 0);
    return d;
  }
  static std::vector<std::string> events() { return {"free", "avoiding", "infeasible"}; }
};

}  // namespace

ControllerKind orcaKind() {
  return kindFromRows<OrcaController>(
      "orca", "ORCA: optimal reciprocal collision avoidance (RVO2-style linear programs, ray hits as static points)", rows());
}

}  // namespace swarmnav
