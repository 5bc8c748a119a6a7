// The behaviours of the paper as pure functions: target (eq. 2), group (eqs. 3–4) and obstacle
// avoidance (eq. 5: F_p, F_⊥, F_g) and the choice of the avoidance side (SPEC 4.1–4.3).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "swarmnav/control/behaviours.hpp"
#include "swarmnav/control/obstacle_behaviour.hpp"
#include "engine/world.hpp"

using namespace swarmnav;

namespace {

/// φ(n) of eq. 4, written out here for hand checks: (a+b)/2·(√(1+(n+c)²) − √(1+c²)) + (a−b)/2·n.
double phiByHand(double n, double a, double b, double c) {
  return (a + b) / 2 * (std::sqrt(1 + (n + c) * (n + c)) - std::sqrt(1 + c * c)) + (a - b) / 2 * n;
}

NeighbourReading neighbour(const Vec2& offset, const Vec2& relative_velocity = Vec2(0, 0)) {
  return {offset, relative_velocity, offset.norm()};
}

Vec2 group(const std::vector<NeighbourReading>& nb, GroupLaw law, double c1 = 0.3) {
  return groupForce({nb.data(), nb.size()}, PhiShape{3.0, 45.0, 1.807}, 4.0, c1, law);
}

RobotDef robotAt(double x, double y, const Vec2& target) {
  RobotDef r;
  r.position = Vec2(x, y);
  r.target = target;
  return r;
}

}  // namespace

// ---- Target (eq. 2): the offset to the target, its norm clamped to u_max ----

TEST(TargetForce, SaturatesAtUmax) {
  const Vec2 f = targetForce(Vec2(0, 0), Vec2(35, 0), 10.0);
  EXPECT_NEAR(f.x(), 10.0, 1e-12);
  EXPECT_NEAR(f.y(), 0.0, 1e-12);
  // 35 m along (3, 4)/5, from a non-zero start: 10·(0.6, 0.8).
  const Vec2 g = targetForce(Vec2(1, -2), Vec2(1 + 21, -2 + 28), 10.0);
  EXPECT_NEAR(g.x(), 6.0, 1e-12);
  EXPECT_NEAR(g.y(), 8.0, 1e-12);
}

TEST(TargetForce, EqualsTheOffsetInsideUmax) {
  const Vec2 f = targetForce(Vec2(0, 0), Vec2(3, 0), 10.0);
  EXPECT_NEAR(f.x(), 3.0, 1e-12);
  EXPECT_NEAR(f.y(), 0.0, 1e-12);
  const Vec2 g = targetForce(Vec2(5, 5), Vec2(3, 4), 10.0);
  EXPECT_NEAR(g.x(), -2.0, 1e-12);
  EXPECT_NEAR(g.y(), -1.0, 1e-12);
  EXPECT_EQ(targetForce(Vec2(2, 2), Vec2(2, 2), 10.0), Vec2(0, 0));
}

// ---- Group (eqs. 3–4), d_formation = 4, c1 = 0.3 ----

// At 2 m: n = −2. Signed law: −φ(−2)·n̂, i.e. away from the neighbour, magnitude φ(−2) = 16.877.
TEST(GroupForce, SignedRepelsInsideFormationDistance) {
  const Vec2 f = group({neighbour(Vec2(2, 0))}, GroupLaw::Signed);
  EXPECT_NEAR(f.x(), -16.877, 0.001);
  EXPECT_NEAR(f.y(), 0.0, 1e-12);
  EXPECT_NEAR(f.norm(), phiByHand(-2, 3, 45, 1.807), 1e-9);
  // Any direction: the force points from the neighbour to the robot.
  const Vec2 off(-1.2, 1.6);  // 2 m
  const Vec2 g = group({neighbour(off)}, GroupLaw::Signed);
  EXPECT_NEAR(g.dot(off) / (g.norm() * off.norm()), -1.0, 1e-12);
  EXPECT_NEAR(g.norm(), phiByHand(-2, 3, 45, 1.807), 1e-9);
}

TEST(GroupForce, SignedIsZeroAtFormationDistance) {
  const Vec2 f = group({neighbour(Vec2(0, 4))}, GroupLaw::Signed);
  EXPECT_EQ(f, Vec2(0, 0));
}

