// Input validation: every bad obstacle, robot or world setting throws std::invalid_argument
// naming the object and the reason, before Box2D sees it (Debian's Box2D aborts the process on
// degenerate shapes). Non-finite forces stop the step with std::runtime_error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "engine/shapes.hpp"
#include "engine/world.hpp"
#include "swarmnav/control/paper_terms.hpp"

using namespace swarmnav;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

/// Runs f, expects std::invalid_argument whose message contains every part.
void expectInvalid(const std::function<void()>& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    for (const auto& p : parts) EXPECT_NE(m.find(p), std::string::npos) << "message \"" << m << "\" lacks \"" << p << "\"";
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
  }
}

void expectBadObstacle(const ObstacleDef& def, const std::vector<std::string>& parts) {
  World w;
  std::vector<std::string> all = {"obstacles[0]"};
  all.insert(all.end(), parts.begin(), parts.end());
  expectInvalid([&] { w.addObstacle(def); }, all);
  EXPECT_EQ(w.obstacleCount(), 0);
  EXPECT_TRUE(w.obstaclePieces().empty());
}

void expectBadRobot(const RobotDef& def, const std::vector<std::string>& parts, const WorldDef& wd = {}) {
  World w(wd);
  std::vector<std::string> all = {"robot 0"};
  all.insert(all.end(), parts.begin(), parts.end());
  expectInvalid([&] { w.addRobot(def); }, all);
  EXPECT_EQ(w.robotCount(), 0);
}

std::vector<Vec2> regularPolygon(int n, double r = 1.0) {
  std::vector<Vec2> v;
  for (int k = 0; k < n; ++k) v.emplace_back(r * std::cos(2 * M_PI * k / n), r * std::sin(2 * M_PI * k / n));
  return v;
}

/// Returns a force, with its terms, from step `at` on (counted in the robot's own memory) for the
/// robot whose x is positive; zero otherwise.
class BadForce final : public ControllerWithMemory<BadForce, ClockMemory> {
 public:
  BadForce(int at, const Vec2& force, std::array<Vec2, 4> terms) : at_(at), force_(force), terms_(terms) {}
  Decision decide(const Perception& p, ClockMemory& memory) const {
    const int step = static_cast<int>(memory.time) + 1;
    memory.time += 1.0;
    Decision d;
    if (p.position.x() > 0.5 && step == at_) {
      d.force = force_;
      for (int k = 0; k < 4; ++k) d.terms[k] = terms_[k], d.weights[k] = 1;
    }
    return d;
  }
  std::vector<std::string> eventNames() const override { return {"bad"}; }
  std::vector<TermInfo> terms() const override { return paperTerms(); }

 private:
  int at_;
  Vec2 force_;
  std::array<Vec2, 4> terms_;
};

/// Eigen vectors are not zeroed by value-initialisation: spell the zeros out.
std::array<Vec2, 4> zeroTerms() { return {Vec2::Zero(), Vec2::Zero(), Vec2::Zero(), Vec2::Zero()}; }

RobotDef robotAt(double x, double y) {
  RobotDef r;
  r.position = Vec2(x, y);
  r.target = Vec2(50, 0);
  return r;
}

}  // namespace

