#include "engine/thread_pool.hpp"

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
    if ((k & 15) == 15 && Clock::now() > until) return done();
  }
}

constexpr int kSpinMicros = 200;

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

void ThreadPool::runChunks(std::uint64_t gen, bool from_back) {
  std::uint64_t s = state_.load(std::memory_order_acquire);
  for (;;) {
    if (generationOf(s) != gen) return;                // a later loop: not ours
    const std::uint64_t front = s & kMask, back = (s >> kCountBits) & kMask;
    if (front >= back) return;                         // all claimed
    // The front's claim adds one to front; the back's takes one off back.
    const std::uint64_t claimed = from_back ? s - (std::uint64_t{1} << kCountBits) : s + 1;
    if (!state_.compare_exchange_weak(s, claimed, std::memory_order_acq_rel, std::memory_order_acquire)) continue;
    const std::uint64_t next = from_back ? back - 1 : front;
    // The loop's shape is read once the claim is ours (the claim orders it after the caller's
    // writes), and never after completed_ is bumped: the caller may then start the next loop.
    const std::int64_t chunk = chunk_, n = n_, chunks = chunks_;
    const std::int64_t begin = static_cast<std::int64_t>(next) * chunk;
    const std::int64_t end = std::min(n, begin + chunk);
    try {
      (*body_)(begin, end);
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex_);
      if (!error_ || begin < error_begin_) {
        error_ = std::current_exception();
        error_begin_ = begin;
      }
    }
    if (completed_.fetch_add(1, std::memory_order_acq_rel) + 1 == chunks) {
      std::lock_guard<std::mutex> lock(mutex_);  // the caller may be about to sleep: no lost wake-up
      done_.notify_all();
    }
    s = state_.load(std::memory_order_acquire);
  }
}

void ThreadPool::workerLoop() {
  std::uint64_t seen = 0;
  for (;;) {
    auto fresh = [&] { return stop_.load(std::memory_order_relaxed) || generationOf(state_.load(std::memory_order_acquire)) != seen; };
    // A new loop usually follows within microseconds: spin first, then sleep.
    if (!spinFor(fresh, kSpinMicros)) {
      std::unique_lock<std::mutex> lock(mutex_);
      sleepers_.fetch_add(1);
      wake_.wait(lock, fresh);
      sleepers_.fetch_sub(1);
    }
    if (stop_.load()) return;
    seen = generationOf(state_.load(std::memory_order_acquire));
    runChunks(seen, true);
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
  // Several chunks per thread balance uneven robots (crowds, walls) without tiny tasks.
  chunk_ = std::max<std::int64_t>(grain, n / (static_cast<std::int64_t>(size()) * 8));
  chunk_ = std::max<std::int64_t>(chunk_, (n + static_cast<std::int64_t>(kMask) - 1) / static_cast<std::int64_t>(kMask));
  body_ = &body;
  n_ = n;
  chunks_ = (n + chunk_ - 1) / chunk_;
  completed_.store(0, std::memory_order_relaxed);
  const std::uint64_t gen = (generationOf(state_.load()) + 1) & ((std::uint64_t{1} << 24) - 1);
  // seq_cst: a worker about to sleep either sees this loop or is counted in sleepers_ below.
  state_.store((gen << (2 * kCountBits)) | (static_cast<std::uint64_t>(chunks_) << kCountBits));
  if (sleepers_.load() > 0) {
    std::lock_guard<std::mutex> lock(mutex_);
    wake_.notify_all();
  }
  runChunks(gen, false);
  auto finished = [&] { return completed_.load(std::memory_order_acquire) == chunks_; };
  if (!spinFor(finished, kSpinMicros)) {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, finished);
  }
  body_ = nullptr;
  if (error_) std::rethrow_exception(error_);
}

}  // namespace swarmnav
