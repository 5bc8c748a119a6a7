#pragma once
// A fixed-size pool for data-parallel loops over robots. Work is split into chunks taken from an
// atomic counter; each index is computed by exactly one thread with no shared writes, so the
// result never depends on the number of threads or on who took which chunk.
// Waiting threads spin briefly before they sleep: a step has several short parallel phases, and
// a condition-variable wake-up costs more than a small phase.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace swarmnav {

class ThreadPool {
 public:
  /// threads = total threads including the caller; 0 = hardware concurrency.
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }

  /// Calls body(begin, end) over [0, n) in chunks of at least `grain` indices, on all threads;
  /// returns when all are done. Runs on the caller alone when n ≤ grain.
  /// If bodies throw, rethrows the exception of the lowest chunk (deterministic).
  void parallelFor(std::int64_t n, const std::function<void(std::int64_t, std::int64_t)>& body,
                   std::int64_t grain = 32);

 private:
  void workerLoop();
  void runChunks();

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<int> busy_{0};
  std::atomic<bool> stop_{false};

  const std::function<void(std::int64_t, std::int64_t)>* body_ = nullptr;
  std::int64_t n_ = 0, chunk_ = 1;
  std::atomic<std::int64_t> next_{0};
  std::mutex error_mutex_;
  std::exception_ptr error_;
  std::int64_t error_begin_ = 0;
};

}  // namespace swarmnav