TEST(Validation, BadPolygons) {
  expectBadObstacle(ObstacleDef::polygon({Vec2(0, 0), Vec2(1, 0)}), {"point"});
  expectBadObstacle(ObstacleDef::polygon(regularPolygon(9)), {"point"});
  expectBadObstacle(ObstacleDef::polygon({Vec2(0, 0), Vec2(1, 0), Vec2(2, 0)}), {"collinear"});
  expectBadObstacle(ObstacleDef::polygon({Vec2(0, 0), Vec2(1, 0), Vec2(2, 0), Vec2(1, 1)}), {"collinear"});
  expectBadObstacle(ObstacleDef::polygon({Vec2(0, 0), Vec2(0, 0), Vec2(1, 0), Vec2(0, 1)}), {"5 mm"});
  // Near-duplicate: (1, 1) → (0.997, 1.002) is 3.6 mm.
  expectBadObstacle(ObstacleDef::polygon({Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0.997, 1.002)}), {"5 mm"});
  // The closing edge counts too: (0.003, 0.003) → (0, 0) is 4.2 mm.
  expectBadObstacle(ObstacleDef::polygon({Vec2(0, 0), Vec2(1, 0), Vec2(0, 1), Vec2(0.003, 0.003)}), {"5 mm"});
  // A dart: reflex at (0.5, 1).
  expectBadObstacle(ObstacleDef::polygon({Vec2(0, 0), Vec2(2, 1), Vec2(0, 2), Vec2(0.5, 1)}), {"convex"});
  // A pentagram: every turn the same way, but it winds twice.
  {
    const auto p = regularPolygon(5, 2.0);
    expectBadObstacle(ObstacleDef::polygon({p[0], p[2], p[4], p[1], p[3]}), {"self-intersecting"});
  }
  expectBadObstacle(ObstacleDef::polygon({Vec2(0, 0), Vec2(1, 0), Vec2(kNaN, 1)}), {"finite"});
  expectBadObstacle(ObstacleDef::polygon({Vec2(0, 0), Vec2(kInf, 0), Vec2(0, 1)}), {"finite"});
}

// The messages name the point by its index as given (the scenario's points[i]), worked out by hand.
TEST(Validation, ShapeMessagesNameThePoints) {
  // A concave pentagon, counter-clockwise: the notch (2, 1) turns right between (4, 0) and (4, 2).
  expectBadObstacle(ObstacleDef::polygon({Vec2(0, 0), Vec2(4, 0), Vec2(2, 1), Vec2(4, 2), Vec2(0, 2)}),
                    {"the polygon is not convex (it turns the other way at points[2] (2, 1)): split it into convex polygons"});
  // The same notch clockwise: index 3 as written, not the reversed order's 1.
  expectBadObstacle(ObstacleDef::polygon({Vec2(0, 0), Vec2(0, 2), Vec2(4, 2), Vec2(2, 1), Vec2(4, 0)}),
                    {"turns the other way at points[3] (2, 1)"});
  // (1, 0) lies on the line from (0, 0) to (2, 0).
  expectBadObstacle(ObstacleDef::polygon({Vec2(0, 0), Vec2(1, 0), Vec2(2, 0), Vec2(1, 2)}),
                    {"points[1] (1, 0) is collinear with its neighbours points[0] and points[2]: remove it"});
  // 3 mm off the chord of 2 m: within the 5 mm that counts as collinear.
  expectBadObstacle(ObstacleDef::polygon({Vec2(0, 0), Vec2(1, -0.003), Vec2(2, 0), Vec2(1, 2)}),
                    {"points[1] (1, -0.003) is collinear"});
  // Non-adjacent points 4 mm apart (a sliver folded back): duplicates, although no edge is short.
  expectBadObstacle(ObstacleDef::polygon({Vec2(0, 0), Vec2(1, 0.002), Vec2(0, 0.004)}),
                    {"points[0] and points[2] are 0.004 m apart", "count as duplicates"});
  // The diagonals of the square cross at (1, 1).
  expectBadObstacle(ObstacleDef::polygon({Vec2(0, 0), Vec2(2, 2), Vec2(2, 0), Vec2(0, 2)}),
                    {"the polygon is self-intersecting: edge 0 crosses edge 2"});
  expectBadObstacle(ObstacleDef::polygon(regularPolygon(9)),
                    {"a polygon needs 3 to 8 points (got 9); Box2D allows at most 8, split larger shapes into several polygons"});
  expectBadObstacle(ObstacleDef::wall({Vec2(0, 0), Vec2(1, 0), Vec2(1.003, 0)}, 0.2),
                    {"points[1] and points[2] are 0.003 m apart; consecutive wall points must be at least 0.005 m apart"});
  expectBadObstacle(ObstacleDef::wall({Vec2(0, 0), Vec2(1, 0)}, 0.007),
                    {"thickness must be finite and at least 0.01 m (got 0.007)"});
  expectBadObstacle(ObstacleDef::circle(Vec2(0, 0), 0.004), {"radius must be finite and at least 0.005 m (got 0.004)"});
}

