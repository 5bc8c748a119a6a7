// The safety layer: braking half-planes from the perception record, and the nearest permitted
// velocity by RVO2's linear programs (orca.hpp). docs/controller.md, "The safety layer", has the
// equations and why each step keeps the guarantee.
#include "swarmnav/control/safety.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "swarmnav/actuator_response.hpp"

namespace swarmnav {
namespace {

constexpr double kParallel = 1e-12;  // |cross| below this: a line parallel to the heading
// A corner between two rays stands at most this share of the hit distance nearer: a ring sparser
// than 2π/0.5 ≈ 13 rays cannot see sharp corners at all, and is trusted for these (else every hit of
// a ring of 6 rays or fewer would count as nearer than the robot itself).
constexpr double kMaxUnseen = 0.5;
// The sight speed leaves at least this many radii of braking room (a ring too sparse to resolve
// min_width before the robot is upon it would otherwise freeze the robot).
constexpr double kMinSightRoom = 0.5;

/// True when v is on the permitted side of every line.
bool permitted(const std::vector<OrcaLine>& lines, const Vec2& v) {
  for (const auto& l : lines)
    if (cross(l.direction, l.point - v) > 0.0) return false;
  return true;
}

/// What the actuator makes of `command` in one step (engine/actuation.cpp, without its noise).
Vec2 actuated(const Perception& p, const Vec2& command) {
  return clampNorm(laggedAndLimited(p.velocity, command, p.dt, p.lag, p.max_acceleration), p.max_speed);
}

/// The free space kept beyond contact: the settings' margin in radii plus the record's noise allowance, m.
double keptFree(const Perception& p, const SafetySettings& s) { return s.margin * p.radius + p.sensing_margin; }

/// The share of a hit's distance that a corner between two rays can stand nearer (one ray spacing).
double unseenShare(int rays) { return std::min(2 * M_PI / std::max(rays, 3), kMaxUnseen); }

}  // namespace

double brakingDistance(double c, double dt, double a, double lag) {
  return c * (dt + lag) + (c > 0 && a > 0 ? c * c / (2 * a) : 0.0);
}

double brakingApproachSpeed(double gap, double dt, double a, double lag) {
  const double b = dt + lag;  // metres covered per m/s of approach before braking starts
  if (gap <= 0 || a <= 0) return gap / b;  // back off at that rate; or stop at once
  // The positive root of c²/(2a) + b·c − gap = 0, in the form that does not cancel.
  return 2 * gap / (b + std::sqrt(b * b + 2 * gap / a));
}

std::size_t safetyLines(const Perception& p, const SafetySettings& s, std::vector<OrcaLine>& lines) {
  lines.clear();
  const double margin = keptFree(p, s);
  const double a = p.max_acceleration;
  // Braking straight, as the robot stops when several things are near at once, slows its approach
  // to each of them at a·c/|v| only: its braking distance towards each is c·|v|/(2a), not c²/(2a).
  const double speed = p.velocity.norm();
  // A gap at least this wide permits max_speed under both braking models: its line can never bind
  // (the believed speed may be above max_speed, with velocity noise).
  const double free_gap =
      p.max_speed * (1.5 * p.dt + p.lag) + (a > 0 ? p.max_speed * std::max(p.max_speed, speed) / (2 * a) : 0.0);
  // Between two rays the surface is not seen: a corner pointing at the robot can stand up to about a
  // ray spacing's arc (d·2π/rays) nearer than the hits beside it, so each hit counts that much nearer.
  const double unseen = unseenShare(p.rays);
  auto approach = [&](double gap) {
    const double c = brakingApproachSpeed(gap, p.dt, a, p.lag);
    if (a <= 0 || gap <= 0) return c;
    return std::min(c, gap / (1.5 * p.dt + p.lag + speed / (2 * a)));
  };
  for (const auto& hit : p.obstacles) {
    const double gap = hit.distance * (1 - unseen) - p.radius - margin;
    if (gap >= free_gap || !(hit.distance > 0)) continue;  // cannot bind; or no direction to brake along
    lines.push_back(orcaStepLine(hit.offset / hit.distance, approach(gap)));
  }
  const std::size_t obstacle_lines = lines.size();
  for (const auto& nb : p.neighbours) {
    const double rj = nb.radius > 0 ? nb.radius : p.radius;  // a record without sizes: the robot's own
    const double gap = nb.distance - p.radius - rj - margin;
    if (!(nb.distance > 0)) continue;  // on the very same point: no direction to brake along
    const Vec2 towards = nb.offset / nb.distance;
    const double own = p.velocity.dot(towards);
    const double theirs = -(p.velocity + nb.relative_velocity).dot(towards);  // its approach towards this robot
    // Half of the gap is this robot's: the neighbour, running the same rule, keeps to the other half.
    // The half moves by half of what the two close in a step: a neighbour coming faster than this
    // robot takes that much more of this robot's half by the next step, so it counts now.
    const double share = 0.5 * (gap - std::max(0.0, theirs - own) * p.dt);
    if (share >= free_gap) continue;  // approach(share) ≥ max_speed: cannot bind (and skips its root)
    const double c = approach(share);
    if (c >= p.max_speed) continue;  // permits every velocity within max_speed
    lines.push_back(orcaStepLine(towards, c));
  }
  return obstacle_lines;
}

double sightSpeed(const Perception& p, const SafetySettings& s) {
  // A robot first seen at the vision radius, of this robot's size, may be coming at the same speed:
  // the closing speed then, twice this, must be one that the two, both braking, can stop from.
  const double margin = keptFree(p, s);
  const double gap = p.vision_radius - 2 * p.radius - margin;
  const double closing = brakingApproachSpeed(gap, p.dt, 2 * p.max_acceleration, p.lag);
  // An obstacle face min_width wide falls between two rays until it is nearer than min_width over
  // the ray spacing: the robot must be able to stop short of it from there.
  const double seen = std::min(p.vision_radius, s.min_width / (2 * M_PI / std::max(p.rays, 3)));
  const double room = std::max(seen * (1 - unseenShare(p.rays)) - p.radius - margin, kMinSightRoom * p.radius);
  const double approach = brakingApproachSpeed(room, p.dt, p.max_acceleration, p.lag);
  return std::min({p.max_speed, std::max(0.0, 0.5 * closing), std::max(0.0, approach)});
}

SafetyOutcome safeVelocity(const Perception& p, const Vec2& command, const SafetySettings& s, SafetyScratch& k) {
  const std::size_t hard = safetyLines(p, s, k.lines);
  const double speed = sightSpeed(p, s);
  SafetyOutcome out;
  out.velocity = command;
  const Vec2 next = actuated(p, command);
  // The sight cap is checked only where it is below max_speed: the actuator clamps to max_speed
  // itself, and a command a rounding error above it must stay the controller's, bit for bit.
  const bool too_fast = speed < p.max_speed && next.squaredNorm() > speed * speed;
  if (!too_fast && (k.lines.empty() || permitted(k.lines, next))) return out;
  out.changed = true;
  const double reach = p.max_acceleration > 0 ? p.max_acceleration * p.dt : 0.0;
  // When the lines leave no velocity, the one that violates the robots' lines least, the obstacles'
  // kept (the neighbours brake too; a wall does not) unless they alone leave none: then all least.
  if (reach <= 0) {  // every velocity within max_speed is reachable: the speed circle is the LP's circle
    Vec2 v = command;
    const std::size_t failed = orcaLinearProgram2(k.lines, speed, command, false, v);
    if (failed < k.lines.size()) {
      orcaLinearProgram3(k.lines, failed < hard ? 0 : hard, failed, speed, v, k.fallback);
      out.infeasible = true;
    }
    out.velocity = clampNorm(v, speed);
    return out;
  }
  // An acceleration limit: solve for the change w = v − p within the reachable disc |w| ≤ a·dt.
  k.shifted.resize(k.lines.size());
  for (std::size_t i = 0; i < k.lines.size(); ++i) k.shifted[i] = {k.lines[i].point - p.velocity, k.lines[i].direction};
  Vec2 w = command - p.velocity;
  const std::size_t failed = orcaLinearProgram2(k.shifted, reach, command - p.velocity, false, w);
  if (failed < k.shifted.size()) {
    orcaLinearProgram3(k.shifted, failed < hard ? 0 : hard, failed, reach, w, k.fallback);
    out.infeasible = true;
  }
  // The projection onto the speed disc is the nearest point there: it stays within reach of p
  // when p is inside, and, scaling towards 0, on the permitted side of every line that 0 is on.
  // A robot already faster than the sight speed brakes towards that point as hard as it can.
  const Vec2 v = clampNorm(p.velocity + w, speed);
  out.velocity = p.velocity + clampNorm(v - p.velocity, reach);
  return out;
}

Vec2 safeForce(const Perception& p, const Vec2& force, const SafetySettings& s, SafetyScratch& k,
               SafetyOutcome* outcome) {
  const Vec2 command = clampNorm(p.velocity + force * p.dt, p.max_speed);
  const SafetyOutcome o = safeVelocity(p, command, s, k);
  if (outcome) *outcome = o;
  if (!o.changed) return force;
  // The command whose lagged step lands on v_safe (a lag moves only a fraction of the way).
  return (o.velocity - p.velocity) / (p.dt * lagShare(p.dt, p.lag));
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
