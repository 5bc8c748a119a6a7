// The pool's loops: every index exactly once whatever the threads, the chunks split between the
// caller (from the front) and the workers (from the back), and the lowest chunk's exception.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "engine/thread_pool.hpp"

namespace swarmnav {
namespace {

TEST(ThreadPool, EveryIndexRunsExactlyOnceLoopAfterLoop) {
  // Many short loops in a row (the generations turn over; workers spin, sleep and wake) with
  // sizes round the chunk boundaries.
  for (int threads : {1, 2, 4}) {
    ThreadPool pool(threads);
    for (int loop = 0; loop < 600; ++loop) {
      const std::int64_t n = 1 + (loop * 37) % 301, grain = 1 + loop % 7;
      std::vector<std::atomic<int>> seen(static_cast<std::size_t>(n));
      for (auto& s : seen) s = 0;
      pool.parallelFor(
          n,
          [&](std::int64_t b, std::int64_t e) {
            ASSERT_LE(0, b);
            ASSERT_LT(b, e);
            ASSERT_LE(e, n);
            for (std::int64_t i = b; i < e; ++i) seen[static_cast<std::size_t>(i)]++;
          },
          grain);
      for (std::int64_t i = 0; i < n; ++i)
        ASSERT_EQ(seen[static_cast<std::size_t>(i)], 1) << threads << " threads, loop " << loop << ", index " << i;
    }
  }
}

TEST(ThreadPool, TheCallerTakesTheFrontAndAWorkerTheBack) {
  // Two threads, 64 indices in chunks of 4, each chunk ~0.2 ms: the caller claims from index 0
  // upwards, the worker from 63 downwards, until they meet. So the caller's indices are a prefix
  // and the worker's the rest, whoever got the core first (either may have taken them all).
  ThreadPool pool(2);
  for (int loop = 0; loop < 5; ++loop) {
    std::vector<std::thread::id> by(64);
    const std::thread::id caller = std::this_thread::get_id();
    pool.parallelFor(
        64,
        [&](std::int64_t b, std::int64_t e) {
          for (std::int64_t i = b; i < e; ++i) by[static_cast<std::size_t>(i)] = std::this_thread::get_id();
          std::this_thread::sleep_for(std::chrono::microseconds(200));
        },
        1);
    std::size_t k = 0;
    while (k < by.size() && by[k] == caller) ++k;
    for (std::size_t j = k; j < by.size(); ++j) ASSERT_NE(by[j], caller) << "loop " << loop << ", chunk " << j;
    std::set<std::thread::id> workers(by.begin() + static_cast<std::ptrdiff_t>(k), by.end());
    ASSERT_LE(workers.size(), 1u);
  }
}

TEST(ThreadPool, TheLowestChunksExceptionIsRethrown) {
  ThreadPool pool(2);
  for (int loop = 0; loop < 20; ++loop) {
    try {
      pool.parallelFor(
          100,
          [&](std::int64_t b, std::int64_t e) {  // fails at index 33 and at every index from 50
            for (std::int64_t i = b; i < e; ++i)
              if (i == 33 || i >= 50) throw std::runtime_error(std::to_string(i));
          },
          1);
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "33");  // the chunk holding 33, whichever thread failed first
    }
  }
  // And the pool still works after it.
  std::atomic<std::int64_t> sum{0};
  pool.parallelFor(1000, [&](std::int64_t b, std::int64_t e) {
    for (std::int64_t i = b; i < e; ++i) sum += i;
  });
  EXPECT_EQ(sum.load(), 999 * 1000 / 2);
}

}  // namespace
}  // namespace swarmnav