TEST(Validation, BowTieIsRejected) {
  World w;
  try {
    w.addObstacle(ObstacleDef::polygon({Vec2(0, 0), Vec2(1, 1), Vec2(1, 0), Vec2(0, 1)}));
    ADD_FAILURE() << "a bow-tie was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("obstacles[0]"), std::string::npos) << m;
    EXPECT_TRUE(m.find("convex") != std::string::npos || m.find("self-intersecting") != std::string::npos) << m;
  }
}

TEST(Validation, GoodPolygonsAreAccepted) {
  World w;
  // Either orientation, up to 8 points, an 8.5 mm chamfer edge.
  EXPECT_EQ(w.addObstacle(ObstacleDef::polygon({Vec2(0, 0), Vec2(0, 1), Vec2(1, 0)})), 0);
  EXPECT_EQ(w.addObstacle(ObstacleDef::polygon(regularPolygon(8))), 1);
  EXPECT_EQ(w.addObstacle(ObstacleDef::polygon({Vec2(0, 0), Vec2(1, 0), Vec2(1, 0.994), Vec2(0.994, 1), Vec2(0, 1)})), 2);
  EXPECT_EQ(w.obstaclePieces().size(), 3u);
}

TEST(Validation, BadCirclesBoxesAndWalls) {
  expectBadObstacle(ObstacleDef::circle(Vec2(0, 0), kInf), {"radius"});
  expectBadObstacle(ObstacleDef::circle(Vec2(0, 0), kNaN), {"radius"});
  expectBadObstacle(ObstacleDef::circle(Vec2(0, 0), -1.0), {"radius"});
  expectBadObstacle(ObstacleDef::circle(Vec2(0, 0), 0.0), {"radius"});
  expectBadObstacle(ObstacleDef::circle(Vec2(kNaN, 0), 1.0), {"finite"});
  expectBadObstacle(ObstacleDef::wall({Vec2(0, 0)}, 0.2), {"point"});
  expectBadObstacle(ObstacleDef::wall({}, 0.2), {"point"});
  expectBadObstacle(ObstacleDef::wall({Vec2(0, 0), Vec2(1, 0)}, 0.0), {"thickness"});
  expectBadObstacle(ObstacleDef::wall({Vec2(0, 0), Vec2(1, 0)}, -0.2), {"thickness"});
  expectBadObstacle(ObstacleDef::wall({Vec2(0, 0), Vec2(1, 0)}, kNaN), {"thickness"});
  expectBadObstacle(ObstacleDef::wall({Vec2(0, 0), Vec2(1, 0), Vec2(1, 0.001)}, 0.2), {"5 mm"});
  expectBadObstacle(ObstacleDef::wall({Vec2(0, 0), Vec2(kNaN, 0)}, 0.2), {"finite"});
  // The box factory validates its size itself (it cannot know the index: it names the box).
  expectInvalid([] { ObstacleDef::box(Vec2(0, 0), Vec2(0, 1), 0.0); }, {"box", "size"});
  expectInvalid([] { ObstacleDef::box(Vec2(0, 0), Vec2(0, 0), 0.0, "obstacles[4] (box)"); }, {"obstacles[4] (box)", "size"});
  expectInvalid([] { ObstacleDef::box(Vec2(0, 0), Vec2(1, kNaN), 0.0); }, {"box", "finite"});
}

TEST(Validation, MessagesNameTheRightIndexAndGivenName) {
  World w;
  w.addObstacle(ObstacleDef::circle(Vec2(0, 10), 1.0));
  expectInvalid([&] { w.addObstacle(ObstacleDef::circle(Vec2(0, 0), -1.0)); }, {"obstacles[1]", "radius"});
  expectInvalid([&] { w.addObstacle(ObstacleDef::circle(Vec2(0, 0), -1.0, "pillar")); }, {"pillar", "radius"});
  EXPECT_EQ(w.obstacleCount(), 1);
  w.addRobot(robotAt(0, 0));
  RobotDef bad = robotAt(3, 3);
  bad.radius = 0;
  expectInvalid([&] { w.addRobot(bad); }, {"robot 1", "radius"});
  EXPECT_EQ(w.robotCount(), 1);
  EXPECT_EQ(w.step(2), 2);  // the process and the world survive every rejection
}

