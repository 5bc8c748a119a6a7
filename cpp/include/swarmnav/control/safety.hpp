#pragma once
/// @file safety.hpp
/// The safety layer: the last stage of every decision before the commit. It replaces the velocity a
/// controller commands by the nearest one from which the robot can still stop, by braking at its own
/// acceleration limit, before it touches anything it perceives: a discrete control barrier function
/// h = gap − braking distance ≥ 0 per neighbour and per ray hit, as half-planes of velocities solved
/// with RVO2's linear programs (docs/controller.md, "The safety layer"). It reads the robot's
/// perception record alone (the locality rule).
#include <cstddef>
#include <vector>

#include "swarmnav/control/orca.hpp"
#include "swarmnav/control/perception.hpp"

namespace swarmnav {

/// The scenario's `controller.safety` and `controller.safety_margin`.
struct SafetySettings {
  bool enabled = false;
  double margin = 0.1;  ///< kept free beyond contact, in robot radii (plus the record's noise allowance)
  double min_width = 0.2;  ///< the narrowest obstacle face the robot must see in time to stop, m
};

/// The fastest approach speed towards something `gap` metres away (beyond the margin) from which the
/// robot still stops short of it: the largest c with c·(dt + lag) + c²/(2a) ≤ gap (the step at c, the
/// lag's exponential tail c·lag, then braking at a; no braking term when a = 0, a robot that stops at
/// once). Negative for a negative gap (the robot must back off at that speed). m/s.
double brakingApproachSpeed(double gap, double dt, double max_acceleration, double lag);

/// How far towards something a robot approaching it at c m/s still comes if it brakes from the next
/// step on: c·(dt + lag) + c²/(2a) (no braking term for c ≤ 0 or a = 0); brakingApproachSpeed's
/// inverse for c ≥ 0. m.
double brakingDistance(double c, double dt, double max_acceleration, double lag);

/// What the safety layer did to one command.
struct SafetyOutcome {
  Vec2 velocity{0.0, 0.0};  ///< the permitted velocity, |v| ≤ max speed, m/s
  bool changed = false;     ///< the command was not permitted
  bool infeasible = false;  ///< no reachable velocity met every constraint: the least violating one
};

/// Reused storage of the safety layer (one per thread).
struct SafetyScratch {
  std::vector<OrcaLine> lines;    ///< the safety lines, in velocity space
  std::vector<OrcaLine> shifted;  ///< the same about the current velocity (the reachable disc's centre)
  std::vector<OrcaLine> fallback; ///< the 3-D linear program's projected lines
};

/// The braking half-planes of robot `p`: one per neighbour (half the gap is this robot's: its
/// neighbour, running the same rule, owns the other half) and one per ray hit (all of the gap), each
/// permitting an approach speed along the line of sight of at most brakingApproachSpeed. Only lines
/// that a velocity of at most max_speed could violate are kept. `lines` is overwritten, the ray
/// hits' lines first. @return how many lines come from ray hits.
std::size_t safetyLines(const Perception& p, const SafetySettings& s, std::vector<OrcaLine>& lines);

/// The speed from which the robot stops short of what it sees first: within half the gap to a robot
/// of its own size at the vision radius (which may be coming as fast), and short of an obstacle face
/// min_width wide where the ray ring first resolves it (min_width over the ray spacing, at most the
/// vision radius, counted a ray spacing nearer for a corner between rays), leaving at least half a
/// radius of braking room (a ring too sparse to resolve min_width in time is trusted for what it
/// resolves): nothing it cannot see yet can be too close to stop for. max_speed when that is slower
/// (without an acceleration limit or lag, unless one step's travel outruns what the ring resolves:
/// few rays, long steps). m/s.
double sightSpeed(const Perception& p, const SafetySettings& s);

/// The permitted velocity nearest to `command` (the controller's commanded velocity, |command| ≤ max
/// speed): within sightSpeed, within max_acceleration·dt of the current velocity, and on the permitted
/// side of every safety line; when no such velocity exists, the reachable one that violates the lines
/// least; a robot already faster than sightSpeed brakes towards it by max_acceleration·dt. `command` itself (bit for bit) when what the actuator makes of it is permitted. The lines
/// are left in scratch.lines.
SafetyOutcome safeVelocity(const Perception& p, const Vec2& command, const SafetySettings& s, SafetyScratch& scratch);

/// The force to put in the decision instead of `force` (u, m/s², unit mass: the command is
/// clamp(p + u·dt, v_max)): `force` itself when its command is permitted, else the force whose
/// command the actuator turns into v_safe ((v_safe − p)/dt, divided by the lag's one-step factor).
Vec2 safeForce(const Perception& p, const Vec2& force, const SafetySettings& s, SafetyScratch& scratch,
               SafetyOutcome* outcome = nullptr);

/// The forward speeds [lo, hi] along the unit heading `heading` that the safety lines permit (a
/// differential-drive robot moves along its heading only); lo ≤ 0 ≤ hi whenever every line lets the
/// robot stand still. Empty (lo > hi) when no speed along it does.
struct SpeedRange {
  double lo = 0.0, hi = 0.0;
};
SpeedRange permittedSpeedsAlong(const std::vector<OrcaLine>& lines, const Vec2& heading, double max_speed);

}  // namespace swarmnav
