#include "thread_pool.hpp"

#include <algorithm>
#include <chrono>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define SWARMNAV_PAUSE() _mm_pause()
#else
#define SWARMNAV_PAUSE() std::this_thread::yield()
#endif

namespace swarmnav {
namespace {

/// Spins until done() or about `micros` µs have passed; returns done().
template <class F>
bool spinFor(F&& done, int micros) {
  using Clock = std::chrono::steady_clock;
  const auto until = Clock::now() + std::chrono::microseconds(micros);
  for (int k = 0;; ++k) {
    if (done()) return true;
    SWARMNAV_PAUSE();
    if ((k & 63) == 63 && Clock::now() > until) return done();
  }
}

constexpr int kSpinMicros = 100;

}  // namespace

ThreadPool::ThreadPool(int threads) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  for (int t = 1; t < threads; ++t) workers_.emplace_back([this] { workerLoop(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_.store(true);
  }
  wake_.notify_all();
  for (auto& w : workers_) w.join();
}

void ThreadPool::runChunks() {
  for (;;) {
    const std::int64_t begin = next_.fetch_add(chunk_);
    if (begin >= n_) return;
    const std::int64_t end = std::min(n_, begin + chunk_);
    try {
      (*body_)(begin, end);
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex_);
      if (!error_ || begin < error_begin_) {
        error_ = std::current_exception();
        error_begin_ = begin;
      }
    }
  }
}

void ThreadPool::workerLoop() {
  std::uint64_t seen = 0;
  for (;;) {
    // A new phase usually follows within microseconds: spin first, then sleep.
    spinFor([&] { return stop_.load(std::memory_order_relaxed) || generation_.load(std::memory_order_acquire) != seen; },
            kSpinMicros);
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stop_.load() || generation_.load() != seen; });
      if (stop_.load()) return;
      seen = generation_.load();
    }
    runChunks();
    if (busy_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      std::lock_guard<std::mutex> lock(mutex_);  // the caller may be about to wait: no lost wake-up
      done_.notify_one();
    }
  }
}

void ThreadPool::parallelFor(std::int64_t n, const std::function<void(std::int64_t, std::int64_t)>& body,
                             std::int64_t grain) {
  if (n <= 0) return;
  error_ = nullptr;
  grain = std::max<std::int64_t>(1, grain);
  if (workers_.empty() || n <= grain) {
    body(0, n);
    return;
  }
  body_ = &body;
  n_ = n;
  // Several chunks per thread balance uneven robots (crowds, walls) without tiny tasks.
  chunk_ = std::max<std::int64_t>(grain, n / (static_cast<std::int64_t>(size()) * 8));
  next_.store(0);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    busy_.store(static_cast<int>(workers_.size()));
    generation_.fetch_add(1, std::memory_order_release);
  }
  wake_.notify_all();
  runChunks();
  if (!spinFor([&] { return busy_.load(std::memory_order_acquire) == 0; }, kSpinMicros)) {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return busy_.load() == 0; });
  }
  body_ = nullptr;
  if (error_) std::rethrow_exception(error_);
}

}  // namespace swarmnav
