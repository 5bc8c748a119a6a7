#pragma once
// The commit's motion models: how a robot's velocity follows the controller's force (actuation)
// and how a differential-drive robot turns a holonomic command into what its wheels can do.
#include "engine/counter_rng.hpp"
#include "engine/robot_models.hpp"
#include "swarmnav/vec2.hpp"

namespace swarmnav {

/// The velocity after one step from velocity p under force u. The command is the paper's
/// clamp(p + u·dt, v_max); a first-order lag of time constant `lag` moves p towards it by the
/// exact factor 1 − exp(−dt/lag); the change is then limited to max_acceleration·dt; then
/// Gaussian noise of σ velocity_noise per axis is added (draws may be null when it is 0);
/// the result is clamped to v_max again.
Vec2 actuate(const ActuationDef& model, const RobotDraws* draws, const Vec2& p, const Vec2& u, double dt, double vmax);

/// A differential-drive command: forward speed and turn rate.
struct UnicycleCommand {
  double v = 0.0;      ///< m/s along the heading (negative: backwards)
  double omega = 0.0;  ///< rad/s, counter-clockwise
};

/// Feedback linearisation about the point ℓ ahead of the centre (ℓ = lookahead, or the radius
/// when it is 0): the (v, ω) that gives that point the desired velocity w, v = ⟨w, h⟩ and
/// ω = ⟨w, h⊥⟩/ℓ with h the heading, then |ω| ≤ max_angular_speed, |v| ≤ v_max and, with a wheel
/// base b > 0, both wheel speeds v ± ω·b/2 within v_max (scaled together, keeping the curvature).
UnicycleCommand unicycleCommand(const KinematicsDef& k, const Vec2& desired, double heading, double radius,
                                double vmax);

/// One unicycle step: the heading turns by ω·dt (wrapped to (−π, π]) and the velocity is v along
/// the new heading, so the robot never moves sideways.
struct UnicycleStep {
  double heading = 0.0;
  Vec2 velocity{0.0, 0.0};
};
UnicycleStep unicycleStep(const UnicycleCommand& c, double heading, double dt);

/// Angle wrapped to (−π, π].
double wrapAngle(double a);

}  // namespace swarmnav
