// The spatial room's indices against references: the neighbour grid's dense and hashed layouts
// visit the same robots in the same order, and the obstacle index that replaces Box2D's tree
// queries gives exactly Box2D's answers (gather, ring of rays, line of sight), also far from the
// origin where float32 rounding matters.
#include <gtest/gtest.h>

#include <box2d/box2d.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "spatial/neighbour_grid.hpp"
#include "spatial/obstacle_world.hpp"
#include "spatial/polygon_ray_cast.hpp"
#include "spatial/robot_bodies.hpp"
#include "support/rng.hpp"

using namespace swarmnav;
using swarmnav::test_support::Rng;

TEST(NeighbourGrid, DenseAndHashedLayoutsVisitTheSameRobotsInTheSameOrder) {
  Rng rng{11};
  for (int trial = 0; trial < 6; ++trial) {
    SCOPED_TRACE(trial);
    const int n = 50 + 400 * trial;
    const double spread = trial % 2 ? 30.0 : 200.0;
    std::vector<double> pos(2 * n), vel(2 * n), rad(n);
    for (int i = 0; i < n; ++i) {
      pos[2 * i] = rng.uniform(-spread, spread) + (trial == 5 && i % 2 ? 5e4 : 0.0);  // 5: two far groups
      pos[2 * i + 1] = rng.uniform(-spread, spread);
      vel[2 * i] = rng.uniform(-2, 2), vel[2 * i + 1] = rng.uniform(-2, 2);
      rad[i] = rng.uniform(0.1, 0.5);
    }
    NeighbourGrid dense, hashed;
    dense.build(pos.data(), n, 4.0, vel.data(), rad.data());
    hashed.build(pos.data(), n, 4.0, vel.data(), rad.data(), false);
    EXPECT_EQ(dense.dense(), trial != 5 && spread < 100) << "layout chosen";
    EXPECT_FALSE(hashed.dense());
    for (int q = 0; q < 500; ++q) {
      const Vec2 p = q < n ? Vec2(pos[2 * q], pos[2 * q + 1]) : Vec2(rng.uniform(-spread - 8, spread + 8), rng.uniform(-spread - 8, spread + 8));
      const double reach = rng.uniform(0.0, 5.0);
      for (int mode = 0; mode < 2; ++mode) {
        std::vector<int> a, b;
        auto collect = [](std::vector<int>& out) {
          return [&out](const NeighbourGrid::Slot& s) { out.push_back(s.index); };
        };
        if (mode == 0) {
          dense.forEachNearSlot(p, collect(a));
          hashed.forEachNearSlot(p, collect(b));
        } else {
          dense.forEachNearSlotWithin(p, reach, collect(a));
          hashed.forEachNearSlotWithin(p, reach, collect(b));
          // Every robot within reach is visited.
          for (int j = 0; j < n; ++j) {
            const bool in3x3 = std::abs(std::floor(pos[2 * j] / 4.0) - std::floor(p.x() / 4.0)) <= 1 &&
                               std::abs(std::floor(pos[2 * j + 1] / 4.0) - std::floor(p.y() / 4.0)) <= 1;
            if (in3x3 && std::hypot(pos[2 * j] - p.x(), pos[2 * j + 1] - p.y()) <= reach) {
              EXPECT_NE(std::find(a.begin(), a.end(), j), a.end()) << "robot " << j << " within reach";
            }
          }
        }
        ASSERT_EQ(a, b) << "query " << q << " mode " << mode;
      }
    }
  }
}

