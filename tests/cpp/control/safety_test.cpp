// The safety layer: the braking speed against the quadratic solved by hand, its inverse, the
// braking half-planes checked by velocities just inside and outside them, and safeVelocity's
// promises (bit for bit when permitted, the braking bound, the reachable disc, never NaN).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "swarmnav/control/safety.hpp"

using namespace swarmnav;

namespace {
constexpr double kEps = 1e-9;  // how far inside or outside a boundary the probing velocities lie

/// orca.hpp's definition: v is permitted when cross(direction, point − v) ≤ 0.
bool permitted(const OrcaLine& l, const Vec2& v) { return cross(l.direction, l.point - v) <= 0.0; }
bool permittedByAll(const std::vector<OrcaLine>& lines, const Vec2& v) {
  for (const auto& l : lines)
    if (!permitted(l, v)) return false;
  return true;
}

/// The half-plane v·u ≤ c built by hand (u a unit vector): boundary through c·u, running left of u.
OrcaLine approachAtMost(const Vec2& u, double c) { return {c * u, Vec2(-u.y(), u.x())}; }

/// The ray hits of a straight wall x = d in front of a robot at the origin: ray k (angle 2πk/rays)
/// hits it at (d, d·tan θ), d/cos θ away, when that is within the vision radius.
std::vector<ObstacleReading> wallAhead(double d, int rays, double vision) {
  std::vector<ObstacleReading> hits;
  for (int k = 0; k < rays; ++k) {
    const double t = 2 * M_PI * k / rays, c = std::cos(t);
    if (c <= 0 || d / c > vision) continue;
    hits.push_back({Vec2(d, d * std::tan(t)), d / c, k});
  }
  return hits;
}

/// The record the hand calculations below use: dt = 0.1, a = 2 m/s², no lag, r = 0.25 m, v_max = 2,
/// so that the margin is 0.1·0.25 = 0.025 m and the braking quadratic is c·0.1 + c²/4 = gap.
Perception handRecord() {
  Perception p;
  p.dt = 0.1;
  p.max_acceleration = 2.0;
  p.lag = 0.0;
  p.radius = 0.25;
  p.max_speed = 2.0;
  return p;
}

/// The positive root of c²/(2a) + b·c − gap = 0 by the school formula, c = a·(−b + √(b² + 2·gap/a)):
/// written out independently of the code's cancellation-free form.
double quadraticRoot(double gap, double b, double a) { return a * (-b + std::sqrt(b * b + 2 * gap / a)); }
}  // namespace

// ---------------------------------------------------------------------------------------------
// brakingApproachSpeed / brakingDistance

// gap 1 m, dt 0.1, a 2, no lag: c·0.1 + c²/4 = 1 ⇔ c² + 0.4c − 4 = 0 ⇔ c = (−0.4 + √16.16)/2
// = (−0.4 + 4.0199502484)/2 = 1.8099751242 m/s.
// gap 2 m, dt 0.5, a 1, lag 0.5 (b = 1): c + c²/2 = 2 ⇔ c² + 2c − 4 = 0 ⇔ c = −1 + √5 = 1.2360679775.
TEST(SafetyBraking, ApproachSpeedByHand) {
  EXPECT_NEAR(brakingApproachSpeed(1.0, 0.1, 2.0, 0.0), (-0.4 + std::sqrt(16.16)) / 2, 1e-12);
  EXPECT_NEAR(brakingApproachSpeed(1.0, 0.1, 2.0, 0.0), 1.8099751242, 1e-10);
  EXPECT_NEAR(brakingApproachSpeed(2.0, 0.5, 1.0, 0.5), std::sqrt(5.0) - 1, 1e-12);
  EXPECT_NEAR(brakingApproachSpeed(2.0, 0.5, 1.0, 0.5), 1.2360679775, 1e-10);
  EXPECT_EQ(brakingApproachSpeed(0.0, 0.1, 2.0, 0.0), 0.0);  // touching: no approach at all
}

// a = 0 (stops at once): c·(dt + lag) = gap. 1/(0.25 + 0.25) = 2; 0.3/0.1 = 3.
TEST(SafetyBraking, NoAccelerationLimitIsGapOverDelay) {
  EXPECT_DOUBLE_EQ(brakingApproachSpeed(1.0, 0.25, 0.0, 0.25), 2.0);
  EXPECT_NEAR(brakingApproachSpeed(0.3, 0.1, 0.0, 0.0), 3.0, 1e-12);
}