TEST(Validation, BadRobots) {
  RobotDef r;
  r.position = Vec2(kNaN, 0);
  expectBadRobot(r, {"position"});
  r = RobotDef{};
  r.position = Vec2(0, kInf);
  expectBadRobot(r, {"position"});
  r = RobotDef{};
  r.velocity = Vec2(kNaN, 0);
  expectBadRobot(r, {"velocity"});
  r = RobotDef{};
  r.target = Vec2(kNaN, 0);
  expectBadRobot(r, {"target"});
  r = RobotDef{};
  r.radius = 0;
  expectBadRobot(r, {"radius"});
  r.radius = -0.25;
  expectBadRobot(r, {"radius"});
  r.radius = kNaN;
  expectBadRobot(r, {"radius"});
  r = RobotDef{};
  r.max_speed = 0;
  expectBadRobot(r, {"max_speed"});
  r.max_speed = kNaN;
  expectBadRobot(r, {"max_speed"});
  r = RobotDef{};
  r.vision_radius = 0;
  expectBadRobot(r, {"vision_radius"});
  r = RobotDef{};
  r.goal_radius = 0;
  expectBadRobot(r, {"goal_radius"});
  r = RobotDef{};
  r.rays = 2;
  expectBadRobot(r, {"rays"});
  r.rays = -1;
  expectBadRobot(r, {"rays"});
  r = RobotDef{};
  r.group = -1;
  expectBadRobot(r, {"group"});
  // max_speed·dt must stay below the radius: 10 m/s × 0.03 s = 0.3 m ≥ 0.25 m; and the equal case,
  // 2 m/s × 0.03 s = 0.06 m with a 0.06 m radius.
  r = RobotDef{};
  r.max_speed = 10;
  expectBadRobot(r, {"max_speed"});
  r = RobotDef{};
  r.radius = 0.06;
  expectBadRobot(r, {"max_speed"});
  r = RobotDef{};
  r.rays = 3;  // the minimum is fine
  World ok;
  EXPECT_EQ(ok.addRobot(r), 0);
}

TEST(Validation, BadWorldSettings) {
  auto bad = [](const WorldDef& d, const std::string& part) {
    expectInvalid([&] { World w(d); }, {part});
  };
  WorldDef d;
  d.dt = 0;
  bad(d, "dt");
  d.dt = -0.03;
  bad(d, "dt");
  d.dt = kNaN;
  bad(d, "dt");
  d.dt = kInf;
  bad(d, "dt");
  d = WorldDef{};
  d.threads = -1;
  bad(d, "threads");
  d = WorldDef{};
  d.record_every = -1;
  bad(d, "record_every");
  World w;
  EXPECT_THROW(w.setController(nullptr), std::invalid_argument);
}

TEST(Validation, CheckStartRejectsOverlaps) {
  {
    World w;
    w.addRobot(robotAt(0, 0));
    w.addRobot(robotAt(0.3, 0));  // 0.3 < 0.25 + 0.25
    expectInvalid([&] { w.checkStart(); }, {"robot 0", "robot 1", "overlap"});
  }
  {
    World w;
    w.addObstacle(ObstacleDef::box(Vec2(5, 0), Vec2(1, 1), 0.0));
    w.addRobot(robotAt(0, 0));
    w.addRobot(robotAt(5.6, 0));  // 0.1 m from the box face, radius 0.25
    expectInvalid([&] { w.checkStart(); }, {"robot 1", "obstacles[0]", "overlap"});
  }
  {
    World w;
    w.addObstacle(ObstacleDef::circle(Vec2(0, 0), 2.0, "pond"));
    w.addRobot(robotAt(0, 0));  // deep inside
    expectInvalid([&] { w.checkStart(); }, {"robot 0", "pond"});
  }
  {
    // Just apart (0.51 > 0.5), and clear of the obstacle: fine.
    World w;
    w.addObstacle(ObstacleDef::circle(Vec2(0, 3), 1.0));
    w.addRobot(robotAt(0, 0));
    w.addRobot(robotAt(0.51, 0));
    EXPECT_NO_THROW(w.checkStart());
  }
  {
    // Exactly two radii apart as a layout writes it: -0.9 - (-1.4) is 0.49999999999999994 in
    // double, which touches (within 1e-9 m) rather than overlaps.
    ASSERT_LT(-0.9 - (-1.4), 0.5);
    World w;
    w.addRobot(robotAt(-1.4, 0));
    w.addRobot(robotAt(-0.9, 0));
    EXPECT_NO_THROW(w.checkStart());
    w.addRobot(robotAt(-0.4 - 1e-6, 0));  // a micrometre closer than touching: an overlap
    expectInvalid([&] { w.checkStart(); }, {"robot 2", "robot 1", "overlap"});
  }
}