// nearBound() leaves room for every robot a 3×3 query visits: at robots and anywhere around them,
// in both layouts, for spread-out crowds, a clump of robots on a few cells, and all on one point.
TEST(NeighbourGrid, NearBoundCoversEveryQuery) {
  Rng rng{23};
  for (int trial = 0; trial < 6; ++trial) {
    SCOPED_TRACE(trial);
    const int n = 30 + 300 * trial;
    std::vector<double> pos(2 * n);
    for (int i = 0; i < n; ++i) {
      const double spread = trial % 3 == 0 ? 100.0 : (trial % 3 == 1 ? (i % 4 ? 3.0 : 60.0) : 0.0);
      pos[2 * i] = rng.uniform(-spread, spread), pos[2 * i + 1] = rng.uniform(-spread, spread);
    }
    for (const bool allow_dense : {true, false}) {
      NeighbourGrid grid;
      grid.build(pos.data(), n, 4.0, nullptr, nullptr, allow_dense);
      EXPECT_LE(grid.nearBound(), static_cast<std::size_t>(n));
      std::size_t most = 0;
      for (int q = 0; q < 600; ++q) {
        const Vec2 p = q < n ? Vec2(pos[2 * q], pos[2 * q + 1]) : Vec2(rng.uniform(-110, 110), rng.uniform(-110, 110));
        std::size_t visited = 0;
        grid.forEachNearSlot(p, [&](const NeighbourGrid::Slot&) { ++visited; });
        ASSERT_LE(visited, grid.nearBound()) << "query " << q << (allow_dense ? " dense" : " hashed");
        most = std::max(most, visited);
      }
      if (trial % 3 == 2) {
        EXPECT_EQ(most, static_cast<std::size_t>(n));  // all on one point
      }
    }
  }
}

TEST(ObstacleIndex, FastAtan2IsWithin2e6Radians) {
  // castRing picks candidate rays by this angle, widened by 1e-4 rad and a ray: the error must stay far below.
  Rng rng{3};
  double worst = 0;
  for (int k = 0; k < 200000; ++k) {
    double x = rng.uniform(-1, 1), y = rng.uniform(-1, 1);
    if (k % 7 == 0) x *= 1e-7;
    if (k % 11 == 0) y *= 1e-7;
    double e = std::abs(ObstacleWorld::fastAtan2(y, x) - std::atan2(y, x));
    worst = std::max(worst, std::min(e, 2 * M_PI - e));
  }
  for (int k = 0; k <= 100000; ++k) {
    const double a = k / 1e5;
    worst = std::max(worst, std::abs(ObstacleWorld::fastAtan2(a, 1.0) - std::atan(a)));
  }
  EXPECT_LT(worst, 2e-6);
}

namespace {

struct Collect : b2QueryCallback {
  std::vector<int>* out;
  bool ReportFixture(b2Fixture* f) override {
    out->push_back(static_cast<int>(f->GetUserData().pointer));
    return true;
  }
};

}  // namespace

