// The robot's own map and the way over it: expected values from the cell geometry by hand.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>

#include "support/rng.hpp"
#include "swarmnav/control/make_way.hpp"
#include "swarmnav/control/sensed_map.hpp"

namespace swarmnav {
namespace {

double pathLength(const std::vector<Vec2>& path) {
  double l = 0;
  for (std::size_t k = 1; k < path.size(); ++k) l += (path[k] - path[k - 1]).norm();
  return l;
}

TEST(SensedMap, AHitClosesItsCellAndTheEightAround) {
  SensedMap m(0.5);
  EXPECT_TRUE(m.addHit(Vec2(1.1, 1.1)));   // cell (2, 2)
  EXPECT_FALSE(m.addHit(Vec2(1.2, 1.4)));  // same cell: nothing new
  EXPECT_EQ(m.wallCells(), 1);
  EXPECT_EQ(m.level(Vec2(1.25, 1.25)), SensedMap::kWall);
  EXPECT_EQ(m.level(Vec2(0.75, 1.75)), SensedMap::kClosed);  // cell (1, 3): a diagonal neighbour
  EXPECT_EQ(m.level(Vec2(2.25, 1.25)), SensedMap::kNear);    // two cells off
  EXPECT_EQ(m.level(Vec2(2.75, 1.25)), 0);                   // three cells off: untouched
}

// A cell of a power of two is found by a product, which is then the quotient bit for bit; any
// other cell keeps the division. A hit one ulp below a cell border stays in the cell below it.
TEST(SensedMap, APowerOfTwoCellIsFoundByAProductEqualToTheQuotient) {
  test_support::Rng rng{5};
  auto next = [&] { return rng.uniform(0.0, 1.0); };
  for (int e = -5; e <= 4; ++e) {
    const double cell = std::ldexp(1.0, e), inverse = SensedMap::exactInverse(cell);
    ASSERT_EQ(inverse, 1.0 / cell) << cell;
    for (int k = 0; k < 3000; ++k) {
      double v = (next() - 0.5) * 2e4;
      if (k % 3 == 1) v = std::floor(v / cell) * cell;   // on a border
      if (k % 3 == 2) v = std::nextafter(std::floor(v / cell) * cell, -1e300);  // just below one
      ASSERT_EQ(v * inverse, v / cell) << "cell " << cell << " v " << v;
    }
  }
  for (const double cell : {0.05, 0.3, 0.7, 1.5, 3.0, 10.0}) EXPECT_EQ(SensedMap::exactInverse(cell), 0.0) << cell;
  for (const double cell : {0.25, 0.3}) {
    SensedMap m(cell);
    const double border = 2 * cell, below = std::nextafter(border, 0.0);
    ASSERT_TRUE(m.addHit(Vec2(below, 0.5 * cell)));
    EXPECT_EQ(m.level(Vec2(1.5 * cell, 0.5 * cell)), SensedMap::kWall) << cell;    // cell 1
    EXPECT_EQ(m.level(Vec2(border, 0.5 * cell)), SensedMap::kClosed) << cell;      // cell 2
    EXPECT_TRUE(m.addHit(Vec2(border, 0.5 * cell))) << cell;                      // a cell of its own
  }
}

// Every cell's level is the highest any wall gives it: 3 on the wall, 2 next to it (the eight
// around), 1 two off (Chebyshev distance), 0 beyond; worked out here cell by cell from the wall
// cells, for hits scattered over many tiles (both signs, tile edges and corners) and in clumps.
TEST(SensedMap, EveryCellHasTheHighestLevelAnyWallGivesIt) {
  test_support::Rng rng{17};
  auto next = [&] { return rng.uniform(0.0, 1.0); };
  for (int trial = 0; trial < 60; ++trial) {
    SensedMap m(0.5);
    std::set<std::pair<int, int>> walls;
    const double spread = trial % 3 == 0 ? 2.0 : (trial % 3 == 1 ? 8.0 : 30.0);  // metres
    const int hits = 1 + trial * 3;
    for (int k = 0; k < hits; ++k) {
      const Vec2 at((next() - 0.5) * spread, (next() - 0.5) * spread);
      m.addHit(at);
      walls.insert({static_cast<int>(std::floor(at.x() / 0.5)), static_cast<int>(std::floor(at.y() / 0.5))});
    }
    ASSERT_EQ(m.wallCells(), static_cast<int>(walls.size()));
    const int reach = static_cast<int>(spread / 0.5) + 4;
    for (int y = -reach; y <= reach; ++y)
      for (int x = -reach; x <= reach; ++x) {
        int want = 0;
        for (const auto& [wx, wy] : walls) {
          const int ring = std::max(std::abs(x - wx), std::abs(y - wy));
          want = std::max(want, ring == 0 ? 3 : ring == 1 ? 2 : ring == 2 ? 1 : 0);
        }
        ASSERT_EQ(m.level(Vec2((x + 0.5) * 0.5, (y + 0.5) * 0.5)), want) << "trial " << trial << " cell " << x << ", " << y;
      }
  }
}

TEST(SensedMap, AHitIsNewExactlyWhenItsCellWasNoWallBefore) {
  // Against a plain set of wall cells: hits that come back to recent cells, hits that cycle over
  // more cells than the map keeps at hand, the cell just below the origin (-1, -1), and cells
  // 20 km away from the first one (beyond the recent cells' 16-bit offsets).
  SensedMap m(0.5);
  std::set<std::pair<int, int>> walls;
  test_support::Rng rng{12345};
  auto next = [&] { return rng.next() >> 33; };
  for (int k = 0; k < 4000; ++k) {
    const std::uint64_t u = next();
    Vec2 p;
    if (k % 97 == 0) p = Vec2(-0.2, -0.3);                                    // cell (-1, -1)
    else if (k % 31 == 0) p = Vec2(2e4 + 0.5 * (u % 7), -2e4 + 0.5 * (u % 5));  // 40,000 cells off
    else p = Vec2(0.5 * static_cast<double>(u % 9) - 2.0 + 0.1, 0.5 * static_cast<double>((u >> 8) % 5) + 0.1);
    const std::pair<int, int> cell(static_cast<int>(std::floor(p.x() / 0.5)), static_cast<int>(std::floor(p.y() / 0.5)));
    ASSERT_EQ(m.addHit(p), walls.insert(cell).second) << "hit " << k << " at (" << p.x() << ", " << p.y() << ")";
    ASSERT_EQ(m.level(p), SensedMap::kWall);
  }
  EXPECT_EQ(m.wallCells(), static_cast<int>(walls.size()));
  // Every cell's level is the highest its walls give it: 3 on a wall, 2 next to one, 1 two cells
  // off (the window spans tile borders at x = -8, 0 and y = 0, 8).
  for (int y = -5; y <= 9; ++y)
    for (int x = -10; x <= 7; ++x) {
      int want = 0;
      for (const auto& [wx, wy] : walls) {
        const int ring = std::max(std::abs(x - wx), std::abs(y - wy));
        want = std::max(want, ring == 0 ? 3 : ring == 1 ? 2 : ring == 2 ? 1 : 0);
      }
      ASSERT_EQ(m.level(Vec2((x + 0.5) * 0.5, (y + 0.5) * 0.5)), want) << "cell (" << x << ", " << y << ")";
    }
  // A cell never hit is no wall, even where a recent cell's offset would read 0 (the first cell).
  SensedMap fresh(0.5);
  EXPECT_TRUE(fresh.addHit(Vec2(3.1, 3.1)));
  EXPECT_TRUE(fresh.addHit(Vec2(-0.1, -0.1)));
  EXPECT_FALSE(fresh.addHit(Vec2(3.2, 3.2)));
  // Nor the cell 32,768 cells below and left of the first (the offsets an empty entry holds).
  const Vec2 far((6 - 32768) * 0.5 + 0.1, (6 - 32768) * 0.5 + 0.1);
  EXPECT_TRUE(fresh.addHit(far));
  EXPECT_FALSE(fresh.addHit(far));
  EXPECT_EQ(fresh.wallCells(), 3);
}

TEST(SensedMap, StraightSegmentsAreOpenUntilTheyCrossAClosedCell) {
  SensedMap m(0.5);
  for (double y = -2; y <= 2; y += 0.25) m.addHit(Vec2(5.1, y));  // a wall at x = 5.1
  EXPECT_FALSE(m.segmentOpen(Vec2(0, 0), Vec2(10, 0)));
  EXPECT_TRUE(m.segmentOpen(Vec2(0, 4), Vec2(10, 4)));  // cell row 8; the closed ring ends at row 5
  // Standing next to the wall (cell 9, inside its closed ring) the robot may still leave it.
  EXPECT_EQ(m.level(Vec2(4.6, 0)), SensedMap::kClosed);
  EXPECT_TRUE(m.segmentOpen(Vec2(4.6, 0), Vec2(0, 0)));
  EXPECT_FALSE(m.segmentOpen(Vec2(4.6, 0), Vec2(10, 0)));
}

TEST(SensedMap, TheWayGoesRoundAKnownWallAndIsNoLongerThanTheShortestDetour) {
  SensedMap m(0.5);
  for (double y = -3; y <= 3; y += 0.2) m.addHit(Vec2(5.05, y));  // cells x = 10, y = -6..6
  std::vector<Vec2> path;
  ASSERT_TRUE(m.plan(Vec2(0.25, 0.25), Vec2(10.25, 0.25), 1.0, 5.0, path));
  // Wall cells are rows −6..6 of column 10; the closed ring adds rows ±7, so cell centres on the
  // way keep to |y| ≥ 4.25 or the columns beyond: round that corner, 2·√(5² + 4²) ≈ 12.8 m.
  const double detour = 2 * std::hypot(5.0, 4.0);
  EXPECT_GE(pathLength(path), detour - 1.0);
  EXPECT_LE(pathLength(path), detour * 1.08 + 1.5);  // octile steps: at most 8 % longer, plus a cell each end
  for (const Vec2& p : path) EXPECT_LT(m.level(p), SensedMap::kClosed);
}

TEST(SensedMap, AFarGoalIsPlannedAlongTheWayNotOverTheWholeBox) {
  // A wall across the start, the goal 1 km off and 30 m aside: the box is ~2,040 × ~100 cells.
  // Ways of equal cost tie exactly, so the search follows the way (~2,000 cells) instead of
  // expanding the band of equal-cost cells between the straight and the diagonal way (~120,000).
  SensedMap m(0.5);
  for (double y = -3; y <= 3; y += 0.2) m.addHit(Vec2(5.05, y));
  std::vector<Vec2> path;
  long expanded = 0;
  const Vec2 from(0.25, 0.25), goal(1000.25, 30.25);
  ASSERT_TRUE(m.plan(from, goal, 2.0, 10.0, path, &expanded));
  // No shorter than the straight line less the goal disc's reach (0.6 × 2 m), no longer than the
  // octile way round the wall's end (≤ 8.24 % over straight) plus the detour of the first test.
  const double straight = (goal - from).norm();
  EXPECT_GE(pathLength(path), straight - 1.2 - 1e-9);
  EXPECT_LE(pathLength(path), 1.0824 * straight + 2 * std::hypot(5.0, 4.0));
  EXPECT_LT(expanded, 10 * 2000);
  for (std::size_t k = 1; k + 1 < path.size(); ++k) EXPECT_LT(m.level(path[k]), SensedMap::kClosed);
}

TEST(SensedMap, APlanDependsOnTheMapAloneNotOnThePlansBefore) {
  // The search scratch is kept between plans (per thread): a plan after other plans on other maps
  // gives the same way as the same plan done first.
  SensedMap a(0.5), b(0.5);
  for (double y = -3; y <= 3; y += 0.2) a.addHit(Vec2(5.05, y));
  for (double x = -4; x <= 4; x += 0.2) b.addHit(Vec2(x, 3.05));
  std::vector<Vec2> first, other, again;
  ASSERT_TRUE(a.plan(Vec2(0.25, 0.25), Vec2(10.25, 0.25), 1.0, 5.0, first));
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(b.plan(Vec2(0.25, 0.25), Vec2(0.25, 8.25), 1.0, 5.0, other));
  ASSERT_TRUE(a.plan(Vec2(0.25, 0.25), Vec2(10.25, 0.25), 1.0, 5.0, again));
  ASSERT_EQ(first.size(), again.size());
  for (std::size_t k = 0; k < first.size(); ++k) EXPECT_EQ(first[k], again[k]);
}

TEST(SensedMap, AGoalInsideAClosedRingHasNoWay) {
  SensedMap m(0.5);
  for (int k = 0; k < 360; ++k) {
    const double a = k * M_PI / 180;
    m.addHit(Vec2(10 + 3 * std::cos(a), 3 * std::sin(a)));
  }
  std::vector<Vec2> path;
  EXPECT_FALSE(m.plan(Vec2(0, 0), Vec2(10, 0), 1.0, 5.0, path));
  EXPECT_TRUE(path.empty());
}

Perception at(const Vec2& q, const Vec2& target, const std::vector<NeighbourReading>& nbs) {
  Perception p;
  p.position = q;
  p.target = target;
  p.goal_radius = 2.0;
  p.neighbours = Span<NeighbourReading>{nbs.data(), nbs.size()};
  return p;
}

TEST(MakeWay, AnArrivedRobotInTheLaneOfOneComingStepsAsideAwayFromTheLine) {
  // Target at the origin, goal radius 2; a robot coming from (8, 0); this one at (1.5, 0.5),
  // 0.5 m off that robot's line and 6.5 m along it (its lane runs to 1 m inside the rim: 7 m).
  std::vector<NeighbourReading> nbs(1);
  nbs[0].offset = Vec2(6.5, -0.5);
  nbs[0].distance = nbs[0].offset.norm();
  const Vec2 aside = laneYield(at(Vec2(1.5, 0.5), Vec2(0, 0), nbs), 2.5);
  EXPECT_NEAR(aside.x(), 0.0, 1e-12);
  EXPECT_NEAR(aside.y(), 1.0 - 0.5 / 2.5, 1e-12);  // straight up, 1 − 0.5/2.5 strong
  // A neighbour inside the goal disc (arrived, as far as this robot can tell): no yielding.
  nbs[0].offset = Vec2(0.3, -1.0);  // at (1.8, −0.5), 1.87 m from the target
  EXPECT_EQ(laneYield(at(Vec2(1.5, 0.5), Vec2(0, 0), nbs), 2.5), Vec2::Zero());
}

TEST(MakeWay, KeepRightBendsTheHeadingOnlyForAnOncomingRobotAhead) {
  std::vector<NeighbourReading> nbs(1);
  nbs[0].offset = Vec2(3, 0.2);
  nbs[0].relative_velocity = Vec2(-1, 0);  // own velocity zero: it comes at 1 m/s
  Perception p = at(Vec2(0, 0), Vec2(20, 0), nbs);
  const Vec2 h = keepRight(p, Vec2(1, 0), 0.5, 2.5);
  EXPECT_NEAR(std::atan2(h.y(), h.x()), -std::atan(0.5), 1e-12);  // right of +x is −y
  nbs[0].relative_velocity = Vec2(1, 0);  // it goes the same way: keep the heading
  EXPECT_EQ(keepRight(at(Vec2(0, 0), Vec2(20, 0), nbs), Vec2(1, 0), 0.5, 2.5), Vec2(1, 0));
}

TEST(MakeWay, NobodyComingCountsOnlyRobotsFartherOutThatMoveIn) {
  // Target at the origin, goal radius 2; this robot at (1, 0), 1 m from the target, standing.
  std::vector<NeighbourReading> nbs(1);
  nbs[0].offset = Vec2(4, 0);  // at (5, 0): 5 m out, 4 m farther than this robot, outside the disc
  nbs[0].distance = 4.0;
  nbs[0].relative_velocity = Vec2(-0.5, 0);  // moving in at 0.5 m/s (> 0.1): coming
  EXPECT_FALSE(nobodyComing(at(Vec2(1, 0), Vec2(0, 0), nbs)));
  nbs[0].relative_velocity = Vec2(-0.05, 0);  // 0.05 m/s towards the target: standing, not coming
  EXPECT_TRUE(nobodyComing(at(Vec2(1, 0), Vec2(0, 0), nbs)));
  nbs[0].relative_velocity = Vec2(0, 0.5);  // across the way to the target, not towards it
  EXPECT_TRUE(nobodyComing(at(Vec2(1, 0), Vec2(0, 0), nbs)));
  nbs[0].relative_velocity = Vec2(-0.5, 0);
  nbs[0].offset = Vec2(0.4, 0);  // at (1.4, 0): only 0.4 m farther out (and inside the disc)
  EXPECT_TRUE(nobodyComing(at(Vec2(1, 0), Vec2(0, 0), nbs)));
  nbs[0].offset = Vec2(1.4, 0);  // at (2.4, 0): 1.4 m farther, outside the disc, moving in
  EXPECT_FALSE(nobodyComing(at(Vec2(1, 0), Vec2(0, 0), nbs)));
}

}  // namespace
}  // namespace swarmnav