TEST(Validation, PerceptionOfOutOfRange) {
  World w;
  w.addRobot(robotAt(0, 0));
  EXPECT_THROW(w.perceptionOf(-1), std::out_of_range);
  EXPECT_THROW(w.perceptionOf(1), std::out_of_range);
}

// Debian's Box2D stores float32. kMaxCoordinate allows shapes up to 1e6 m, but at 5e5 m a float
// step is 3 cm: a 1 cm box that passes validation collapses to a degenerate polygon and Box2D's
// assertion aborts the whole process (SIGABRT) instead of an std::invalid_argument.
TEST(Validation, SmallShapeFarAwayIsRejectedNotAborted) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        WorldDef d;
        d.threads = 1;
        World w(d);
        try {
          w.addObstacle(ObstacleDef::box(Vec2(5e5, 5e5), Vec2(0.01, 0.01), 0.0));
        } catch (const std::invalid_argument&) {
        }
        std::exit(0);
      },
      ::testing::ExitedWithCode(0), "");
}

// A controller returning a non-finite force stops the step: std::runtime_error naming the robot,
// the step and the first non-finite term; nothing of the failed step is committed.
TEST(NanGuard, NonFiniteForceThrowsNamingRobotStepAndTerm) {
  World w;
  w.addRobot(robotAt(0, 0));
  w.addRobot(robotAt(2, 0));
  std::array<Vec2, 4> terms = zeroTerms();
  terms[int(PaperTerm::Group)] = Vec2(kNaN, 0);
  terms[int(PaperTerm::Damping)] = Vec2(kInf, 0);
  w.setController(std::make_shared<BadForce>(3, Vec2(kNaN, 0), terms));
  w.step(2);
  const std::vector<double> before(w.positions(), w.positions() + 4);
  try {
    w.step(5);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("robot 1"), std::string::npos) << m;
    EXPECT_NE(m.find("step 3"), std::string::npos) << m;
    EXPECT_NE(m.find("group"), std::string::npos) << m;
    EXPECT_EQ(m.find("damping"), std::string::npos) << m;  // the first non-finite term only
  }
  EXPECT_EQ(w.stepCount(), 2);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(w.positions()[k], before[k]);
  // The world survives: the next step (the controller's 4th call) is clean.
  EXPECT_EQ(w.step(1), 1);
  EXPECT_TRUE(std::isfinite(w.positions()[2]));
}

TEST(NanGuard, InfiniteForceWithFiniteTermsStillThrows) {
  World w;
  w.addRobot(robotAt(2, 0));
  w.setController(std::make_shared<BadForce>(1, Vec2(0, -kInf), zeroTerms()));
  try {
    w.step(1);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("robot 0"), std::string::npos) << m;
    EXPECT_NE(m.find("step 1"), std::string::npos) << m;
  }
}

// Only the total matters for the throw: a finite force with a NaN term is committed.
TEST(NanGuard, FiniteForceWithNonFiniteTermDoesNotThrow) {
  World w;
  w.addRobot(robotAt(2, 0));
  std::array<Vec2, 4> terms = zeroTerms();
  terms[int(PaperTerm::Obstacle)] = Vec2(kNaN, kNaN);
  w.setController(std::make_shared<BadForce>(1, Vec2(1, 0), terms));
  EXPECT_NO_THROW(w.step(1));
  EXPECT_NEAR(w.velocities()[0], 0.03, 1e-12);
}
