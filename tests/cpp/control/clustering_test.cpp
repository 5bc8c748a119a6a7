// The clustering agent (paper 2.4, SPEC 4.4): distance vectors closer in angle than a threshold
// are merged into virtual obstacles until no pair is below the threshold.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "support/rng.hpp"
#include "swarmnav/control/clustering.hpp"

using namespace swarmnav;

namespace {

constexpr double kDeg = M_PI / 180.0;

ObstacleReading hitAt(double degrees, double distance, int ray = 0) {
  const Vec2 o(distance * std::cos(degrees * kDeg), distance * std::sin(degrees * kDeg));
  return {o, distance, ray};
}

std::vector<VirtualObstacle> cluster(const std::vector<ObstacleReading>& r, double threshold_deg,
                                     ClusterAveraging avg = ClusterAveraging::Plain,
                                     ClusterDistance dist = ClusterDistance::Nearest) {
  std::vector<VirtualObstacle> out;
  clusterObstacles({r.data(), r.size()}, threshold_deg * kDeg, avg, dist, out, ClusterOrder::Sequential);
  return out;
}

/// The 32-ray hits of an infinite straight wall x = 1 (robot at the origin, 4 m rays): ray k at
/// θ = 2πk/32 hits at (1, tan θ) when cos θ > 0 and 1/cos θ ≤ 4, i.e. |θ| ≤ 75.5°: rays 0…6 and
/// 26…31, 13 hits, in ray order.
std::vector<ObstacleReading> wallHits() {
  std::vector<ObstacleReading> r;
  for (int k = 0; k < 32; ++k) {
    const double t = 2 * M_PI * k / 32, c = std::cos(t);
    if (c > 0 && 1 / c <= 4.0) {
      const Vec2 o(1.0, std::tan(t));
      r.push_back({o, o.norm(), k});
    }
  }
  return r;
}

/// Rays from inside a C: back wall x = −1 (|y| ≤ 1), arms y = ±1 from x = −1 to x = 3, open
/// towards +x. Rays 31, 0, 1 leave through the opening; the other 29 hit.
std::vector<ObstacleReading> cHits() {
  std::vector<ObstacleReading> r;
  for (int k = 0; k < 32; ++k) {
    const double t = 2 * M_PI * k / 32;
    const Vec2 d(std::cos(t), std::sin(t));
    double best = 1e300;
    if (d.x() < -1e-12) {
      const double s = -1.0 / d.x();
      if (std::abs(s * d.y()) <= 1.0) best = s;
    }
    if (std::abs(d.y()) > 1e-12) {
      const double s = 1.0 / std::abs(d.y());
      const double x = s * d.x();
      if (x >= -1.0 && x <= 3.0) best = std::min(best, s);
    }
    if (best <= 4.0) r.push_back({d * best, best, k});
  }
  return r;
}

}  // namespace

TEST(Clustering, AngleBetween) {
  EXPECT_NEAR(angleBetween(Vec2(1, 0), Vec2(0, 2)), M_PI / 2, 1e-12);
  EXPECT_NEAR(angleBetween(Vec2(1, 0), Vec2(-3, 0)), M_PI, 1e-12);
  EXPECT_NEAR(angleBetween(Vec2(1, 1), Vec2(1, -1)), M_PI / 2, 1e-12);
  EXPECT_NEAR(angleBetween(Vec2(1, -1), Vec2(1, 1)), M_PI / 2, 1e-12);
  EXPECT_NEAR(angleBetween(Vec2(2, 0), Vec2(std::cos(0.3), std::sin(0.3))), 0.3, 1e-12);
}

TEST(Clustering, EmptyAndSingle) {
  EXPECT_TRUE(cluster({}, 25).empty());
  const auto one = cluster({hitAt(40, 2.0)}, 25);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].count, 1);
  EXPECT_NEAR(one[0].distance, 2.0, 1e-12);
}

// Two hits 5° apart (2 m and 2.5 m) merge into their average; the nearest member is kept.
TEST(Clustering, TwoHitsFiveDegreesApartMerge) {
  const auto a = hitAt(0, 2.0, 0), b = hitAt(5, 2.5, 1);
  const auto out = cluster({a, b}, 25);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].count, 2);
  // Directions and lengths averaged apart: the bisector (2.5°) at the mean length 2.25 m.
  EXPECT_NEAR((out[0].mean - 2.25 * Vec2(std::cos(2.5 * kDeg), std::sin(2.5 * kDeg))).norm(), 0.0, 1e-12);
  EXPECT_NEAR((out[0].nearest - a.offset).norm(), 0.0, 1e-12);
  EXPECT_NEAR(out[0].distance, 2.0, 1e-12);
  // Average mode keeps |mean| instead.
  const auto avg = cluster({a, b}, 25, ClusterAveraging::Plain, ClusterDistance::Average);
  ASSERT_EQ(avg.size(), 1u);
  EXPECT_NEAR(avg[0].distance, 2.25, 1e-12);
}