// A negative gap: back off at gap/(dt + lag), with or without an acceleration limit:
// −0.5/(0.1 + 0.15) = −2.
TEST(SafetyBraking, NegativeGapBacksOffAtGapOverDelay) {
  EXPECT_NEAR(brakingApproachSpeed(-0.5, 0.1, 2.0, 0.15), -2.0, 1e-12);
  EXPECT_NEAR(brakingApproachSpeed(-0.5, 0.1, 0.0, 0.15), -2.0, 1e-12);
}

// c = 2, dt 0.1, a 2: 2·0.1 + 4/4 = 1.2 m. No braking term when c ≤ 0 or a = 0.
TEST(SafetyBraking, DistanceByHand) {
  EXPECT_NEAR(brakingDistance(2.0, 0.1, 2.0, 0.0), 1.2, 1e-12);
  EXPECT_NEAR(brakingDistance(2.0, 0.1, 2.0, 0.1), 1.4, 1e-12);
  EXPECT_NEAR(brakingDistance(-1.0, 0.1, 2.0, 0.1), -0.2, 1e-12);
  EXPECT_NEAR(brakingDistance(2.0, 0.1, 0.0, 0.1), 0.4, 1e-12);
}

// The header's inverse: brakingDistance(brakingApproachSpeed(g)) = g, for c ≥ 0 and (both linear
// there) for a negative gap too; and the speed grows with the gap.
TEST(SafetyBraking, DistanceInvertsApproachSpeed) {
  const double gaps[] = {-1.0, -0.1, 0.0, 1e-6, 0.01, 0.1, 0.5, 1.0, 3.0, 10.0, 50.0};
  for (double dt : {0.01, 0.03, 0.1})
    for (double a : {0.0, 0.5, 2.0, 10.0})
      for (double lag : {0.0, 0.05, 0.3}) {
        double previous = -1e300;
        for (double g : gaps) {
          const double c = brakingApproachSpeed(g, dt, a, lag);
          EXPECT_NEAR(brakingDistance(c, dt, a, lag), g, 1e-12) << "g " << g << " dt " << dt << " a " << a << " lag " << lag;
          if (a > 0 && g > 0) {
            EXPECT_NEAR(c, quadraticRoot(g, dt + lag, a), 1e-9 * (1 + c));
          }
          EXPECT_GT(c, previous);
          previous = c;
        }
      }
}

// ---------------------------------------------------------------------------------------------
// safetyLines

TEST(SafetyLines, NothingSeenGivesNoLines) {
  const Perception p = handRecord();
  std::vector<OrcaLine> lines = {approachAtMost(Vec2(1, 0), 1.0)};  // stale content is overwritten
  EXPECT_EQ(safetyLines(p, SafetySettings{}, lines), 0u);
  EXPECT_TRUE(lines.empty());
}

// A neighbour 3.5 m away: half of the gap 3.5 − 0.5 − 0.025 = 2.975 is 1.4875 m, whose braking speed
// (c² + 0.4c − 5.95 = 0: c = 2.2474) exceeds v_max = 2. A ray hit 3.9 m away: even the whole gap
// 3.625 m (c = 3.61) exceeds it, and the line that counts a ray spacing's arc nearer
// (3.9·(1 − 2π/32) − 0.275 = 2.86 m, c = 2.84) too. Neither can bind, so neither is kept.
TEST(SafetyLines, FarThingsCannotBind) {
  Perception p = handRecord();
  ASSERT_GT(quadraticRoot(1.4875, 0.1, 2.0), p.max_speed);
  ASSERT_GT(quadraticRoot(3.9 * (1 - 2 * M_PI / 32) - 0.275, 0.1, 2.0), p.max_speed);
  std::vector<NeighbourReading> nb = {{Vec2(0.0, 3.5), Vec2(0, 0), 3.5}};
  std::vector<ObstacleReading> hits = {{Vec2(3.9, 0.0), 3.9, 0}};
  p.neighbours = {nb.data(), nb.size()};
  p.obstacles = {hits.data(), hits.size()};
  std::vector<OrcaLine> lines;
  EXPECT_EQ(safetyLines(p, SafetySettings{}, lines), 0u);
  EXPECT_TRUE(lines.empty());
}

