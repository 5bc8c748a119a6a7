#include "swarmnav/control/paper_controller.hpp"

#include <cmath>

#include "swarmnav/control/behaviours.hpp"
#include "swarmnav/control/clustering.hpp"
#include "swarmnav/control/obstacle_behaviour.hpp"
#include "swarmnav/control/priority.hpp"

namespace swarmnav {

PaperController::PaperController(const ControllerParams& params) : params_(params) {}

std::vector<std::string> PaperController::eventNames() const { return swarmnav::eventNames(); }

Decision PaperController::decide(const Perception& p, RobotMemory& memory) const {
  const ControllerParams& c = params_;
  double nearest = 1e300;
  for (const auto& r : p.obstacles) nearest = std::min(nearest, r.distance);
  updateMemory(memory, p, nearest, c);

  const Vec2 to_goal = p.target - p.position;
  const double goal_distance = to_goal.norm();
  const Vec2 to_goal_unit = goal_distance > 0 ? Vec2(to_goal / goal_distance) : Vec2::Zero();

  EventInputs in;
  in.arrived = memory.arrived;
  in.trapped = memory.trapped;
  in.near_goal = !memory.arrived && goal_distance <= p.goal_radius + c.near_goal_margin;
  in.nearest_obstacle = nearest;
  in.neighbours = static_cast<int>(p.neighbours.size);
  for (const auto& nb : p.neighbours) in.nearest_neighbour_gap = std::min(in.nearest_neighbour_gap, nb.distance - 2 * p.radius);
  const Event event = c.use_priority ? selectEvent(in, c) : Event::Free;
  const Weights& w = c.weightsFor(event);

  Decision d;
  d.event = static_cast<int>(event);
  d.weights = {w.alpha, w.beta, w.gamma, w.delta};
  if (c.use_target)
    d.terms[int(Term::Target)] =
        memory.arrived && c.use_priority
            ? makeRoomForce(p.position, p.target, p.goal_radius + c.arrived_clearance, c.arrived_band, c.u_max)
            : targetForce(p.position, p.target, c.u_max);                                          // eq. 2
  if (c.use_group)
    d.terms[int(Term::Group)] = groupForce(p.neighbours, c.group_phi, c.d_formation, c.c1, c.group_law);
  if (c.use_obstacle && !p.obstacles.empty()) {
    thread_local std::vector<VirtualObstacle> virtuals;
    if (c.use_clustering) {
      clusterObstacles(p.obstacles, c.cluster_threshold * M_PI / 180.0, c.cluster_averaging, c.cluster_distance,
                       virtuals, c.cluster_order);
    } else {
      virtuals.clear();  // every hit is its own obstacle
      for (const auto& r : p.obstacles) virtuals.push_back({r.offset, r.offset, r.distance, 1});
    }
    d.clusters = static_cast<int>(virtuals.size());
    const bool trapped = memory.trapped && c.use_priority;
    d.terms[int(Term::Obstacle)] = obstacleForce(virtuals, p, memory.avoid_side, trapped, to_goal_unit, c).total();
  }
  d.terms[int(Term::Damping)] = p.velocity;
  d.force = w.alpha * d.terms[0] + w.beta * d.terms[1] + w.gamma * d.terms[2] - w.delta * d.terms[3];  // eq. 1
  return d;
}

}  // namespace swarmnav