// At 5 m: n = 1, attraction of φ(1) = 24·(√(1+2.807²) − 2.0652479) − 21 = 0.9494 towards j.
TEST(GroupForce, SignedAttractsBeyondFormationDistance) {
  const Vec2 f = group({neighbour(Vec2(3, 4))}, GroupLaw::Signed);
  EXPECT_NEAR(f.norm(), 0.9494, 1e-4);
  EXPECT_NEAR(f.x(), 0.9494 * 0.6, 1e-4);
  EXPECT_NEAR(f.y(), 0.9494 * 0.8, 1e-4);
}

// Olfati-Saber's law: φ'(n)·n̂; at 2 m, φ'(−2) = 24·(−0.193)/1.0184542 − 21 = −25.548 (repulsive).
TEST(GroupForce, DerivativeLawUsesPhiPrime) {
  const Vec2 f = group({neighbour(Vec2(2, 0))}, GroupLaw::Derivative);
  EXPECT_NEAR(f.x(), -25.548, 0.001);
  EXPECT_NEAR(f.x(), phiDerivative(-2.0, PhiShape{3.0, 45.0, 1.807}), 1e-12);
  EXPECT_NEAR(f.y(), 0.0, 1e-12);
  const Vec2 g = group({neighbour(Vec2(0, 5))}, GroupLaw::Derivative);
  EXPECT_GT(g.y(), 0.0);  // φ'(1) > 0: attractive outside
}

// The literal reading of eq. 3: φ(n)·n̂ with φ ≥ 0, attractive even at 2 m.
TEST(GroupForce, LiteralLawAttractsAtTwoMetres) {
  const Vec2 f = group({neighbour(Vec2(2, 0))}, GroupLaw::Literal);
  EXPECT_NEAR(f.x(), 16.877, 0.001);
  EXPECT_NEAR(f.y(), 0.0, 1e-12);
}

// At exactly d_formation the position part vanishes: only c1·(p_j − p_i) remains.
TEST(GroupForce, VelocityMatchingAloneAtFormationDistance) {
  const Vec2 f = group({neighbour(Vec2(4, 0), Vec2(1, -2))}, GroupLaw::Signed, 0.3);
  EXPECT_NEAR(f.x(), 0.3, 1e-12);
  EXPECT_NEAR(f.y(), -0.6, 1e-12);
}

// Locality: the sum is over the perceived neighbours only, term by term.
TEST(GroupForce, RemovingANeighbourRemovesExactlyItsTerm) {
  const std::vector<NeighbourReading> all = {neighbour(Vec2(2, 0), Vec2(0.1, 0)), neighbour(Vec2(-1, 3), Vec2(0, -0.4)),
                                             neighbour(Vec2(0.5, -3.5), Vec2(0.3, 0.2)), neighbour(Vec2(-2.5, -2.5))};
  for (GroupLaw law : {GroupLaw::Signed, GroupLaw::Derivative, GroupLaw::Literal})
    for (std::size_t drop = 0; drop < all.size(); ++drop) {
      std::vector<NeighbourReading> rest;
      for (std::size_t k = 0; k < all.size(); ++k)
        if (k != drop) rest.push_back(all[k]);
      const Vec2 diff = group(all, law) - group(rest, law);
      const Vec2 alone = group({all[drop]}, law);
      EXPECT_NEAR((diff - alone).norm(), 0.0, 1e-12) << "law " << int(law) << " drop " << drop;
    }
  EXPECT_EQ(group({}, GroupLaw::Signed), Vec2(0, 0));
}

// ---- Obstacle (eq. 5) ----

// F_p = −φ_o(d − safe)·n̂ inside the safe distance (a = 0, b = 150, c = 0.5, safe = 1.2).
//   d = 0.25: φ_o(−0.95) = 75·(√1.2025 − √1.25) + 71.25 = 69.641
//   d = 0.5:  φ_o(−0.7)  = 75·(√1.04 − √1.25) + 52.5    = 45.133
TEST(ObstacleForce, PotentialRepelsInsideTheSafeDistance) {
  const ControllerParams c;
  const Vec2 f = potentialForce(Vec2(0.25, 0), 0.25, c);
  EXPECT_NEAR(f.x(), -69.641, 0.001);
  EXPECT_NEAR(f.y(), 0.0, 1e-12);
  const Vec2 g = potentialForce(Vec2(0.3, 0.4), 0.5, c);
  EXPECT_NEAR(g.x(), -45.133 * 0.6, 0.001);
  EXPECT_NEAR(g.y(), -45.133 * 0.8, 0.001);
  EXPECT_NEAR(g.norm(), phiByHand(-0.7, 0, 150, 0.5), 1e-9);
}

