#pragma once
// A fixed-size pool for data-parallel loops over robots. Work is split into chunks claimed from
// an atomic counter; each index is computed by exactly one thread with no shared writes, so the
// result never depends on the number of threads or on who took which chunk.
//
// The caller claims chunks from the front, the workers from the back, until they meet: a loop
// over the same robots step after step then gives each robot to the same thread nearly every
// time, and its memory stays in that core's cache instead of moving between cores each step.
//
// The caller works too, and a loop ends when its chunks are done, not when every worker has
// checked in: a worker the host has not scheduled yet (a busy machine) delays nothing, and if it
// wakes late it finds the loop's chunks gone (claims carry the loop's generation) and goes back
// to waiting. Waiting threads spin briefly before they sleep: a step has several short parallel
// phases, and a condition-variable wake-up costs more than a small phase.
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
  // The loop in progress, packed in one word: generation (24 bits), the end of the chunks claimed
  // from the back (20 bits: chunks [back, count) are taken) and the next chunk from the front
  // (20 bits: chunks [0, front) are taken). Chunks are left while front < back. A claim succeeds
  // only for the current generation.
  static constexpr int kCountBits = 20;
  static constexpr std::uint64_t kMask = (std::uint64_t{1} << kCountBits) - 1;
  static std::uint64_t generationOf(std::uint64_t s) { return s >> (2 * kCountBits); }

  void workerLoop();
  /// Claims and runs chunks of generation `gen` until none is left: from the front (the caller)
  /// or from the back (the workers).
  void runChunks(std::uint64_t gen, bool from_back);

  std::vector<std::thread> workers_;
  std::atomic<std::uint64_t> state_{0};
  std::atomic<std::int64_t> completed_{0};  // chunks of the current loop done
  std::atomic<bool> stop_{false};
  std::atomic<int> sleepers_{0};
  std::mutex mutex_;
  std::condition_variable wake_, done_;

  // The current loop's parameters: written before its generation is published, read only after
  // a successful claim of that generation.
  const std::function<void(std::int64_t, std::int64_t)>* body_ = nullptr;
  std::int64_t n_ = 0, chunk_ = 1, chunks_ = 0;
  std::mutex error_mutex_;
  std::exception_ptr error_;
  std::int64_t error_begin_ = 0;
};

}  // namespace swarmnav