// A still neighbour 2.525 m away along u = (0.6, 0.8), of the robot's size (radius 0: not known):
// gap = 2.525 − 0.25 − 0.25 − 0.025 = 2 m, this robot's half 1 m, braking speed 1.8099751242 (above).
// The one line permits approach speeds along u up to that and no more, and says nothing sideways.
TEST(SafetyLines, NearNeighbourKeepsHalfTheGap) {
  Perception p = handRecord();
  const Vec2 u(0.6, 0.8), side(-0.8, 0.6);
  std::vector<NeighbourReading> nb = {{2.525 * u, Vec2(0, 0), 2.525}};
  p.neighbours = {nb.data(), nb.size()};
  std::vector<OrcaLine> lines;
  EXPECT_EQ(safetyLines(p, SafetySettings{}, lines), 0u);
  ASSERT_EQ(lines.size(), 1u);
  const double c = (-0.4 + std::sqrt(16.16)) / 2;
  for (double s : {0.0, 1.0, -1.0}) {
    EXPECT_TRUE(permitted(lines[0], (c - kEps) * u + s * side)) << s;
    EXPECT_FALSE(permitted(lines[0], (c + kEps) * u + s * side)) << s;
  }
  EXPECT_TRUE(permitted(lines[0], -p.max_speed * u));  // moving away is always allowed
}

// The neighbour's own radius when the record has it: 0.5 m at 2.775 m leaves the same 2 m gap.
TEST(SafetyLines, NeighbourRadiusWhenKnown) {
  Perception p = handRecord();
  std::vector<NeighbourReading> nb = {{Vec2(2.775, 0.0), Vec2(0, 0), 2.775, 0.5}};
  p.neighbours = {nb.data(), nb.size()};
  std::vector<OrcaLine> lines;
  safetyLines(p, SafetySettings{}, lines);
  ASSERT_EQ(lines.size(), 1u);
  const double c = (-0.4 + std::sqrt(16.16)) / 2;
  EXPECT_TRUE(permitted(lines[0], Vec2(c - kEps, 0.0)));
  EXPECT_FALSE(permitted(lines[0], Vec2(c + kEps, 0.0)));
}

// Moving towards the still neighbour, or with the neighbour coming at it, the robot's line is never
// more permissive than the half-gap braking speed ("at most brakingApproachSpeed").
TEST(SafetyLines, MovingNeverPermitsMoreThanTheHalfGapSpeed) {
  const double c = (-0.4 + std::sqrt(16.16)) / 2;
  for (double own : {0.0, 1.0, 1.8})
    for (double theirs : {0.0, 0.5, 1.5}) {
      Perception p = handRecord();
      p.velocity = Vec2(own, 0.0);
      // p_j − p_i, the neighbour moving at −theirs along x (towards this robot).
      std::vector<NeighbourReading> nb = {{Vec2(2.525, 0.0), Vec2(-theirs - own, 0.0), 2.525}};
      p.neighbours = {nb.data(), nb.size()};
      std::vector<OrcaLine> lines;
      safetyLines(p, SafetySettings{}, lines);
      ASSERT_EQ(lines.size(), 1u) << own << " " << theirs;
      EXPECT_FALSE(permitted(lines[0], Vec2(c + kEps, 0.0))) << own << " " << theirs;
      EXPECT_TRUE(permitted(lines[0], Vec2(-1.0, 0.0))) << own << " " << theirs;  // backing off is allowed
    }
}

// Two ray hits 1 m away (ahead and to the left) and a neighbour 2.525 m behind: three lines, the two
// of the hits first, and the return value says 2. A hit's line bounds the approach by the whole gap
// 1 − 0.275 = 0.725 m (c² + 0.4c − 2.9 = 0: c = 1.5146) at most.
TEST(SafetyLines, RayHitLinesComeFirstAndAreCounted) {
  Perception p = handRecord();
  std::vector<ObstacleReading> hits = {{Vec2(1.0, 0.0), 1.0, 0}, {Vec2(0.0, 1.0), 1.0, 8}};
  std::vector<NeighbourReading> nb = {{Vec2(-2.525, 0.0), Vec2(0, 0), 2.525}};
  p.obstacles = {hits.data(), hits.size()};
  p.neighbours = {nb.data(), nb.size()};
  std::vector<OrcaLine> lines;
  EXPECT_EQ(safetyLines(p, SafetySettings{}, lines), 2u);
  ASSERT_EQ(lines.size(), 3u);
  const double hit_c = quadraticRoot(0.725, 0.1, 2.0), nb_c = (-0.4 + std::sqrt(16.16)) / 2;
  const Vec2 towards[] = {Vec2(1, 0), Vec2(0, 1), Vec2(-1, 0)};
  const double bound[] = {hit_c, hit_c, nb_c};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(lines[i].direction.dot(towards[i]), 0.0, 1e-12) << i;  // a boundary across the line of sight
    EXPECT_FALSE(permitted(lines[i], (bound[i] + kEps) * towards[i])) << i;
    EXPECT_TRUE(permitted(lines[i], -towards[i])) << i;
    EXPECT_TRUE(permitted(lines[i], Vec2(0, 0))) << i;  // standing still is fine at these gaps
  }
}

// ---------------------------------------------------------------------------------------------
// safeVelocity

