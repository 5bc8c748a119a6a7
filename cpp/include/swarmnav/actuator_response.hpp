#pragma once
/// @file actuator_response.hpp
/// How a velocity follows a commanded one in one step, without noise: the part of the actuation
/// model that the engine applies at the commit (engine/actuation.cpp) and that the safety layer
/// (control/safety.cpp) must predict exactly. One definition, so the two cannot drift apart.
#include <cmath>

#include "swarmnav/vec2.hpp"

namespace swarmnav {

/// The share of the way to a constant command that a first-order lag of time constant `lag`
/// covers in one step, 1 − e^(−dt/lag) (exact); 1 without a lag.
inline double lagShare(double dt, double lag) { return lag > 0 ? -std::expm1(-dt / lag) : 1.0; }

/// The velocity one step after `p` under the command `command`: the lag's share of the change,
/// then at most max_acceleration·dt of it (no limit when max_acceleration is 0). Not clamped to
/// the speed limit (the engine adds its noise first).
inline Vec2 laggedAndLimited(const Vec2& p, const Vec2& command, double dt, double lag, double max_acceleration) {
  Vec2 change = command - p;
  if (lag > 0) change *= lagShare(dt, lag);
  if (max_acceleration > 0) change = clampNorm(change, max_acceleration * dt);
  return p + change;
}

}  // namespace swarmnav