TEST(ObstacleIndex, AnswersExactlyWhatBox2DAnswers) {
  // gather == b2World::QueryAABB; the ring of rays and the line-of-sight test == casting against
  // every gathered piece with Box2D; near the origin and 900 km away (float32 rounding).
  Rng rng{7};
  for (double offset : {0.0, 9e5}) {
    SCOPED_TRACE(offset);
    ObstacleWorld index, hashed;
    b2World ref(b2Vec2(0, 0));
    b2BodyDef bd;
    b2Body* body = ref.CreateBody(&bd);
    std::vector<b2Fixture*> fixtures;
    for (int k = 0; k < 150; ++k) {
      ObstaclePiece p;
      const Vec2 c(offset + rng.uniform(-30, 30), 0.5 * offset + rng.uniform(-30, 30));
      b2FixtureDef fd;
      fd.userData.pointer = static_cast<uintptr_t>(k);
      b2CircleShape circle;
      b2PolygonShape polygon;
      if (k % 3 == 0) {
        p.is_circle = true;
        p.center = c;
        p.radius = rng.uniform(0.2, 2.0);
        circle.m_p.Set(static_cast<float>(c.x()), static_cast<float>(c.y()));
        circle.m_radius = static_cast<float>(p.radius);
        fd.shape = &circle;
      } else {
        const double a = rng.uniform(0, M_PI), w = rng.uniform(0.1, 3), h = rng.uniform(0.1, 3);
        const Vec2 ax(std::cos(a), std::sin(a)), ay(-ax.y(), ax.x());
        p.points = {c - ax * w - ay * h, c + ax * w - ay * h, c + ax * w + ay * h, c - ax * w + ay * h};
        b2Vec2 v[4];
        for (int i = 0; i < 4; ++i) v[i].Set(static_cast<float>(p.points[i].x()), static_cast<float>(p.points[i].y()));
        polygon.Set(v, 4);
        fd.shape = &polygon;
      }
      index.add(p, k);
      hashed.add(p, k);
      fixtures.push_back(body->CreateFixture(&fd));
    }
    index.finalize(4.7);
    hashed.finalize(4.7, false);  // the same cells, hashed: every answer must be the same
    ASSERT_TRUE(index.dense());
    ASSERT_FALSE(hashed.dense());
    std::vector<int> got, want;
    for (int q = 0; q < 3000; ++q) {
      const Vec2 c(offset + rng.uniform(-35, 35), 0.5 * offset + rng.uniform(-35, 35));
      const double r = rng.uniform(0.3, 6.0);  // within a cell and beyond it
      index.gather(c, r, got);
      want.clear();
      Collect cb;
      cb.out = &want;
      b2AABB box;
      box.lowerBound.Set(static_cast<float>(c.x() - r), static_cast<float>(c.y() - r));
      box.upperBound.Set(static_cast<float>(c.x() + r), static_cast<float>(c.y() + r));
      ref.QueryAABB(&cb, box);
      std::sort(want.begin(), want.end());
      ASSERT_EQ(got, want) << "query " << q;
      hashed.gather(c, r, got);
      ASSERT_EQ(got, want) << "query " << q << " (hashed cells)";

      const int rays = 3 + static_cast<int>(rng.next() % 62);
      std::vector<Vec2> dirs(rays);
      for (int k = 0; k < rays; ++k) dirs[k] = Vec2(std::cos(2 * M_PI * k / rays), std::sin(2 * M_PI * k / rays));
      ObstacleWorld::Around around, around_hashed;
      index.around(c, r, around);
      hashed.around(c, r, around_hashed);
      ASSERT_EQ(around.items.size(), around_hashed.items.size()) << "query " << q;
      for (std::size_t k = 0; k < around.items.size(); ++k) ASSERT_EQ(around.items[k].piece, around_hashed.items[k].piece);
      std::vector<int> disk, disk_hashed;
      index.gatherDisk(c, r, disk);
      hashed.gatherDisk(c, r, disk_hashed);
      ASSERT_EQ(disk, disk_hashed) << "query " << q;
      // The monitor's pieces read from sensing's: exactly gatherWithin's, for any reach up to r.
      for (const double reach : {0.0, rng.uniform(0.0, r), r}) {
        std::vector<int> from_around, direct;
        index.within(around, reach, from_around);
        index.gatherWithin(c, reach, direct);
        ASSERT_EQ(from_around, direct) << "query " << q << " reach " << reach;
      }
      std::vector<ObstacleReading> hits;
      index.castRing(around, dirs.data(), rays, hits);
      std::vector<double> ring(rays, 3.0);  // distance of each ray's hit (3: none)
      for (std::size_t h = 0; h < hits.size(); ++h) {
        ASSERT_TRUE(h == 0 || hits[h].ray > hits[h - 1].ray) << "readings in ray order";
        ASSERT_EQ(hits[h].offset, dirs[hits[h].ray] * hits[h].distance);
        ring[hits[h].ray] = hits[h].distance;
      }
      // The same ring as fractions: the same hits, nothing where a ray misses.
      std::vector<double> fraction(rays, 3.0);
      index.castRing(around, dirs.data(), rays, fraction.data());
      for (int k = 0; k < rays; ++k) ASSERT_EQ(fraction[k] * r, ring[k] == 3.0 ? 3.0 * r : ring[k]) << k;
      for (int k = 0; k < rays; ++k) {
        const Vec2 to = c + dirs[k] * r;
        b2RayCastInput in;
        in.p1.Set(static_cast<float>(c.x()), static_cast<float>(c.y()));
        in.p2.Set(static_cast<float>(to.x()), static_cast<float>(to.y()));
        in.maxFraction = 1.0f;
        double best = 2.0;
        for (int piece : want) {
          b2RayCastOutput hit;
          if (fixtures[piece]->RayCast(&hit, in, 0) && hit.fraction < best) {
            best = hit.fraction;
            in.maxFraction = hit.fraction;
          }
        }
        ASSERT_EQ(ring[k], best <= 1.0 ? best * r : 3.0) << "query " << q << " ray " << k;
        // Line of sight over a shorter segment along the same ray.
        const double length = rng.uniform(0.0, r);
        const Vec2 end = c + dirs[k] * length;
        in.p2.Set(static_cast<float>(end.x()), static_cast<float>(end.y()));
        in.maxFraction = 1.0f;
        bool blocked = false;
        for (int piece : want) {
          b2RayCastOutput hit;
          if (fixtures[piece]->RayCast(&hit, in, 0)) blocked = true;
        }
        ASSERT_EQ(index.blocked(around, end, (end - c).norm()), blocked) << "query " << q << " ray " << k;
      }
    }
  }
}