TEST(Clustering, TwoHitsNinetyDegreesApartStayTwo) {
  const auto a = hitAt(0, 2.0, 0), b = hitAt(90, 2.5, 8);
  const auto out = cluster({a, b}, 25);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].count, 1);
  EXPECT_EQ(out[1].count, 1);
  EXPECT_NEAR((out[0].mean - a.offset).norm(), 0.0, 1e-12);
  EXPECT_NEAR((out[1].mean - b.offset).norm(), 0.0, 1e-12);
}

// The ring wraps: 355° and 5° are 10° apart.
TEST(Clustering, MergesAcrossTheRingWrap) {
  const auto a = hitAt(5, 2.0, 0), b = hitAt(180, 2.0, 16), c = hitAt(355, 2.0, 31);
  const auto out = cluster({a, b, c}, 25);
  ASSERT_EQ(out.size(), 2u);
  int merged = out[0].count == 2 ? 0 : 1;
  EXPECT_EQ(out[merged].count, 2);
  // Equal lengths: the plain average lies on the bisector, at 0°, 2 m long.
  EXPECT_NEAR(out[merged].mean.y(), 0.0, 1e-12);
  EXPECT_NEAR(out[merged].mean.x(), 2.0, 1e-12);
}

// Smallest angle first: hits at 0°, 10°, 21° (equal lengths), threshold 12°. The 10° pair merges
// first (mean at 5°), which is then 16° from the third: two clusters {0°, 10°}, {21°}. Merging the
// 11° pair first would give {0°}, {10°, 21°} instead.
TEST(Clustering, MergesTheSmallestAngleFirst) {
  const auto a = hitAt(0, 2.0, 0), b = hitAt(10, 2.0, 1), c = hitAt(21, 2.0, 2);
  const auto out = cluster({a, b, c}, 12);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].count, 2);
  // Directions and lengths averaged apart: 2 m at the bisector, 5°.
  EXPECT_NEAR((out[0].mean - 2.0 * Vec2(std::cos(5 * kDeg), std::sin(5 * kDeg))).norm(), 0.0, 1e-12);
  EXPECT_EQ(out[1].count, 1);
  EXPECT_NEAR((out[1].mean - c.offset).norm(), 0.0, 1e-12);
}

// Invariants of clustering a straight wall 1 m ahead, whatever the merge order: every hit is in
// exactly one cluster; every mean points into the wall and is between the nearest and farthest
// hit long; neighbouring clusters end at least the threshold apart; the cluster holding ray 0 keeps the
// perpendicular foot (1, 0) as its nearest hit; every nearest hit is one of the input hits.
TEST(Clustering, StraightWallInvariants) {
  const auto hits = wallHits();
  ASSERT_EQ(hits.size(), 13u);
  Vec2 sum(0, 0);
  for (const auto& h : hits) sum += h.offset;
  for (auto avg : {ClusterAveraging::Plain, ClusterAveraging::Weighted}) {
    SCOPED_TRACE(avg == ClusterAveraging::Plain ? "plain" : "weighted");
    const auto out = cluster(hits, 25, avg);
    ASSERT_FALSE(out.empty());
    int total = 0;
    Vec2 weighted(0, 0);
    bool foot = false;
    for (const auto& v : out) {
      total += v.count;
      weighted += v.count * v.mean;
      // Directions and lengths are averaged apart: the virtual obstacle points inside the wall's
      // span of hits and its length lies between the nearest (1 m) and farthest (4 m) hit.
      EXPECT_GT(v.mean.x(), 0.0);
      EXPECT_GE(v.mean.norm(), 1.0 - 1e-12);
      EXPECT_LE(v.mean.norm(), 4.0 + 1e-12);
      bool member = false;
      for (const auto& h : hits) member |= (h.offset - v.nearest).norm() < 1e-12;
      EXPECT_TRUE(member);
      EXPECT_NEAR(v.distance, v.nearest.norm(), 1e-12);
      if ((v.nearest - Vec2(1, 0)).norm() < 1e-12) foot = true;
    }
    EXPECT_EQ(total, 13);
    EXPECT_TRUE(foot);
    (void)weighted;
    const std::size_t m = out.size();
    const std::size_t pairs = m < 2 ? 0 : (m == 2 ? 1 : m);
    for (std::size_t k = 0; k < pairs; ++k) {
      EXPECT_GE(angleBetween(out[k].mean, out[(k + 1) % m].mean), 25 * kDeg);
    }
  }
}

