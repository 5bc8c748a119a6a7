#pragma once
/// @file ray_obstacles.hpp
/// Obstacles as a ray ring sees them: neighbouring rays whose hits lie closer together than the
/// robot's diameter belong to one obstacle (the robot cannot pass between them). Controllers that
/// want one force per obstacle, not one per ray, take the nearest hit of each such run.
#include <vector>

#include "swarmnav/control/perception.hpp"

namespace swarmnav {

/// The nearest hit of every run of neighbouring rays whose consecutive hits are closer than
/// `join_gap` (runs wrap around the ring). Output in ray order of the nearest hits.
/// @param readings the ray hits, in ray order (as the perception record holds them)
/// @param rays     rays in the ring
void nearestHitPerObstacle(Span<ObstacleReading> readings, int rays, double join_gap,
                           std::vector<ObstacleReading>& out);

/// Whether a disc of radius `half_width` moving along unit `direction` would touch a hit before it
/// has travelled `distance`.
bool pathBlocked(Span<ObstacleReading> readings, const Vec2& direction, double distance, double half_width);

}  // namespace swarmnav