TEST(PolygonRayCaster, AnswersExactlyWhatBox2DsPolygonRayCastAnswers) {
  // Bit for bit Box2D's b2PolygonShape::RayCast: polygons of 3 to 8 points on moved and turned
  // bodies, near the origin and 900 km away; starts outside and inside; rays along an axis-aligned
  // side (a zero denominator); clipped casts (max fraction below 1); one start, many ends.
  Rng rng{23};
  b2World world(b2Vec2(0, 0));
  int hits = 0, misses = 0, parallel = 0;
  for (double offset : {0.0, 9e5}) {
    for (int trial = 0; trial < 400; ++trial) {
      SCOPED_TRACE(trial);
      b2BodyDef bd;
      bd.position.Set(static_cast<float>(offset + rng.uniform(-20, 20)), static_cast<float>(rng.uniform(-20, 20)));
      const bool square = trial % 4 == 0;  // axis-aligned, unturned: rays along its sides
      bd.angle = square ? 0.0f : static_cast<float>(rng.uniform(-M_PI, M_PI));
      b2Body* body = world.CreateBody(&bd);
      b2PolygonShape shape;
      if (square) {
        shape.SetAsBox(1.0f, 1.0f);
      } else {
        const int count = 3 + static_cast<int>(rng.next() % 6);
        b2Vec2 v[b2_maxPolygonVertices];
        for (int k = 0; k < count; ++k) {  // a convex polygon: points on an ellipse in angle order
          const double a = 2 * M_PI * (k + rng.uniform(0.1, 0.9)) / count;
          v[k].Set(static_cast<float>(2.5 * std::cos(a)), static_cast<float>(1.2 * std::sin(a)));
        }
        shape.Set(v, count);
      }
      b2Fixture* fixture = body->CreateFixture(&shape, 1.0f);
      const b2Transform& xf = body->GetTransform();
      const bool inside = trial % 5 == 1;
      b2Vec2 p1 = xf.p + b2Vec2(static_cast<float>(rng.uniform(-6, 6)), static_cast<float>(rng.uniform(-6, 6)));
      if (inside) p1 = b2Mul(xf, shape.m_centroid);
      if (square) p1 = b2Mul(xf, b2Vec2(-4.0f, trial % 8 == 0 ? 1.0f : -1.0f));  // level with a side
      const PolygonRayCaster caster(*static_cast<const b2PolygonShape*>(fixture->GetShape()), xf, p1);
      PieceRayCaster piece(*fixture, p1);
      for (int ray = 0; ray < 24; ++ray) {
        b2RayCastInput in;
        in.p1 = p1;
        const double a = 2 * M_PI * ray / 24, length = rng.uniform(0.5, 9.0);
        in.p2 = p1 + b2Vec2(static_cast<float>(length * std::cos(a)), static_cast<float>(length * std::sin(a)));
        if (square && ray == 0) in.p2 = p1 + b2Vec2(8.0f, 0.0f), ++parallel;  // along the side
        in.maxFraction = ray % 3 == 0 ? static_cast<float>(rng.uniform(0.1, 1.0)) : 1.0f;
        b2RayCastOutput want;
        const bool hit = shape.RayCast(&want, in, xf, 0);
        float got = -1.0f, got_piece = -1.0f;
        ASSERT_EQ(caster.cast(in.p2, in.maxFraction, got), hit) << "ray " << ray;
        ASSERT_EQ(piece.cast(in.p2, in.maxFraction, got_piece), hit) << "ray " << ray;
        if (hit) {
          ASSERT_EQ(got, want.fraction) << "ray " << ray;
          ASSERT_EQ(got_piece, want.fraction) << "ray " << ray;
        }
        (hit ? hits : misses) += 1;
      }
      world.DestroyBody(body);
    }
  }
  EXPECT_GT(hits, 1000);  // both answers were met often
  EXPECT_GT(misses, 1000);
  EXPECT_EQ(parallel, 200);
}

