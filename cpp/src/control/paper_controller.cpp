#include "swarmnav/control/paper_controller.hpp"

#include <cmath>
#include <memory>

#include "swarmnav/control/behaviours.hpp"
#include "swarmnav/control/clustering.hpp"
#include "swarmnav/control/escape_plan.hpp"
#include "swarmnav/control/make_way.hpp"
#include "swarmnav/control/obstacle_behaviour.hpp"
#include "swarmnav/control/priority.hpp"
#include "kinds.hpp"

namespace swarmnav {

PaperController::PaperController(const ControllerParams& params) : params_(params) {}

std::vector<std::string> PaperController::eventNames() const { return swarmnav::eventNames(); }

std::vector<TermInfo> PaperController::terms() const { return paperTerms(); }

void PaperController::virtualObstacles(const Perception& p, std::vector<VirtualObstacle>& out) const {
  const ControllerParams& c = params_;
  if (c.use_clustering) {
    clusterObstacles(p.obstacles, c.cluster_threshold * M_PI / 180.0, c.cluster_averaging, c.cluster_distance, out,
                     c.cluster_order);
  } else {
    out.clear();  // every hit is its own obstacle
    for (const auto& r : p.obstacles) out.push_back({r.offset, r.offset, r.distance, 1});
  }
}

Decision PaperController::decide(const Perception& p, PaperMemory& memory) const {
  const ControllerParams& c = params_;
  double nearest = 1e300;
  for (const auto& r : p.obstacles) nearest = std::min(nearest, r.distance);
  updateMemory(memory, p, nearest, c);

  const Vec2 to_goal = p.target - p.position;
  const double goal_distance = to_goal.norm();
  const bool mapped = c.use_sensed_map && c.use_priority;

  // Where the target term aims: the goal, or (trapped) a point on the way by the own map.
  Vec2 aim = p.target;
  bool bent = false, follow_wall = memory.trapped && c.use_priority;
  if (mapped) {
    if (memory.plan.map.empty() && memory.plan.map.cell() != c.map_cell) memory.plan.map = SensedMap(c.map_cell);
    recordHits(memory.plan, p);
    if (memory.plan.planning) {
      aim = steerPoint(memory.plan, p, memory.time, c);
      bent = (aim - p.target).squaredNorm() > 1e-12;
    }
    follow_wall = memory.plan.planning && memory.plan.blocked;  // the map leaves no way: follow walls
  }
  const Vec2 to_aim = aim - p.position;
  const Vec2 aim_unit = to_aim.norm() > 1e-9 ? Vec2(to_aim.normalized()) : Vec2::Zero();
  if (bent && !p.obstacles.empty()) memory.avoid_side = chooseSide(p, aim_unit);

  EventInputs in;
  in.arrived = memory.arrived;
  in.trapped = mapped ? bent || follow_wall : memory.trapped;
  in.near_goal = !memory.arrived && goal_distance <= p.goal_radius + c.near_goal_margin;
  in.nearest_obstacle = nearest;
  in.neighbours = static_cast<int>(p.neighbours.size);
  for (const auto& nb : p.neighbours) in.nearest_neighbour_gap = std::min(in.nearest_neighbour_gap, nb.distance - 2 * p.radius);
  const Event event = c.use_priority ? selectEvent(in, c) : Event::Free;
  const Weights& w = c.weightsFor(event);

  Decision d;
  d.event = static_cast<int>(event);
  d.weights[0] = w.alpha, d.weights[1] = w.beta, d.weights[2] = w.gamma, d.weights[3] = w.delta;
  bool settled = false;
  if (c.use_target) {
    if (memory.arrived && c.use_priority && mapped) {
      // Arrived: step out of the lane of any robot farther out, and otherwise drift further in,
      // so the goal fills from its centre and its rim stays free for those still coming.
      const Vec2 aside = laneYield(p, c.yield_lane);
      // Inside the goal disc only: one pushed out of it keeps drifting in, or it could hold out a robot
      // that waits behind it (a robot that stands is taken for one that has arrived).
      settled = c.arrived_settle && goal_distance <= p.goal_radius && aside.squaredNorm() == 0 &&
                event != Event::TooClose && nobodyComing(p);
      d.terms[int(PaperTerm::Target)] = c.u_max * clampNorm(aside, 1.0) + c.arrived_drift * targetForce(p.position, p.target, c.u_max);
    } else if (memory.arrived && c.use_priority) {
      d.terms[int(PaperTerm::Target)] =
          makeRoomForce(p.position, p.target, p.goal_radius + c.arrived_clearance, c.arrived_band, c.u_max);
    } else if (mapped) {
      // eq. 2's magnitude, towards the aim; bent right when someone comes the other way.
      // (Not near the goal: there the arrived robots move about, and they make way themselves.)
      const Vec2 heading = in.near_goal ? aim_unit : keepRight(p, aim_unit, c.keep_right, c.yield_lane);
      d.terms[int(PaperTerm::Target)] = targetForce(p.position, p.target, c.u_max).norm() * heading;
    } else {
      d.terms[int(PaperTerm::Target)] = targetForce(p.position, p.target, c.u_max);  // eq. 2
    }
  }
  if (c.use_group) {
    Span<NeighbourReading> group = p.neighbours;
    if (mapped && (memory.arrived || in.near_goal) && event != Event::TooClose) {
      // At the goal, robots inside the goal disc and deeper in than this one do not hold it out
      // (they make way, and too_close still guards against contact): the goal fills from its centre.
      thread_local std::vector<NeighbourReading> kept;
      kept.clear();
      for (const auto& nb : p.neighbours) {
        const double dj = (p.position + nb.offset - p.target).norm();
        if (!(dj < p.goal_radius && dj < goal_distance)) kept.push_back(nb);
      }
      group = Span<NeighbourReading>{kept.data(), kept.size()};
    }
    d.terms[int(PaperTerm::Group)] = groupForce(group, c.group_phi, c.d_formation, c.c1, c.group_law);
  }
  if (c.use_obstacle && !p.obstacles.empty()) {
    thread_local std::vector<VirtualObstacle> virtuals;
    virtualObstacles(p, virtuals);
    d.terms[int(PaperTerm::Obstacle)] = obstacleForce(virtuals, p, memory.avoid_side, follow_wall, aim_unit, c).total();
  }
  d.terms[int(PaperTerm::Damping)] = p.velocity;
  d.force = w.alpha * d.terms[0] + w.beta * d.terms[1] + w.gamma * d.terms[2] - w.delta * d.terms[3];  // eq. 1
  // Settled: an arrived robot with nothing to make way for has nowhere to be, and stops (the terms
  // stay as computed, for introspection); it moves again as soon as someone needs the floor.
  if (settled) d.force = clampNorm(-p.velocity / p.dt, c.u_max);
  return d;
}

ControllerKind paperKind() {
  ControllerKind k;
  k.name = "paper";
  k.description = "the paper's controller: target, group and obstacle terms weighted by the priority system";
  const ControllerParams defaults{};
  for (const ParamInfo& p : controllerParameters()) k.parameters.push_back(parameterSpec(p, defaults));
  k.terms = paperTerms();
  k.events = swarmnav::eventNames();
  k.make = [](const ParameterValues& values) -> std::shared_ptr<Controller> {
    ControllerParams c{};
    const auto& table = controllerParameters();
    for (std::size_t i = 0; i < table.size(); ++i) table[i].set(c, values.at(i));
    return std::make_shared<PaperController>(c);
  };
  return k;
}

}  // namespace swarmnav