// Nothing in view, no acceleration limit: the command itself, bit for bit.
TEST(SafetyVelocity, PermittedCommandComesBackBitForBit) {
  Perception p;
  p.velocity = Vec2(0.4, 0.1);
  const Vec2 command(1.3, -0.7);
  SafetyScratch k;
  const SafetyOutcome o = safeVelocity(p, command, SafetySettings{}, k);
  EXPECT_EQ(o.velocity.x(), command.x());
  EXPECT_EQ(o.velocity.y(), command.y());
  EXPECT_FALSE(o.changed);
  EXPECT_FALSE(o.infeasible);
}

// A line present but not binding (the neighbour ahead permits 1.81 m/s along x), a limit and a
// command within reach (|Δv| = 0.112 < a·dt = 0.2) and below the sight speed: still bit for bit.
TEST(SafetyVelocity, PermittedCommandWithLinesComesBackBitForBit) {
  Perception p = handRecord();
  p.velocity = Vec2(0.5, 0.3);
  std::vector<NeighbourReading> nb = {{Vec2(2.525, 0.0), Vec2(-0.5, -0.3), 2.525}};
  p.neighbours = {nb.data(), nb.size()};
  const Vec2 command(0.6, 0.35);
  ASSERT_LT(command.norm(), sightSpeed(p, SafetySettings{}));
  SafetyScratch k;
  const SafetyOutcome o = safeVelocity(p, command, SafetySettings{}, k);
  EXPECT_EQ(k.lines.size(), 1u);  // the lines are left in scratch
  EXPECT_EQ(o.velocity.x(), command.x());
  EXPECT_EQ(o.velocity.y(), command.y());
  EXPECT_FALSE(o.changed);
}

// Full speed at a wall 0.4 m ahead, no acceleration limit, dt 0.1: along every hit direction u_k the
// approach is at most the whole gap's speed (d_k − 0.275)/0.1 — 1.25 m/s straight ahead.
TEST(SafetyVelocity, WallAheadWithoutLimitIsBraked) {
  Perception p;
  p.dt = 0.1;
  p.velocity = Vec2(2.0, 0.0);
  const std::vector<ObstacleReading> hits = wallAhead(0.4, p.rays, p.vision_radius);
  p.obstacles = {hits.data(), hits.size()};
  SafetyScratch k;
  const SafetyOutcome o = safeVelocity(p, Vec2(2.0, 0.0), SafetySettings{}, k);
  EXPECT_TRUE(o.changed);
  EXPECT_LE(o.velocity.x(), 1.25 + 1e-9);
  EXPECT_LE(o.velocity.norm(), p.max_speed + 1e-12);
  for (const auto& h : hits)
    EXPECT_LE(o.velocity.dot(h.offset / h.distance), (h.distance - 0.275) / 0.1 + 1e-9) << h.ray;
}

// At 1 m/s towards a wall 0.8 m ahead, commanding 1.2 m/s, a = 2 (reach 0.2 m/s): the command is
// reduced, stays within reach, within v_max, and under every hit's whole-gap braking speed
// (straight ahead: gap 0.525, c² + 0.4c − 2.1 = 0, c = 1.2718).
TEST(SafetyVelocity, WallAheadWithLimitIsBrakedWithinReach) {
  Perception p = handRecord();
  p.velocity = Vec2(1.0, 0.0);
  const std::vector<ObstacleReading> hits = wallAhead(0.8, p.rays, p.vision_radius);
  p.obstacles = {hits.data(), hits.size()};
  ASSERT_LE(p.velocity.norm(), sightSpeed(p, SafetySettings{}));
  SafetyScratch k;
  const SafetyOutcome o = safeVelocity(p, Vec2(1.2, 0.0), SafetySettings{}, k);
  EXPECT_TRUE(o.changed);
  EXPECT_FALSE(o.infeasible);
  EXPECT_LE((o.velocity - p.velocity).norm(), 0.2 + 1e-9);
  EXPECT_LE(o.velocity.norm(), p.max_speed + 1e-12);
  EXPECT_LE(o.velocity.x(), quadraticRoot(0.525, 0.1, 2.0) + 1e-9);
  for (const auto& h : hits)
    EXPECT_LE(o.velocity.dot(h.offset / h.distance), quadraticRoot(h.distance - 0.275, 0.1, 2.0) + 1e-9) << h.ray;
  EXPECT_TRUE(permittedByAll(k.lines, o.velocity));
}