TEST(ObstacleForce, PotentialIsZeroAtAndBeyondTheSafeDistance) {
  const ControllerParams c;
  EXPECT_EQ(potentialForce(Vec2(1.2, 0), 1.2, c), Vec2(0, 0));
  EXPECT_EQ(potentialForce(Vec2(0, 2), 2.0, c), Vec2(0, 0));
  EXPECT_EQ(potentialForce(Vec2(-3, -2), std::sqrt(13.0), c), Vec2(0, 0));
}

TEST(ObstacleForce, PerpendicularIsNormalToTheObstacleDirection) {
  const ControllerParams c;
  const Vec2 target(1, 0);
  for (const Vec2& off : {Vec2(2, 0), Vec2(1.5, 1), Vec2(1, -2.5), Vec2(0.8, 0.3)}) {
    const double d = off.norm();
    for (int side : {+1, -1}) {
      const Vec2 f = perpendicularForce(off, d, side, target, false, 4.0, c);
      EXPECT_GT(f.norm(), 0.0);
      EXPECT_NEAR(f.dot(off / d), 0.0, 1e-12);
      // +1 goes to the left of the obstacle direction (keeps it on the right), −1 to the right.
      EXPECT_GT(side * cross(off, f), 0.0);
    }
  }
}

TEST(ObstacleForce, PerpendicularRampAndBlocking) {
  const ControllerParams c;  // perp_gain 6, safe 1.2
  const Vec2 target(1, 0);
  // Dead ahead at or inside the safe distance: the full gain, to the left for side +1.
  const Vec2 f = perpendicularForce(Vec2(1.0, 0), 1.0, +1, target, false, 4.0, c);
  EXPECT_NEAR(f.x(), 0.0, 1e-12);
  EXPECT_NEAR(f.y(), 6.0, 1e-12);
  // Nothing at the vision radius, nothing without a side.
  EXPECT_NEAR(perpendicularForce(Vec2(4, 0), 4.0, +1, target, false, 4.0, c).norm(), 0.0, 1e-12);
  EXPECT_EQ(perpendicularForce(Vec2(1, 0), 1.0, 0, target, false, 4.0, c), Vec2(0, 0));
  // An obstacle behind does not block the way: nothing, unless trapped (then the side steers).
  EXPECT_NEAR(perpendicularForce(Vec2(-1, 0), 1.0, +1, target, false, 4.0, c).norm(), 0.0, 1e-12);
  const Vec2 t = perpendicularForce(Vec2(-1, 0), 1.0, +1, target, true, 4.0, c);
  EXPECT_NEAR(t.norm(), 6.0, 1e-12);
  EXPECT_NEAR(t.dot(Vec2(-1, 0)), 0.0, 1e-12);
}

TEST(ObstacleForce, GyroscopicDoesNoWork) {
  const ControllerParams c;
  const Vec2 offsets[] = {Vec2(2, 0.5), Vec2(1, 1), Vec2(0.6, -0.2), Vec2(3, -2)};
  const Vec2 velocities[] = {Vec2(1, 0.3), Vec2(0.2, 1.9), Vec2(1.5, -0.5), Vec2(0.01, 0)};
  for (const Vec2& off : offsets)
    for (const Vec2& v : velocities)
      for (int side : {-1, 0, 1}) {
        const Vec2 f = gyroscopicForce(off, off.norm(), v, 0.25, side, c);
        EXPECT_NEAR(f.dot(v), 0.0, 1e-12) << off.transpose() << " / " << v.transpose();
      }
  // And it is not trivially zero when approaching.
  EXPECT_GT(gyroscopicForce(Vec2(2, 0.5), std::sqrt(4.25), Vec2(1, 0.3), 0.25, 0, c).norm(), 0.0);
}

