#pragma once
/// @file obstacle_behaviour.hpp
/// Obstacle avoidance (paper 2.3, eq. 5; SPEC 4.3): u_obstacle = F_g + F_p + F_⊥ over virtual obstacles.
#include <vector>

#include "swarmnav/control/clustering.hpp"
#include "swarmnav/control/controller_params.hpp"

namespace swarmnav {

/// The three parts of eq. 5, summed over the virtual obstacles, kept apart for introspection and tests.
struct ObstacleForces {
  Vec2 potential{0.0, 0.0};      ///< F_p
  Vec2 perpendicular{0.0, 0.0};  ///< F_⊥ (when trapped: along the followed wall)
  Vec2 gyroscopic{0.0, 0.0};     ///< F_g
  Vec2 total() const { return potential + perpendicular + gyroscopic; }
};

/// F_p for one obstacle at `offset` (robot centre → surface): −φ(d − safe)·n̂ when closer than safe.
Vec2 potentialForce(const Vec2& offset, double distance, const ControllerParams& params);

/// F_⊥ for one obstacle: side·|F|·leftOf(n̂), perpendicular to the robot–obstacle vector.
/// |F| grows from 0 at the vision radius to perp_gain at the safe distance, scaled by how much the
/// obstacle blocks the way to the target (1 when trapped: then the side alone steers).
Vec2 perpendicularForce(const Vec2& offset, double distance, int side, const Vec2& to_target_unit, bool trapped,
                        double vision_radius, const ControllerParams& params);

/// F_g for one obstacle: perpendicular to the robot's own velocity (it does no work), only while the
/// robot moves towards the obstacle, growing as the clearance shrinks. Turns away from the obstacle;
/// head-on, towards the remembered side.
Vec2 gyroscopicForce(const Vec2& offset, double distance, const Vec2& velocity, double radius, int side,
                     const ControllerParams& params);

/// The side (+1: keep obstacles on the right, i.e. move to the left of them; −1: the mirror) that
/// leads towards the target: the side on which the ring of rays finds a free direction soonest,
/// scanning from the target direction; ties by the nearest obstacle's side of the target line.
int chooseSide(const Perception& perception, const Vec2& to_target_unit);

/// Trapped wall following by the ring of rays (the right- or left-hand rule): from the nearest hit,
/// turn towards `side` (+1 counter-clockwise: obstacles kept on the right) to the first ray that
/// meets nothing within follow_distance. Hugs straight walls and turns round a wall's end.
/// @return that ray's unit direction, or zero when every ray is blocked.
Vec2 followDirection(const Perception& perception, int side, double follow_distance);

/// True when the ray nearest to `direction` meets no obstacle closer than `range`: the way is open.
bool directionFree(const Perception& perception, const Vec2& direction, double range);

/// u_obstacle (eq. 5) over the virtual obstacles.
ObstacleForces obstacleForce(const std::vector<VirtualObstacle>& obstacles, const Perception& perception,
                             int side, bool trapped, const Vec2& to_target_unit, const ControllerParams& params);

}  // namespace swarmnav