// Already at 1.25 m/s (within the sight speed) with the wall 0.45 m ahead: the whole gap 0.175 m
// allows 0.66 m/s, and one step of braking reaches 1.05 m/s at best — infeasible. The least violating
// reachable velocity is full braking, (1.05, 0): every reachable v has v_x ≥ 1.05, so the straight-
// ahead hit's violation is at least 1.05 − c_0 there, and every other hit (farther, so a larger c_k,
// and at an angle, so v·u_k = 1.05·cos θ_k) is violated less.
TEST(SafetyVelocity, FastTowardsAWallBrakesFullyWithinReach) {
  Perception p = handRecord();
  p.velocity = Vec2(1.25, 0.0);
  const std::vector<ObstacleReading> hits = wallAhead(0.45, p.rays, p.vision_radius);
  p.obstacles = {hits.data(), hits.size()};
  ASSERT_LE(p.velocity.norm(), sightSpeed(p, SafetySettings{}));
  SafetyScratch k;
  const SafetyOutcome o = safeVelocity(p, Vec2(1.25, 0.0), SafetySettings{}, k);
  EXPECT_TRUE(o.changed);
  EXPECT_TRUE(o.infeasible);
  EXPECT_LE((o.velocity - p.velocity).norm(), 0.2 + 1e-9);
  EXPECT_NEAR(o.velocity.x(), 1.05, 1e-9);
  EXPECT_NEAR(o.velocity.y(), 0.0, 1e-9);
}

// Within reach over a spread of current velocities and commands near a wall and a neighbour, whenever
// the command is changed (a permitted command comes back as it is, reachable or not: the actuator
// clamps it, and what it makes of it was permitted).
TEST(SafetyVelocity, AccelerationLimitKeepsTheResultWithinReach) {
  Perception p = handRecord();
  const std::vector<ObstacleReading> hits = wallAhead(0.7, p.rays, p.vision_radius);
  p.obstacles = {hits.data(), hits.size()};
  const double speed = sightSpeed(p, SafetySettings{});
  SafetyScratch k;
  int changed = 0;
  for (double vx : {-0.5, 0.0, 0.5, 1.0})
    for (double vy : {-0.6, 0.0, 0.6}) {
      p.velocity = Vec2(vx, vy);
      ASSERT_LE(p.velocity.norm(), speed);
      std::vector<NeighbourReading> nb = {{Vec2(0.3, 0.9), -p.velocity, std::hypot(0.3, 0.9)}};
      p.neighbours = {nb.data(), nb.size()};
      for (double angle = 0; angle < 2 * M_PI; angle += M_PI / 6) {
        const Vec2 command = 1.9 * Vec2(std::cos(angle), std::sin(angle));
        const SafetyOutcome o = safeVelocity(p, command, SafetySettings{}, k);
        if (!o.changed) {
          EXPECT_EQ(o.velocity.x(), command.x());
          EXPECT_EQ(o.velocity.y(), command.y());
          continue;
        }
        ++changed;
        EXPECT_LE((o.velocity - p.velocity).norm(), p.max_acceleration * p.dt + 1e-9) << vx << " " << vy << " " << angle;
        EXPECT_LE(o.velocity.norm(), p.max_speed + 1e-12);
      }
    }
  EXPECT_GT(changed, 0);  // not vacuous: some commands are changed (e.g. speeding up from 1.17 m/s)
}

// A robot already faster than its sight speed (at v_max = 2 m/s; sight speed ≈ 1.29 m/s with a = 2,
// dt 0.1) brakes towards it by the reach a·dt = 0.2 m/s, not past what the actuator can do: with
// nothing in view, and with a wall 0.6 m ahead.
TEST(SafetyVelocity, FasterThanSightSpeedBrakesWithinReach) {
  Perception p = handRecord();
  p.velocity = Vec2(2.0, 0.0);
  ASSERT_GT(p.velocity.norm(), sightSpeed(p, SafetySettings{}));
  SafetyScratch k;
  const SafetyOutcome o = safeVelocity(p, Vec2(2.0, 0.0), SafetySettings{}, k);
  EXPECT_LE((o.velocity - p.velocity).norm(), 0.2 + 1e-9);
  const std::vector<ObstacleReading> hits = wallAhead(0.6, p.rays, p.vision_radius);
  p.obstacles = {hits.data(), hits.size()};
  const SafetyOutcome w = safeVelocity(p, Vec2(2.0, 0.0), SafetySettings{}, k);
  EXPECT_LE((w.velocity - p.velocity).norm(), 0.2 + 1e-9);
}