TEST(ObstacleForce, GyroscopicOnlyWhileApproaching) {
  const ControllerParams c;
  // Moving away from the obstacle, or along it, or standing still: no force.
  EXPECT_EQ(gyroscopicForce(Vec2(2, 0), 2.0, Vec2(-1, 0.2), 0.25, 0, c), Vec2(0, 0));
  EXPECT_EQ(gyroscopicForce(Vec2(2, 0), 2.0, Vec2(0, 1), 0.25, 0, c), Vec2(0, 0));
  EXPECT_EQ(gyroscopicForce(Vec2(2, 0), 2.0, Vec2(0, 0), 0.25, 1, c), Vec2(0, 0));
  EXPECT_EQ(gyroscopicForce(Vec2(2, 0), 2.0, Vec2(-1, 0), 0.25, 1, c), Vec2(0, 0));
}

TEST(ObstacleForce, GyroscopicTurnsAwayAndGrowsAsTheDistanceShrinks) {
  const ControllerParams c;
  const Vec2 v(1, 0);
  // Obstacle ahead-left: with no side set the turn is to the right (away from it).
  const Vec2 dir = Vec2(1, 1).normalized();
  double previous = 0.0;
  for (double d : {3.0, 2.0, 1.5, 1.0, 0.6}) {
    const Vec2 f = gyroscopicForce(dir * d, d, v, 0.25, 0, c);
    EXPECT_LT(f.dot(dir), 0.0) << "d = " << d;
    EXPECT_LT(f.y(), 0.0) << "d = " << d;
    EXPECT_GT(f.norm(), previous) << "d = " << d;
    previous = f.norm();
  }
  // Mirrored: obstacle ahead-right, turn left.
  EXPECT_GT(gyroscopicForce(Vec2(1, -1), std::sqrt(2.0), v, 0.25, 0, c).y(), 0.0);
}

// SPEC 4.3: F_g turns the robot away from the obstacle, whatever side is remembered.
TEST(ObstacleForce, GyroscopicTurnsAwayWhateverTheRememberedSide) {
  const ControllerParams c;
  const Vec2 v(1, 0);
  for (int side : {-1, 0, 1}) {
    EXPECT_LT(gyroscopicForce(Vec2(1.5, 1.5), std::sqrt(4.5), v, 0.25, side, c).y(), 0.0) << "side " << side;
    EXPECT_GT(gyroscopicForce(Vec2(1.5, -1.5), std::sqrt(4.5), v, 0.25, side, c).y(), 0.0) << "side " << side;
  }
}

TEST(ObstacleForce, SumOverVirtualObstaclesAndSwitches) {
  ControllerParams c;
  // One virtual obstacle 1 m dead ahead, the robot moving at it, target straight on.
  VirtualObstacle o;
  o.mean = o.nearest = Vec2(1, 0);
  o.distance = 1.0;
  o.count = 1;
  Perception p;
  p.velocity = Vec2(1, 0);
  p.vision_radius = 4.0;
  const std::vector<VirtualObstacle> obs = {o};
  const ObstacleForces f = obstacleForce(obs, p, +1, false, Vec2(1, 0), c);
  // F_p: −φ_o(1 − 1.2)·(1, 0), φ_o(−0.2) = 75·(√1.09 − √1.25) + 15 = 9.4497
  EXPECT_NEAR(f.potential.x(), -9.4497, 1e-4);
  EXPECT_NEAR(f.potential.y(), 0.0, 1e-12);
  // F_⊥: full gain (inside the safe distance, dead ahead), to the left.
  EXPECT_NEAR(f.perpendicular.x(), 0.0, 1e-12);
  EXPECT_NEAR(f.perpendicular.y(), 6.0, 1e-12);
  EXPECT_NEAR(f.gyroscopic.dot(p.velocity), 0.0, 1e-12);
  EXPECT_GT(f.gyroscopic.norm(), 0.0);
  EXPECT_EQ(f.total(), f.potential + f.perpendicular + f.gyroscopic);
  // Two identical virtual obstacles: twice each part.
  const ObstacleForces two = obstacleForce({o, o}, p, +1, false, Vec2(1, 0), c);
  EXPECT_NEAR((two.total() - 2 * f.total()).norm(), 0.0, 1e-12);
  c.use_perpendicular = false;
  c.use_gyroscopic = false;
  const ObstacleForces off = obstacleForce(obs, p, +1, false, Vec2(1, 0), c);
  EXPECT_EQ(off.perpendicular, Vec2(0, 0));
  EXPECT_EQ(off.gyroscopic, Vec2(0, 0));
  EXPECT_EQ(off.potential, f.potential);
}