TEST(PolygonRayCaster, APieceThatIsNoPolygonIsCastByBox2D) {
  b2World world(b2Vec2(0, 0));
  b2BodyDef bd;
  b2Body* body = world.CreateBody(&bd);
  b2CircleShape circle;
  circle.m_p.Set(3.0f, 0.0f);
  circle.m_radius = 1.0f;
  b2Fixture* fixture = body->CreateFixture(&circle, 1.0f);
  PieceRayCaster piece(*fixture, b2Vec2(0.0f, 0.0f));
  float f = -1.0f;
  ASSERT_TRUE(piece.cast(b2Vec2(10.0f, 0.0f), 1.0f, f));
  EXPECT_FLOAT_EQ(f, 0.2f);  // enters the circle at x = 2, a fifth of the way to x = 10
  EXPECT_FALSE(piece.cast(b2Vec2(0.0f, 10.0f), 1.0f, f));
  EXPECT_FALSE(piece.cast(b2Vec2(10.0f, 0.0f), 0.1f, f)) << "clipped before the circle";
}

TEST(RobotBodies, CastsGiveTheFractionsOfAWorldInMetres) {
  // The mirror keeps its bodies in its own units (robot_bodies.cpp: 32 m, or metres when rays are
  // cast often); every fraction must be the one of plain Box2D bodies in metres at the float32 of
  // the same state. 300 robots (several
  // mirror worlds), near the origin and 900 km away, each state twice (moved between).
  Rng rng{11};
  for (const bool cast_often : {false, true})
  for (double offset : {0.0, 9e5}) {
    SCOPED_TRACE(offset);
    SCOPED_TRACE(cast_often);
    const int n = 300;
    std::vector<double> pos(2 * n), vel(2 * n, 0.0), radius(n);
    for (int i = 0; i < n; ++i) {
      pos[2 * i] = offset + rng.uniform(-25, 25), pos[2 * i + 1] = rng.uniform(-25, 25);
      radius[i] = rng.uniform(0.01, 0.6);
    }
    RobotBodies bodies;
    bodies.create(pos.data(), vel.data(), radius.data(), n, cast_often);
    for (int round = 0; round < 2; ++round) {
      if (round == 1) {
        for (double& v : pos) v += rng.uniform(-0.3, 0.3);
        for (int w = 0; w < bodies.shards(); ++w) bodies.sync(w, pos.data(), vel.data());
      }
      b2World ref(b2Vec2(0, 0));
      for (int i = 0; i < n; ++i) {
        b2BodyDef bd;
        bd.type = b2_kinematicBody;
        bd.position.Set(static_cast<float>(pos[2 * i]), static_cast<float>(pos[2 * i + 1]));
        bd.userData.pointer = static_cast<uintptr_t>(i);
        b2CircleShape c;
        c.m_radius = static_cast<float>(radius[i]);
        ref.CreateBody(&bd)->CreateFixture(&c, 1.0f);
      }
      for (int q = 0; q < 200; ++q) {
        const int self = static_cast<int>(rng.next() % n);
        const Vec2 from(pos[2 * self], pos[2 * self + 1]);
        const double length = rng.uniform(0.5, 12.0);
        const int rays = 3 + static_cast<int>(rng.next() % 40);
        std::vector<Vec2> dirs(rays);
        for (int k = 0; k < rays; ++k) dirs[k] = Vec2(std::cos(2 * M_PI * k / rays), std::sin(2 * M_PI * k / rays));
        std::vector<float> got(rays);
        bodies.castRing(from, dirs.data(), rays, length, self, got.data());
        for (int k = 0; k < rays; ++k) {
          struct Closest : b2RayCastCallback {
            uintptr_t self;
            float best = 2.0f;
            float ReportFixture(b2Fixture* f, const b2Vec2&, const b2Vec2&, float fraction) override {
              if (f->GetBody()->GetUserData().pointer == self) return -1.0f;
              best = std::min(best, fraction);
              return fraction;
            }
          } want;
          want.self = static_cast<uintptr_t>(self);
          const Vec2 end = from + dirs[k] * length;
          ref.RayCast(&want, b2Vec2(static_cast<float>(from.x()), static_cast<float>(from.y())),
                      b2Vec2(static_cast<float>(end.x()), static_cast<float>(end.y())));
          ASSERT_EQ(got[k], want.best) << "round " << round << " query " << q << " ray " << k;
        }
      }
      const std::vector<double> at = bodies.positions();
      for (int c = 0; c < 2 * n; ++c) ASSERT_EQ(at[c], static_cast<double>(static_cast<float>(pos[c]))) << c;
    }
  }
}
