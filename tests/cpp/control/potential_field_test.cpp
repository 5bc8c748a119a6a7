// Fair potential field and the ray-ring grouping it shares: formulas worked by hand.
#include <gtest/gtest.h>

#include <vector>

#include "swarmnav/control/potential_field.hpp"
#include "swarmnav/control/ray_obstacles.hpp"

using namespace swarmnav;

// η = 0.5, ρ0 = 1, ρ = 0.5: 0.5·(2 − 1)/0.25 = 2; nothing at or beyond ρ0; floored at min_gap.
TEST(PotentialField, KhatibRepulsionByHand) {
  EXPECT_NEAR(khatibRepulsion(0.5, 0.5, 1.0, 0.02), 2.0, 1e-12);
  EXPECT_EQ(khatibRepulsion(1.0, 0.5, 1.0, 0.02), 0.0);
  EXPECT_NEAR(khatibRepulsion(0.0, 0.5, 1.0, 0.1), 0.5 * (10.0 - 1.0) / 0.01, 1e-9);
}

// 3 m from the target with a stop radius of 1: (1 − 1/3)·(3, 0) = (2, 0); none within 1 m.
TEST(PotentialField, AttractionStopsInsideTheGoal) {
  PotentialFieldParams p;
  const Vec2 a = fieldAttraction(Vec2(0, 0), Vec2(3, 0), 1.0, p);
  EXPECT_NEAR(a.x(), 2.0, 1e-12);
  EXPECT_NEAR(a.y(), 0.0, 1e-12);
  EXPECT_EQ(fieldAttraction(Vec2(0, 0), Vec2(0.9, 0), 1.0, p), Vec2(0, 0));
}

// A neighbour 1 m away (gap 0.5, η_r = 0.3, ρ0r = 0.8): 0.3·(2 − 1.25)/0.25 = 0.9 away from it;
// damping −1.5·v.
TEST(PotentialField, NeighbourRepulsionAndDamping) {
  std::vector<NeighbourReading> nb = {{Vec2(0, 1), Vec2(0, 0), 1.0}};
  Perception pc;
  pc.position = Vec2(0, 0);
  pc.target = Vec2(0, 0);
  pc.velocity = Vec2(1, 0);
  pc.neighbours = {nb.data(), nb.size()};
  std::vector<ObstacleReading> walls;
  const PotentialFieldTerms t = potentialField(pc, PotentialFieldParams{}, walls);
  EXPECT_NEAR(t.robots.y(), -0.9, 1e-12);
  EXPECT_NEAR(t.damping.x(), -1.5, 1e-12);
  EXPECT_EQ(t.attraction, Vec2(0, 0));
}

// Rays 31, 0, 1, 2 see one wall (hits 0.2 m apart, < 2r = 0.5), ray 10 another: two obstacles,
// each at its nearest hit, the first run wrapping round the ring.
TEST(RayObstacles, NeighbouringHitsAreOneObstacle) {
  std::vector<ObstacleReading> hits = {{Vec2(1.0, 0.0), 1.0, 0},   {Vec2(1.0, 0.2), 1.02, 1},
                                       {Vec2(1.0, 0.4), 1.08, 2},  {Vec2(-2.0, 0.5), 2.06, 10},
                                       {Vec2(0.99, -0.2), 1.01, 31}};
  std::vector<ObstacleReading> out;
  nearestHitPerObstacle({hits.data(), hits.size()}, 32, 0.5, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].ray, 10);
  EXPECT_EQ(out[1].ray, 0);
}

// A disc of radius 0.5 moving along +x touches a hit at (1, 0.3) after 1 − √(0.25 − 0.09) = 0.6 m.
TEST(RayObstacles, PathBlockedByHand) {
  std::vector<ObstacleReading> hits = {{Vec2(1.0, 0.3), 1.044, 0}};
  EXPECT_TRUE(pathBlocked({hits.data(), hits.size()}, Vec2(1, 0), 0.61, 0.5));
  EXPECT_FALSE(pathBlocked({hits.data(), hits.size()}, Vec2(1, 0), 0.59, 0.5));
  EXPECT_FALSE(pathBlocked({hits.data(), hits.size()}, Vec2(0, 1), 5.0, 0.5));  // 1 m beside the path
}