// Degenerate records: a neighbour on the very same point, a ray hit at distance 0, an overlapping
// neighbour, no ray hits, a ring of 0 rays, with and without a limit and lag: never NaN, ≤ v_max.
TEST(SafetyVelocity, NeverNaN) {
  const std::vector<NeighbourReading> same = {{Vec2(0, 0), Vec2(0, 0), 0.0}};
  const std::vector<NeighbourReading> overlap = {{Vec2(0.1, 0), Vec2(-1, 0), 0.1}};
  const std::vector<ObstacleReading> touching = {{Vec2(0, 0), 0.0, 0}};
  const std::vector<ObstacleReading> none;
  for (double a : {0.0, 2.0})
    for (double lag : {0.0, 0.05})
      for (int rays : {32, 0})
        for (const auto* nb : {&same, &overlap})
          for (const auto* hits : {&touching, &none}) {
            Perception p = handRecord();
            p.max_acceleration = a;
            p.lag = lag;
            p.rays = rays;
            p.velocity = Vec2(1.0, 0.0);
            p.neighbours = {nb->data(), nb->size()};
            p.obstacles = {hits->data(), hits->size()};
            SafetyScratch k;
            const SafetyOutcome o = safeVelocity(p, Vec2(2.0, 0.0), SafetySettings{}, k);
            EXPECT_TRUE(std::isfinite(o.velocity.x()) && std::isfinite(o.velocity.y()))
                << "a " << a << " lag " << lag << " rays " << rays << " nb " << nb->size() << " hits " << hits->size();
            EXPECT_LE(o.velocity.norm(), p.max_speed + 1e-12);
            EXPECT_TRUE(std::isfinite(sightSpeed(p, SafetySettings{})));
          }
}

// ---------------------------------------------------------------------------------------------
// sightSpeed

// No acceleration limit and no lag: max_speed, exactly ("always", the header says), for the
// ring of the scenarios (32 rays) and a few vision radii and speeds.
TEST(SafetySightSpeed, MaxSpeedWithoutLimitOrLag) {
  for (double vision : {1.0, 4.0, 10.0})
    for (double vmax : {0.5, 2.0, 5.0}) {
      Perception p;
      p.vision_radius = vision;
      p.max_speed = vmax;
      EXPECT_EQ(sightSpeed(p, SafetySettings{}), vmax) << vision << " " << vmax;
    }
}

// Sparse rings (3 to 16 rays, dt 0.03, no limit): a 0.2 m face is resolved only within
// 0.2/(2π/16) = 0.509 m (16 rays) or nearer, which would leave 0.509·(1 − 2π/16) − 0.275 = 0.034 m
// of room (16 rays) or less than none (12 rays or fewer: the robot would freeze). The room is kept at
// half a radius at least, 0.125 m: one step's travel at 2 m/s (0.06 m) fits, so max_speed stays.
TEST(SafetySightSpeed, SparseRingsNeverFreezeTheRobot) {
  for (int rays : {3, 6, 8, 12, 16}) {
    Perception p;
    p.rays = rays;
    ASSERT_EQ(p.dt, 0.03);
    EXPECT_EQ(sightSpeed(p, SafetySettings{}), p.max_speed) << rays;
  }
}

// 8 rays with a limit (a = 2, dt 0.1, r 0.25): the face is resolved at 0.2/(π/4) = 0.255 m, no room
// left beyond radius and margin, so the half-radius floor 0.125 m decides: c·0.1 + c²/4 = 0.125,
// c² + 0.4c − 0.5 = 0, c = (−0.4 + √2.16)/2 = 0.53485 m/s (the oncoming robot at 4 m permits more).
TEST(SafetySightSpeed, SparseRingWithALimitByHand) {
  Perception p = handRecord();
  p.rays = 8;
  EXPECT_NEAR(sightSpeed(p, SafetySettings{}), (-0.4 + std::sqrt(2.16)) / 2, 1e-12);
}

// 6 rays are 60° apart: a corner between two could stand nearer than the robot itself, which would
// make every hit a "back off" line. The allowance is capped at half the hit distance: a hit 2 m ahead
// counts as 2·0.5 − 0.275 = 0.725 m of gap, so approaching it at up to c(0.725) is still permitted.
TEST(SafetyLines, SparseRingCornerAllowanceIsCapped) {
  Perception p = handRecord();
  p.rays = 6;
  const std::vector<ObstacleReading> hit = {{Vec2(2, 0), 2.0, 0}};
  p.obstacles = {hit.data(), hit.size()};
  std::vector<OrcaLine> lines;
  ASSERT_EQ(safetyLines(p, SafetySettings{}, lines), 1u);
  const double c = std::min(quadraticRoot(0.725, 0.1, 2.0), 0.725 / (1.5 * 0.1));  // at rest: straight braking adds nothing
  EXPECT_GT(c, 0.0);
  EXPECT_TRUE(permittedByAll(lines, Vec2(c - 1e-9, 0)));
  EXPECT_FALSE(permittedByAll(lines, Vec2(c + 1e-9, 0)));
}