// ---- The avoidance side (SPEC 4.3) ----
// Robot at the origin, target at (20, 0), 32 rays of 4 m. A wall face at x = 2:
// with y ∈ [−2.5, 1] ray 3 (33.75°) crosses x = 2 at y = 1.34 (free) while rays −1…−4 hit and
// ray −5 (56.25°) crosses at y = −2.99 (free): the left end is 3 rays away, the right end 5.
TEST(ChooseSide, WallDeadAheadGoesRoundItsNearerEnd) {
  for (int mirror : {+1, -1}) {
    World w;
    w.addObstacle(ObstacleDef::box(Vec2(2.25, -0.75 * mirror), Vec2(0.5, 3.5), 0.0));
    w.addRobot(robotAt(0, 0, Vec2(20, 0)));
    const Perception p = w.perceptionOf(0);
    ASSERT_GT(p.obstacles.size, 0u);
    EXPECT_EQ(p.obstacles[0].ray, 0);  // the way is blocked
    EXPECT_EQ(chooseSide(p, Vec2(1, 0)), mirror) << "mirror " << mirror;
  }
}

// A cylinder off to the right of the target line (it does not block ray 0): pass on its left
// (+1); mirrored: −1.
TEST(ChooseSide, ObstacleBesideTheTargetLine) {
  for (int mirror : {+1, -1}) {
    World w;
    w.addObstacle(ObstacleDef::circle(Vec2(2, -1.0 * mirror), 0.6));
    w.addRobot(robotAt(0, 0, Vec2(20, 0)));
    const Perception p = w.perceptionOf(0);
    ASSERT_GT(p.obstacles.size, 0u);
    for (const auto& r : p.obstacles) EXPECT_NE(r.ray, 0);
    EXPECT_EQ(chooseSide(p, Vec2(1, 0)), mirror) << "mirror " << mirror;
  }
}

// A cylinder at (2, −0.5), r 0.8, blocks the target line; ray 1 passes it at 0.88 m from its
// centre (free) while rays −1…−3 hit: the free side towards the target is the left (+1).
TEST(ChooseSide, MostlyRightObstacleBlockingTheWay) {
  for (int mirror : {+1, -1}) {
    World w;
    w.addObstacle(ObstacleDef::circle(Vec2(2, -0.5 * mirror), 0.8));
    w.addRobot(robotAt(0, 0, Vec2(20, 0)));
    const Perception p = w.perceptionOf(0);
    ASSERT_GT(p.obstacles.size, 0u);
    EXPECT_EQ(p.obstacles[0].ray, 0);
    EXPECT_EQ(chooseSide(p, Vec2(1, 0)), mirror) << "mirror " << mirror;
  }
}

// directionFree: the ray nearest to the direction meets no obstacle closer than the range.
TEST(DirectionFree, TheRayTowardsTheDirectionWithinRange) {
  std::vector<ObstacleReading> hits = {{Vec2(2, 0), 2.0, 0}, {Vec2(0, -2), 2.0, 24}};
  Perception p;
  p.obstacles = {hits.data(), hits.size()};
  EXPECT_FALSE(directionFree(p, Vec2(1, 0), 3.0));
  EXPECT_FALSE(directionFree(p, Vec2(1, 0.05), 3.0));  // 2.9°: still nearest to ray 0
  EXPECT_FALSE(directionFree(p, Vec2(0, -1), 3.0));
  EXPECT_TRUE(directionFree(p, Vec2(1, 0), 1.5));  // the hit is beyond the range
  EXPECT_TRUE(directionFree(p, Vec2(-1, 0), 3.0));
  EXPECT_TRUE(directionFree(p, Vec2(0, 1), 3.0));
  EXPECT_TRUE(directionFree(p, Vec2(1, 0.25), 3.0));  // 14°: nearest to ray 1, which is free
  Perception empty;
  EXPECT_TRUE(directionFree(empty, Vec2(1, 0), 3.0));
}

TEST(ChooseSide, NoObstacleNoSide) {
  Perception p;
  EXPECT_EQ(chooseSide(p, Vec2(1, 0)), 0);
}
