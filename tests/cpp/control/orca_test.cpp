// ORCA: one half-plane and the linear programs against hand-computed numbers, and the
// no-collision-within-τ guarantee of an obstacle line checked by geometry.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "swarmnav/control/orca.hpp"

using namespace swarmnav;

namespace {
const double kPi = 3.14159265358979323846;
bool permitted(const OrcaLine& l, const Vec2& v) { return cross(l.direction, l.point - v) <= 1e-12; }
}  // namespace

// Neighbour 2 m ahead, combined radius 1, τ = 2: the cone's legs make 30° with the offset
// (asin(1/2)); v_rel = (1.5, 0.2) lies inside, left of the axis, so the left leg is nearest.
TEST(OrcaHalfPlane, LegProjectionByHand) {
  const Vec2 v(1.0, 0.0);
  const OrcaLine l = orcaDiscLine(Vec2(2, 0), Vec2(1.5, 0.2), v, 1.0, 2.0, 0.03, 0.5);
  const double c = std::cos(kPi / 6), s = std::sin(kPi / 6);
  EXPECT_NEAR(l.direction.x(), c, 1e-12);
  EXPECT_NEAR(l.direction.y(), s, 1e-12);
  // u: from v_rel straight out to the leg, |u| = |cross(leg, v_rel)| = 1.5·sin30° − 0.2·cos30°.
  const double dist = 1.5 * s - 0.2 * c;
  const Vec2 u = dist * Vec2(-s, c);
  EXPECT_NEAR(l.point.x(), v.x() + 0.5 * u.x(), 1e-12);
  EXPECT_NEAR(l.point.y(), v.y() + 0.5 * u.y(), 1e-12);
  EXPECT_FALSE(permitted(l, v));  // the current velocity leads into the neighbour
  EXPECT_TRUE(permitted(l, v + u));
}

// v_rel = (0.2, 0) is short of the cut-off disc (centre (1, 0), radius 0.5): u = (0.3, 0) points
// to its nearest boundary point, the line is vertical and the current velocity stays permitted.
TEST(OrcaHalfPlane, CutoffCircleByHand) {
  const Vec2 v(0.2, 0.0);
  const OrcaLine l = orcaDiscLine(Vec2(2, 0), Vec2(0.2, 0), v, 1.0, 2.0, 0.03, 0.5);
  EXPECT_NEAR(l.direction.x(), 0.0, 1e-12);
  EXPECT_NEAR(l.direction.y(), 1.0, 1e-12);
  EXPECT_NEAR(l.point.x(), 0.2 + 0.5 * 0.3, 1e-12);
  EXPECT_NEAR(l.point.y(), 0.0, 1e-12);
  EXPECT_TRUE(permitted(l, v));
  EXPECT_FALSE(permitted(l, Vec2(0.4, 0.0)));
}

// x ≤ 1 and y ≤ 0.5 with optimum (1.5, 1.5) and speed 2: the corner (1, 0.5).
TEST(OrcaLinearProgram, CornerSolutionByHand) {
  std::vector<OrcaLine> lines = {{Vec2(1, 0), Vec2(0, 1)}, {Vec2(0, 0.5), Vec2(-1, 0)}};
  Vec2 result;
  EXPECT_EQ(orcaLinearProgram2(lines, 2.0, Vec2(1.5, 1.5), false, result), 2u);
  EXPECT_NEAR(result.x(), 1.0, 1e-12);
  EXPECT_NEAR(result.y(), 0.5, 1e-12);
}

// With no active line the optimum is returned, clamped to the speed circle.
TEST(OrcaLinearProgram, OptimumClampedToSpeed) {
  std::vector<OrcaLine> lines = {{Vec2(5, 0), Vec2(0, 1)}};
  Vec2 result;
  EXPECT_EQ(orcaLinearProgram2(lines, 2.0, Vec2(3, 4), false, result), 1u);
  EXPECT_NEAR(result.x(), 1.2, 1e-12);
  EXPECT_NEAR(result.y(), 1.6, 1e-12);
}

// x ≥ 1 and x ≤ −1 cannot both hold: LP2 fails at the second line, and the 3-D fallback gives the
// velocity that violates both least — on x = 0, each violated by exactly 1, within the speed circle.
TEST(OrcaLinearProgram, InfeasibleFallsBackToLeastViolation) {
  std::vector<OrcaLine> lines = {{Vec2(1, 0), Vec2(0, -1)}, {Vec2(-1, 0), Vec2(0, 1)}};
  Vec2 result;
  const std::size_t fail = orcaLinearProgram2(lines, 2.0, Vec2(0.5, 0.0), false, result);
  EXPECT_EQ(fail, 1u);
  std::vector<OrcaLine> scratch;
  orcaLinearProgram3(lines, 0, fail, 2.0, result, scratch);
  EXPECT_NEAR(result.x(), 0.0, 1e-12);
  EXPECT_LE(result.norm(), 2.0 + 1e-12);
  EXPECT_NEAR(cross(lines[0].direction, lines[0].point - result), 1.0, 1e-12);
  EXPECT_NEAR(cross(lines[1].direction, lines[1].point - result), 1.0, 1e-12);
}