// Own-size robot at the vision radius, possibly coming as fast: both braking at a, the closing speed
// 2s must stop within the gap V − 2r − margin, i.e. s·(dt + lag) + s²/(2a) ≤ half of it.
// V = 4, a = 1, dt 0.1: half gap (4 − 0.525)/2 = 1.7375; s² + 0.2s − 3.475 = 0, s = (−0.2 + √13.94)/2
// = 1.7668 m/s < v_max. The face term does not bind: with min_width 10 m it is seen at the vision
// radius, a gap of at least 4·(1 − 2π/32) − 0.275 = 2.94 m > 1.7375 m even counted a ray spacing nearer.
TEST(SafetySightSpeed, OncomingRobotAtTheVisionRadiusByHand) {
  Perception p = handRecord();
  p.max_acceleration = 1.0;
  SafetySettings s;
  s.min_width = 10.0;
  EXPECT_NEAR(sightSpeed(p, s), (-0.2 + std::sqrt(13.94)) / 2, 1e-12);
  EXPECT_NEAR(sightSpeed(p, s), 1.766815, 1e-6);
}

// The face term is no more than stopping within the whole gap where the ring first resolves a face
// 0.2 m wide: seen = 0.2/(2π/32) = 1.0186 m, gap 1.0186 − 0.275 = 0.7436 m, a = 2: c = 1.55.
TEST(SafetySightSpeed, FaceTermAtMostTheWholeGapWhereFirstSeen) {
  Perception p = handRecord();
  const double seen = 0.2 / (2 * M_PI / 32);
  EXPECT_LE(sightSpeed(p, SafetySettings{}), quadraticRoot(seen - 0.275, 0.1, 2.0) + 1e-12);
  EXPECT_GT(sightSpeed(p, SafetySettings{}), 0.0);
}

TEST(SafetySightSpeed, LimitNeverRaisesItAboveMaxSpeed) {
  for (double a : {0.0, 0.5, 1.0, 2.0, 5.0, 50.0})
    for (double lag : {0.0, 0.05, 0.2}) {
      Perception p;
      p.max_acceleration = a;
      p.lag = lag;
      const double v = sightSpeed(p, SafetySettings{});
      EXPECT_LE(v, p.max_speed) << a << " " << lag;
      EXPECT_GE(v, 0.0) << a << " " << lag;
    }
}

// Seeing farther, or braking harder, never makes the robot slower; a = 0 (stops at once) is the
// fastest of all, and more lag never makes it faster.
TEST(SafetySightSpeed, MonotoneInVisionAccelerationAndLag) {
  for (double a : {0.5, 2.0}) {
    double previous = -1.0;
    for (double vision = 0.25; vision <= 10.0; vision += 0.25) {
      Perception p = handRecord();
      p.max_acceleration = a;
      p.vision_radius = vision;
      const double v = sightSpeed(p, SafetySettings{});
      EXPECT_GE(v, previous - 1e-12) << "a " << a << " vision " << vision;
      previous = v;
    }
  }
  for (double lag : {0.0, 0.1}) {
    Perception p = handRecord();
    p.lag = lag;
    p.max_acceleration = 0.0;
    const double unlimited = sightSpeed(p, SafetySettings{});
    double previous = -1.0;
    for (double a = 0.1; a <= 20.0; a *= 1.25) {
      p.max_acceleration = a;
      const double v = sightSpeed(p, SafetySettings{});
      EXPECT_GE(v, previous - 1e-12) << "lag " << lag << " a " << a;
      EXPECT_LE(v, unlimited + 1e-12) << "lag " << lag << " a " << a;
      previous = v;
    }
  }
  double previous = 1e300;
  for (double lag = 0.0; lag <= 0.5; lag += 0.05) {
    Perception p = handRecord();
    p.lag = lag;
    const double v = sightSpeed(p, SafetySettings{});
    EXPECT_LE(v, previous + 1e-12) << "lag " << lag;
    previous = v;
  }
}

// ---------------------------------------------------------------------------------------------
// permittedSpeedsAlong

// No lines: every speed along the heading within v_max, forwards or backwards; standing still in it.
TEST(SafetySpeedsAlong, NoLinesGiveTheWholeSpeedRange) {
  const SpeedRange r = permittedSpeedsAlong({}, Vec2(0.6, 0.8), 2.0);
  EXPECT_EQ(r.lo, -2.0);
  EXPECT_EQ(r.hi, 2.0);
}

