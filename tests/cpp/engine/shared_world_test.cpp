// One world held by several threads (SharedWorld, what the Python module hands out): a second
// stepper is refused with std::runtime_error while the first holds the role; reads of the
// recording, the perception records, the outcome and the memories from other threads during
// the steps are whole (frame count and buffer sizes agree) and leave the trajectory bit-identical
// to an undisturbed run; steppers that race for the role run, between them, exactly the steps
// that the undisturbed run needs for the same total. Also run under ThreadSanitizer
// (.ci/tsan.sh), where any data race fails the test.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "engine/shapes.hpp"
#include "engine/shared_world.hpp"
#include "engine/world.hpp"
#include "swarmnav/control/paper_controller.hpp"

using namespace swarmnav;

namespace {

WorldDef sceneDef() {
  WorldDef d;
  d.dt = 0.05;
  d.threads = 2;
  d.introspection = true;
  return d;
}

/// 48 robots on a 6×8 grid heading right, a wall of three boxes in the way.
void buildScene(World& w) {
  for (int k = 0; k < 3; ++k) w.addObstacle(ObstacleDef::box(Vec2(12.0, -4.0 + 4.0 * k), Vec2(1.0, 2.5), 0.0));
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 8; ++c) {
      RobotDef rd;
      rd.position = Vec2(0.8 * c, -2.0 + 0.8 * r);
      rd.target = Vec2(25.0, 0.0);
      rd.radius = 0.2;
      rd.max_speed = 1.5;
      rd.vision_radius = 3.0;
      rd.rays = 24;
      w.addRobot(rd);
    }
  }
  w.setController(std::make_shared<PaperController>());
}

struct Snapshot {
  std::vector<double> positions, velocities;
  std::vector<float> forces;
  std::int64_t steps = 0;
};

Snapshot snapshot(const World& w) {
  return {w.framePositions(), w.frameVelocities(), w.frameForces(), w.stepCount()};
}

/// The undisturbed run: one thread, `steps` steps one at a time.
Snapshot reference(std::int64_t steps) {
  World w(sceneDef());
  buildScene(w);
  for (std::int64_t k = 0; k < steps; ++k) w.step(1);
  return snapshot(w);
}

void expectSame(const Snapshot& a, const Snapshot& b) {
  ASSERT_EQ(a.steps, b.steps);
  ASSERT_EQ(a.positions.size(), b.positions.size());
  EXPECT_TRUE(a.positions == b.positions) << "positions differ";
  EXPECT_TRUE(a.velocities == b.velocities) << "velocities differ";
  EXPECT_TRUE(a.forces == b.forces) << "introspected forces differ";
}

TEST(SharedWorld, SecondStepperIsRefusedWhileTheFirstHoldsTheRole) {
  SharedWorld sw(sceneDef());
  sw.with([](World& w) { buildScene(w); });
  std::mutex m;
  std::condition_variable cv;
  bool holding = false, release = false;
  std::thread first([&] {
    SharedWorld::Stepper s(sw);
    s.chunk(3);
    std::unique_lock<std::mutex> lk(m);
    holding = true;
    cv.notify_all();
    cv.wait(lk, [&] { return release; });
  });
  {
    std::unique_lock<std::mutex> lk(m);
    cv.wait(lk, [&] { return holding; });
  }
  EXPECT_TRUE(sw.stepping());
  try {
    SharedWorld::Stepper second(sw);
    ADD_FAILURE() << "a second stepper was let in";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("another thread is stepping this world"), std::string::npos) << e.what();
  }
  {
    std::lock_guard<std::mutex> lk(m);
    release = true;
  }
  cv.notify_all();
  first.join();
  EXPECT_FALSE(sw.stepping());
  SharedWorld::Stepper again(sw);  // free once the first has returned
  EXPECT_EQ(again.chunk(2), 2);
  expectSame(sw.with([](World& w) { return snapshot(w); }), reference(5));
}

TEST(SharedWorld, ReadsDuringTheStepsAreWholeAndChangeNothing) {
  const std::int64_t steps = 160;
  SharedWorld sw(sceneDef());
  sw.with([](World& w) { buildScene(w); });
  std::atomic<bool> done{false};
  std::atomic<int> reads{0}, torn{0};
  auto reader = [&](int salt) {
    int i = salt;
    while (!done.load()) {
      sw.with([&](World& w) {
        const auto n = static_cast<std::size_t>(w.robotCount());
        const auto f = static_cast<std::size_t>(w.frameCount());
        if (w.framePositions().size() != f * n * 2 || w.frameVelocities().size() != f * n * 2 ||
            w.frameForces().size() != f * n * 2)
          ++torn;
        const Perception p = w.perceptionOf(i % static_cast<int>(n));
        if (p.neighbours.size > n) ++torn;
        (void)w.outcome();
        (void)w.memoriesOf<PaperMemory>();
      });
      i += 7;
      ++reads;
      std::this_thread::yield();
    }
  };
  std::thread r1(reader, 0), r2(reader, 3);
  {
    SharedWorld::Stepper s(sw);
    for (std::int64_t k = 0; k < steps; ++k) {
      s.chunk(1);
      // Halfway, let the readers in between two chunks (the 160 steps take some 0.1 s: on a busy
      // host the reader threads may not have run at all by the end), for 10 s at most.
      if (k == steps / 2)
        for (int wait = 0; wait < 10000 && reads.load() == 0; ++wait) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  done = true;
  r1.join();
  r2.join();
  EXPECT_GT(reads.load(), 0);
  EXPECT_EQ(torn.load(), 0);
  expectSame(sw.with([](World& w) { return snapshot(w); }), reference(steps));
}

TEST(SharedWorld, RacingSteppersRunExactlyTheStepsTheyReport) {
  SharedWorld sw(sceneDef());
  sw.with([](World& w) { buildScene(w); });
  std::atomic<std::int64_t> ran{0};
  std::atomic<int> refused{0};
  std::vector<std::thread> ts;
  for (int t = 0; t < 4; ++t) {
    ts.emplace_back([&, t] {
      for (int k = 0; k < 15; ++k) {
        try {
          SharedWorld::Stepper s(sw);
          ran += s.chunk(1 + (t + k) % 3);
        } catch (const std::runtime_error&) {
          ++refused;
        }
        std::this_thread::yield();
      }
    });
  }
  for (auto& t : ts) t.join();
  const std::int64_t total = ran.load();
  ASSERT_GT(total, 0);
  // How the steps were sliced between threads does not matter: a slice of k steps is k steps.
  expectSame(sw.with([](World& w) { return snapshot(w); }), reference(total));
  (void)refused.load();
}

}  // namespace