// A static ray hit 1 m ahead of a robot going 2 m/s: the velocity ORCA permits does not bring the
// robot's disc (r + margin) onto the point within τ_obst (checked on the straight path).
TEST(OrcaVelocity, RayHitIsNotReachedWithinTheHorizon) {
  std::vector<ObstacleReading> hits = {{Vec2(1.0, 0.0), 1.0, 0}, {Vec2(0.98, 0.2), std::hypot(0.98, 0.2), 1}};
  Perception p;
  p.velocity = Vec2(2.0, 0.0);
  p.target = Vec2(10.0, 0.0);
  p.obstacles = {hits.data(), hits.size()};
  OrcaParams params;
  std::vector<OrcaLine> lines, scratch;
  const OrcaOutcome o = orcaVelocity(p, Vec2(2.0, 0.0), params, lines, scratch);
  EXPECT_TRUE(o.changed);
  EXPECT_FALSE(o.infeasible);
  EXPECT_LE(o.velocity.norm(), 2.0 + 1e-12);
  const double reach = p.radius * (1.0 + params.safety_margin);
  for (const auto& h : hits)
    for (double t = 0.0; t <= params.obstacle_time_horizon; t += 0.001)
      EXPECT_GE((h.offset - o.velocity * t).norm(), reach - 1e-9) << "t = " << t;
}

// Two robots head-on, each taking half: the new velocity leaves the collision cone of τ = 2 s
// (the relative motion with the other's velocity mirrored stays clear of 2r + margin).
TEST(OrcaVelocity, HeadOnPairSplitsTheCorrection) {
  std::vector<NeighbourReading> nb = {{Vec2(3.0, 0.01), Vec2(-2.0, 0.0), std::hypot(3.0, 0.01)}};
  Perception p;
  p.velocity = Vec2(1.0, 0.0);
  p.target = Vec2(10.0, 0.0);
  p.neighbours = {nb.data(), nb.size()};
  OrcaParams params;
  std::vector<OrcaLine> lines, scratch;
  const OrcaOutcome o = orcaVelocity(p, Vec2(2.0, 0.0), params, lines, scratch);
  ASSERT_EQ(o.robot_lines, 1);
  // The other robot, doing the mirror image (its v = −ours), gives relative velocity −2·v_new.
  const Vec2 rel = 2.0 * o.velocity;
  const double reach = p.radius * (2.0 + params.safety_margin);
  for (double t = 0.0; t <= params.time_horizon; t += 0.001)
    EXPECT_GE((nb[0].offset - rel * t).norm(), reach - 1e-6) << "t = " << t;
}

TEST(OrcaPreferredVelocity, MaxSpeedThenLandsOnTarget) {
  const Vec2 far = orcaPreferredVelocity(Vec2(0, 0), Vec2(3, 4), 2.0, 0.03);
  EXPECT_NEAR(far.x(), 1.2, 1e-12);
  EXPECT_NEAR(far.y(), 1.6, 1e-12);
  const Vec2 last = orcaPreferredVelocity(Vec2(0, 0), Vec2(0.03, 0.0), 2.0, 0.03);
  EXPECT_NEAR(last.x(), 1.0, 1e-12);  // 0.03 m in one 0.03 s step
}

// v·n ≤ c as a line: permitted exactly when the approach speed along n is at most c.
TEST(OrcaHalfPlane, StepLineBoundsTheApproachSpeed) {
  const OrcaLine l = orcaStepLine(Vec2(0.6, 0.8), 0.5);
  EXPECT_TRUE(permitted(l, Vec2(0.3, 0.4)));    // approach 0.5
  EXPECT_FALSE(permitted(l, Vec2(0.31, 0.4)));  // 0.506
  EXPECT_TRUE(permitted(l, Vec2(-2.0, 1.5)));   // approach 0
}

// A neighbour 0.02 m from contact coming straight at us: whatever ORCA wants, in this step we
// close at most half the gap (0.01 m, i.e. 1/3 m/s at dt = 0.03 s).
TEST(OrcaVelocity, CloseNeighbourNeverOverlapsInOneStep) {
  std::vector<NeighbourReading> nb = {{Vec2(0.52, 0.0), Vec2(-4.0, 0.0), 0.52}};
  Perception p;
  p.velocity = Vec2(2.0, 0.0);
  p.target = Vec2(10.0, 0.0);
  p.neighbours = {nb.data(), nb.size()};
  OrcaParams params;
  params.max_neighbours = 0;  // even when ORCA itself would ignore it
  std::vector<OrcaLine> lines, scratch;
  const OrcaOutcome o = orcaVelocity(p, Vec2(2.0, 0.0), params, lines, scratch);
  EXPECT_LE(o.velocity.x() * p.dt, 0.01 + 1e-12);
}