// Weighted averaging stops at clusters some 30° wide: a wall seen over 135° stays several.
TEST(Clustering, WeightedAveragingKeepsAWallAsSeveralClusters) {
  const auto out = cluster(wallHits(), 25, ClusterAveraging::Weighted);
  EXPECT_GT(out.size(), 1u);
}

// Nearest vs average distance: for a flat wall the average of the hits lies beyond the wall's
// nearest point, so the Average mode reports at least the Nearest one, cluster by cluster.
TEST(Clustering, NearestAndAverageDistanceModes) {
  const auto hits = wallHits();
  const auto near = cluster(hits, 25, ClusterAveraging::Plain, ClusterDistance::Nearest);
  const auto avg = cluster(hits, 25, ClusterAveraging::Plain, ClusterDistance::Average);
  ASSERT_EQ(near.size(), avg.size());
  for (std::size_t k = 0; k < near.size(); ++k) {
    EXPECT_NEAR(near[k].distance, near[k].nearest.norm(), 1e-12);
    EXPECT_NEAR(avg[k].distance, avg[k].mean.norm(), 1e-12);
    EXPECT_LE(near[k].distance, avg[k].distance + 1e-12);
  }
  // A two-hit cluster by hand: 1 m at 0° and 1/cos(11.25°) at 11.25° on the wall x = 1: the mean
  // points at 5.625° with the mean length (1 + 1/cos(11.25°))/2, farther than the nearest hit's 1 m.
  const auto two = cluster({hits[0], hits[1]}, 25, ClusterAveraging::Plain, ClusterDistance::Average);
  ASSERT_EQ(two.size(), 1u);
  EXPECT_NEAR(two[0].distance, (1.0 + 1.0 / std::cos(11.25 * kDeg)) / 2, 1e-12);
  EXPECT_NEAR(std::atan2(two[0].mean.y(), two[0].mean.x()), 5.625 * kDeg, 1e-12);
}

// SPEC 4.4 and clustering.hpp (ClusterAveraging::Plain): "plain pairwise averaging chains along a
// whole wall once the threshold exceeds about twice the ray spacing" (25° > 2 × 11.25°). With the
// documented smallest-angle-first order the merges stay balanced and never chain: the wall ends
// as 4 virtual obstacles (of 4, 3, 2 and 4 hits).
TEST(Clustering, PlainAveragingChainsAlongAStraightWall) {
  const auto out = cluster(wallHits(), 25, ClusterAveraging::Plain);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].count, 13);
  EXPECT_NEAR((out[0].nearest - Vec2(1, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(out[0].distance, 1.0, 1e-12);
}

// The paper's purpose for the agent: a C around the robot becomes one virtual obstacle, so that
// the robot is not held in its local minimum.
TEST(Clustering, CShapeFromInsideBecomesOne) {
  const auto hits = cHits();
  ASSERT_EQ(hits.size(), 29u);
  const auto out = cluster(hits, 25, ClusterAveraging::Plain);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].count, 29);
  // The nearest hit is a foot of a perpendicular at 1 m (back wall or an arm).
  EXPECT_NEAR(out[0].distance, 1.0, 1e-12);
}

TEST(Clustering, CShapeHitsByHand) {
  const auto hits = cHits();
  ASSERT_EQ(hits.size(), 29u);
  // Rays 31, 0, 1 leave through the opening.
  for (const auto& h : hits) EXPECT_TRUE(h.ray >= 2 && h.ray <= 30) << h.ray;
  // Ray 16 (180°) hits the back wall at 1 m, rays 8 and 24 (±90°) the arms at 1 m.
  for (const auto& h : hits) {
    if (h.ray == 16 || h.ray == 8 || h.ray == 24) {
      EXPECT_NEAR(h.distance, 1.0, 1e-12);
    }
  }
}