// Hand cases on the heading h, v = t·h:
//  v_x ≤ 0.5 along h = (1, 0): t ≤ 0.5 → [−2, 0.5];
//  v_x ≤ 0.5 along h = (cos 60°, sin 60°): t/2 ≤ 0.5 → [−2, 1];
//  v_x ≤ −0.3 (back off) along (1, 0): [−2, −0.3], standing still not in it;
//  −v_x ≤ 0.2 and v_x ≤ 0.5 along (1, 0): [−0.2, 0.5];
//  v_x ≤ −0.5 and −v_x ≤ −0.5 (i.e. v_x ≥ 0.5): empty.
TEST(SafetySpeedsAlong, LinesAcrossTheHeadingByHand) {
  const double h60 = std::sqrt(3.0) / 2;
  SpeedRange r = permittedSpeedsAlong({approachAtMost(Vec2(1, 0), 0.5)}, Vec2(1, 0), 2.0);
  EXPECT_NEAR(r.lo, -2.0, 1e-12);
  EXPECT_NEAR(r.hi, 0.5, 1e-12);
  r = permittedSpeedsAlong({approachAtMost(Vec2(1, 0), 0.5)}, Vec2(0.5, h60), 2.0);
  EXPECT_NEAR(r.lo, -2.0, 1e-12);
  EXPECT_NEAR(r.hi, 1.0, 1e-12);
  r = permittedSpeedsAlong({approachAtMost(Vec2(1, 0), -0.3)}, Vec2(1, 0), 2.0);
  EXPECT_NEAR(r.lo, -2.0, 1e-12);
  EXPECT_NEAR(r.hi, -0.3, 1e-12);
  r = permittedSpeedsAlong({approachAtMost(Vec2(-1, 0), 0.2), approachAtMost(Vec2(1, 0), 0.5)}, Vec2(1, 0), 2.0);
  EXPECT_NEAR(r.lo, -0.2, 1e-12);
  EXPECT_NEAR(r.hi, 0.5, 1e-12);
  r = permittedSpeedsAlong({approachAtMost(Vec2(1, 0), -0.5), approachAtMost(Vec2(-1, 0), -0.5)}, Vec2(1, 0), 2.0);
  EXPECT_GT(r.lo, r.hi);
}

// A line parallel to the heading: v_y ≤ 0.1 holds for every t·(1, 0); v_y ≤ −0.1 for none.
TEST(SafetySpeedsAlong, LineParallelToTheHeading) {
  SpeedRange r = permittedSpeedsAlong({approachAtMost(Vec2(0, 1), 0.1)}, Vec2(1, 0), 2.0);
  EXPECT_EQ(r.lo, -2.0);
  EXPECT_EQ(r.hi, 2.0);
  r = permittedSpeedsAlong({approachAtMost(Vec2(0, 1), -0.1)}, Vec2(1, 0), 2.0);
  EXPECT_GT(r.lo, r.hi);
}

// Against the layer's own lines (a wall and a neighbour): every speed in the range is permitted by
// every line, and just beyond an end that is not v_max some line forbids it.
TEST(SafetySpeedsAlong, AgreesWithTheSafetyLines) {
  Perception p = handRecord();
  const std::vector<ObstacleReading> hits = wallAhead(0.7, p.rays, p.vision_radius);
  std::vector<NeighbourReading> nb = {{Vec2(-0.9, 0.6), Vec2(0, 0), std::hypot(0.9, 0.6)}};
  p.obstacles = {hits.data(), hits.size()};
  p.neighbours = {nb.data(), nb.size()};
  std::vector<OrcaLine> lines;
  safetyLines(p, SafetySettings{}, lines);
  ASSERT_FALSE(lines.empty());
  for (double angle = 0; angle < 2 * M_PI; angle += M_PI / 8) {
    const Vec2 h(std::cos(angle), std::sin(angle));
    const SpeedRange r = permittedSpeedsAlong(lines, h, p.max_speed);
    ASSERT_LE(r.lo, r.hi) << angle;
    EXPECT_LE(r.lo, 0.0) << angle;  // these lines all let the robot stand still
    EXPECT_GE(r.hi, 0.0) << angle;
    for (int i = 0; i <= 20; ++i) {
      const double t = r.lo + (r.hi - r.lo) * i / 20.0;
      const double inside = std::min(std::max(t, r.lo + kEps), r.hi - kEps);
      EXPECT_TRUE(permittedByAll(lines, inside * h)) << angle << " " << t;
    }
    if (r.hi < p.max_speed) {
      EXPECT_FALSE(permittedByAll(lines, (r.hi + kEps) * h)) << angle;
    }
    if (r.lo > -p.max_speed) {
      EXPECT_FALSE(permittedByAll(lines, (r.lo - kEps) * h)) << angle;
    }
  }
}
