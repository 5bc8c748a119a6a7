// The safety layer: braking half-planes from the perception record, and the nearest permitted
// velocity by RVO2's linear programs (orca.hpp). docs/controller.md, "The safety layer", has the
// equations and why each step keeps the guarantee.
#include "swarmnav/control/safety.hpp"

#include <cmath>
#include <limits>

namespace swarmnav {
namespace {

constexpr double kParallel = 1e-12;  // |cross| below this: a line parallel to the heading

/// True when v is on the permitted side of every line.
bool permitted(const std::vector<OrcaLine>& lines, const Vec2& v) {
  for (const auto& l : lines)
    if (cross(l.direction, l.point - v) > 0.0) return false;
  return true;
}

/// The lag's one-step factor 1 − e^(−dt/τ) (1 without a lag), as the actuator applies it.
double lagFactor(double dt, double lag) { return lag > 0 ? -std::expm1(-dt / lag) : 1.0; }

/// What the actuator makes of `command` in one step (engine/actuation.cpp, without its noise).
Vec2 actuated(const Perception& p, const Vec2& command) {
  Vec2 change = (command - p.velocity) * lagFactor(p.dt, p.lag);
  if (p.max_acceleration > 0) change = clampNorm(change, p.max_acceleration * p.dt);
  return clampNorm(p.velocity + change, p.max_speed);
}

}  // namespace

double brakingApproachSpeed(double gap, double dt, double a, double lag) {
  const double b = dt + lag;  // metres covered per m/s of approach before braking starts
  if (gap <= 0 || a <= 0) return gap / b;  // back off at that rate; or stop at once
  // The positive root of c²/(2a) + b·c − gap = 0, in the form that does not cancel.
  return 2 * gap / (b + std::sqrt(b * b + 2 * gap / a));
}

void safetyLines(const Perception& p, const SafetySettings& s, std::vector<OrcaLine>& lines) {
  lines.clear();
  const double margin = s.margin * p.radius + p.sensing_margin;
  const double a = p.max_acceleration;
  // A gap at least this wide permits max_speed: such a line can never bind.
  const double free_gap = p.max_speed * (p.dt + p.lag) + (a > 0 ? p.max_speed * p.max_speed / (2 * a) : 0.0);
  auto add = [&](const Vec2& offset, double distance, double share_of_gap) {
    if (!(distance > 0)) return;  // on the very same point: no direction to brake along
    if (share_of_gap >= free_gap) return;
    const double c = brakingApproachSpeed(share_of_gap, p.dt, a, p.lag);
    lines.push_back(orcaStepLine(offset / distance, c));
  };
  for (const auto& nb : p.neighbours) {
    const double rj = nb.radius > 0 ? nb.radius : p.radius;  // a record without sizes: the robot's own
    add(nb.offset, nb.distance, 0.5 * (nb.distance - p.radius - rj - margin));
  }
  for (const auto& hit : p.obstacles) add(hit.offset, hit.distance, hit.distance - p.radius - margin);
}

SafetyOutcome safeVelocity(const Perception& p, const Vec2& command, const SafetySettings& s, SafetyScratch& k) {
  safetyLines(p, s, k.lines);
  SafetyOutcome out;
  out.velocity = command;
  if (k.lines.empty() || permitted(k.lines, actuated(p, command))) return out;
  out.changed = true;
  const double reach = p.max_acceleration > 0 ? p.max_acceleration * p.dt : 0.0;
  if (reach <= 0) {  // every velocity within max_speed is reachable: the speed circle is the LP's circle
    Vec2 v = command;
    const std::size_t failed = orcaLinearProgram2(k.lines, p.max_speed, command, false, v);
    if (failed < k.lines.size()) {
      orcaLinearProgram3(k.lines, 0, failed, p.max_speed, v, k.fallback);
      out.infeasible = true;
    }
    out.velocity = clampNorm(v, p.max_speed);
    return out;
  }
  // An acceleration limit: solve for the change w = v − p within the reachable disc |w| ≤ a·dt.
  k.shifted.resize(k.lines.size());
  for (std::size_t i = 0; i < k.lines.size(); ++i) k.shifted[i] = {k.lines[i].point - p.velocity, k.lines[i].direction};
  Vec2 w = command - p.velocity;
  const std::size_t failed = orcaLinearProgram2(k.shifted, reach, command - p.velocity, false, w);
  if (failed < k.shifted.size()) {
    orcaLinearProgram3(k.shifted, 0, failed, reach, w, k.fallback);
    out.infeasible = true;
  }
  // The projection onto the speed disc is the nearest point there: it stays within reach of p
  // (which is inside), and, scaling towards 0, on the permitted side of every line that 0 is on.
  out.velocity = clampNorm(p.velocity + w, p.max_speed);
  return out;
}

Vec2 safeForce(const Perception& p, const Vec2& force, const SafetySettings& s, SafetyScratch& k,
               SafetyOutcome* outcome) {
  const Vec2 command = clampNorm(p.velocity + force * p.dt, p.max_speed);
  const SafetyOutcome o = safeVelocity(p, command, s, k);
  if (outcome) *outcome = o;
  if (!o.changed) return force;
  // The command whose lagged step lands on v_safe (a lag moves only a fraction of the way).
  return (o.velocity - p.velocity) / (p.dt * lagFactor(p.dt, p.lag));
}

SpeedRange permittedSpeedsAlong(const std::vector<OrcaLine>& lines, const Vec2& h, double max_speed) {
  SpeedRange r{-max_speed, max_speed};
  for (const auto& l : lines) {
    // v = t·h is permitted when t·cross(d, h) ≥ cross(d, point).
    const double along = cross(l.direction, h), need = cross(l.direction, l.point);
    if (along > kParallel) r.lo = std::max(r.lo, need / along);
    else if (along < -kParallel) r.hi = std::min(r.hi, need / along);
    else if (need > 0) return {1.0, -1.0};  // parallel to the heading and not met by any speed along it
  }
  return r;
}

}  // namespace swarmnav