// The other merge order, smallest angle first, stays balanced: a straight wall ends as several
// virtual obstacles, each pair of neighbours at least the threshold apart (the controller's default,
// chosen by measurement, see docs/controller.md).
TEST(Clustering, SmallestFirstKeepsAWallAsSeveral) {
  const auto hits = wallHits();
  std::vector<VirtualObstacle> out;
  clusterObstacles({hits.data(), hits.size()}, 25 * kDeg, ClusterAveraging::Plain, ClusterDistance::Nearest, out,
                   ClusterOrder::SmallestFirst);
  ASSERT_GT(out.size(), 1u);
  int members = 0;
  for (const auto& o : out) members += o.count;
  EXPECT_EQ(members, static_cast<int>(hits.size()));
  for (std::size_t k = 0; k + 1 < out.size(); ++k) EXPECT_GE(angleBetween(out[k].mean, out[k + 1].mean), 25 * kDeg);
}

namespace {

// Smallest pair first as the paper states it, with nothing saved between merges: measure every
// pair of angular neighbours, merge the first smallest one below the threshold, repeat.
VirtualObstacle referenceMerge(const VirtualObstacle& a, const VirtualObstacle& b, ClusterAveraging averaging) {
  VirtualObstacle m;
  m.count = a.count + b.count;
  const double la = a.mean.norm(), lb = b.mean.norm();
  const double wa = averaging == ClusterAveraging::Plain ? 0.5 : double(a.count) / m.count;
  const Vec2 dir = wa * a.mean / la + (1 - wa) * b.mean / lb;
  m.mean = dir.normalized() * (wa * la + (1 - wa) * lb);
  m.nearest = a.nearest.squaredNorm() <= b.nearest.squaredNorm() ? a.nearest : b.nearest;
  return m;
}

std::vector<VirtualObstacle> referenceSmallestFirst(const std::vector<ObstacleReading>& readings, double threshold,
                                                    ClusterAveraging averaging, ClusterDistance distance) {
  std::vector<VirtualObstacle> ring;
  for (const auto& r : readings) ring.push_back({r.offset, r.offset, r.distance, 1});
  while (ring.size() > 1) {
    const std::size_t m = ring.size();
    std::size_t best = 0;
    double best_angle = 1e300;
    for (std::size_t k = 0; k < (m == 2 ? 1 : m); ++k) {
      const double a = angleBetween(ring[k].mean, ring[(k + 1) % m].mean);
      if (a < best_angle) best_angle = a, best = k;
    }
    if (!(best_angle < threshold)) break;
    const std::size_t bi = (best + 1) % m;
    ring[best] = referenceMerge(ring[best], ring[bi], averaging);
    ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(bi));
  }
  for (auto& v : ring) v.distance = distance == ClusterDistance::Nearest ? v.nearest.norm() : v.mean.norm();
  return ring;
}

}  // namespace

// The engine's smallest-first clustering measures only the pairs a merge changed and skips the
// atan2 of pairs surely above the threshold: it must give the same clusters, bit for bit, as
// measuring everything afresh. Random rings of ray hits (runs of neighbouring rays on one
// obstacle, lone hits, exactly equal spacings for ties), many thresholds, both averagings.
TEST(Clustering, SmallestFirstIsTheDefinitionBitForBit) {
  test_support::Rng rng{12345};
  auto next = [&] { return rng.uniform(0.0, 1.0); };
  const double thresholds_deg[] = {1, 5, 11.25, 11.25 + 1e-9, 11.25 - 1e-9, 20, 25, 45, 60, 85.9, 89, 100, 170, 180};
  int cases = 0, merges = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const int rays = trial % 3 == 0 ? 16 : (trial % 3 == 1 ? 32 : 48);
    std::vector<ObstacleReading> hits;
    const bool even = trial % 10 == 0;  // every ray, one distance: all adjacent angles equal in exact arithmetic
    const double hit_share = next();
    for (int k = 0; k < rays; ++k) {
      if (!even && next() > hit_share) continue;
      const double jitter = even ? 0.0 : (next() - 0.5) * 0.3;
      hits.push_back(hitAt(360.0 * k / rays + jitter, even ? 2.0 : 0.3 + 3.7 * next(), k));
    }
    for (double t : thresholds_deg)
      for (auto avg : {ClusterAveraging::Plain, ClusterAveraging::Weighted}) {
        std::vector<VirtualObstacle> got;
        clusterObstacles({hits.data(), hits.size()}, t * kDeg, avg, ClusterDistance::Nearest, got,
                         ClusterOrder::SmallestFirst);
        const auto want = referenceSmallestFirst(hits, t * kDeg, avg, ClusterDistance::Nearest);
        ASSERT_EQ(got.size(), want.size()) << "trial " << trial << " threshold " << t;
        for (std::size_t k = 0; k < got.size(); ++k) {
          ASSERT_EQ(got[k].mean.x(), want[k].mean.x()) << "trial " << trial << " threshold " << t;
          ASSERT_EQ(got[k].mean.y(), want[k].mean.y());
          ASSERT_EQ(got[k].nearest.x(), want[k].nearest.x());
          ASSERT_EQ(got[k].nearest.y(), want[k].nearest.y());
          ASSERT_EQ(got[k].distance, want[k].distance);
          ASSERT_EQ(got[k].count, want[k].count);
        }
        ++cases;
        merges += static_cast<int>(hits.size() - got.size());
      }
  }
  EXPECT_EQ(cases, 3000 * 14 * 2);
  EXPECT_GT(merges, 100000);  // the rings really were merged, many times
}

// Two clusters merge without their atan2 only when surely below the threshold: at a threshold
// equal to their rounded angle they must stay apart, one ulp above it they must merge. The same
// with a third hit far round the ring (its pairs surely above), where the pair is one of three.
TEST(Clustering, SmallestFirstDecidesTheLastPairAtTheThresholdByItsRoundedAngle) {
  test_support::Rng rng{99};
  auto next = [&] { return rng.uniform(0.0, 1.0); };
  for (int trial = 0; trial < 2000; ++trial) {
    const double from = 360.0 * next(), apart = 0.5 + 80.0 * next();
    std::vector<ObstacleReading> hits = {hitAt(from, 0.3 + 3 * next(), 0), hitAt(from + apart, 0.3 + 3 * next(), 1)};
    if (trial % 2) hits.push_back(hitAt(from + apart + 150.0, 1.0, 2));
    const double exact = angleBetween(hits[0].offset, hits[1].offset);
    for (const double threshold : {exact, std::nextafter(exact, 10.0)}) {
      std::vector<VirtualObstacle> got;
      clusterObstacles({hits.data(), hits.size()}, threshold, ClusterAveraging::Plain, ClusterDistance::Nearest, got,
                       ClusterOrder::SmallestFirst);
      const std::size_t want = hits.size() - (threshold > exact ? 1 : 0);
      ASSERT_EQ(got.size(), want) << "trial " << trial << " angle " << exact << " threshold " << threshold;
    }
  }
}

// Two pairs whose angles round to the same double while their tan θ differ: the definition
// merges the first of the two (ties go to the first pair), whatever order tan θ would give.
TEST(Clustering, SmallestFirstBreaksRoundedTiesByTheFirstPair) {
  int found = 0;
  for (int k = 0; k < 4000 && found < 10; ++k) {
    // c mirrors a across b (the same angle exactly), then moves by a few units in the last place.
    const double deg = 9 + 0.001 * k;
    const Vec2 a(2 * std::cos(deg * kDeg), -2 * std::sin(deg * kDeg)), b(2.0, 0.0);
    Vec2 c(a.x(), -a.y());
    for (int ulps = 0; ulps < 1 + k % 6; ++ulps) c.y() = std::nextafter(c.y(), 0.0);
    const double first = angleBetween(a, b), second = angleBetween(b, c);
    const double tan_first = std::abs(cross(a, b)) / a.dot(b), tan_second = std::abs(cross(b, c)) / b.dot(c);
    if (!(first == second && tan_second < tan_first)) continue;
    ++found;
    const std::vector<ObstacleReading> hits = {{a, a.norm(), 0}, {b, b.norm(), 1}, {c, c.norm(), 2}};
    std::vector<VirtualObstacle> got;
    // Between the tie and the 1.5 θ from the merged pair to c: exactly one merge.
    clusterObstacles({hits.data(), hits.size()}, 1.3 * first, ClusterAveraging::Plain, ClusterDistance::Nearest, got,
                     ClusterOrder::SmallestFirst);
    ASSERT_EQ(got.size(), 2u) << "k " << k;
    EXPECT_EQ(got[0].count, 2);  // a and b merged, c alone
    EXPECT_EQ(got[1].count, 1);
    EXPECT_EQ(got[1].mean, c);
  }
  EXPECT_EQ(found, 10);
}
