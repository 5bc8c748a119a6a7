#pragma once
/// A World that several threads may hold at once (the Python module hands one world to any
/// Python thread): one thread steps it at a time, and every other call waits for the end of
/// the current chunk of steps, so it reads a committed state and never changes the result.
#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <utility>

#include "engine/world.hpp"

namespace swarmnav {

class SharedWorld {
 public:
  explicit SharedWorld(const WorldDef& def = {}) : world_(def) {}
  SharedWorld(const SharedWorld&) = delete;
  SharedWorld& operator=(const SharedWorld&) = delete;

  /// The stepper role, held for a whole step(n) call. A second thread that asks for it while
  /// it is held gets std::runtime_error at once (two steppers cannot both be right about
  /// which step comes next, and Box2D's world is not thread-safe).
  class Stepper {
   public:
    explicit Stepper(SharedWorld& sw) : sw_(sw) {
      if (sw_.stepping_.exchange(true, std::memory_order_acq_rel))
        throw std::runtime_error(
            "World.step: another thread is stepping this world; step a world from one thread at a "
            "time (reading it from other threads is safe)");
    }
    ~Stepper() { sw_.stepping_.store(false, std::memory_order_release); }
    Stepper(const Stepper&) = delete;
    Stepper& operator=(const Stepper&) = delete;

    /// Runs up to n steps under the lock (World::step's contract); readers wait until it returns.
    std::int64_t chunk(std::int64_t n, const std::function<bool()>& keep_going = {}) {
      std::lock_guard<std::recursive_mutex> lock(sw_.mutex_);
      return sw_.world_.step(n, keep_going);
    }

   private:
    SharedWorld& sw_;
  };

  /// Runs f(world) with the world to itself (between two chunks of a stepper).
  template <class F>
  decltype(auto) with(F&& f) {
    std::lock_guard<std::recursive_mutex> lock(mutex_);
    return std::forward<F>(f)(world_);
  }

  /// The lock itself, for callers that must wait for it in their own way (the bindings release
  /// Python's lock while they wait). Recursive: a read may run inside another read.
  std::recursive_mutex& mutex() { return mutex_; }
  /// The world; touch it only while holding mutex() (or from the one thread that owns it).
  World& unlocked() { return world_; }
  bool stepping() const { return stepping_.load(std::memory_order_acquire); }

 private:
  World world_;
  std::recursive_mutex mutex_;
  std::atomic<bool> stepping_{false};
};

}  // namespace swarmnav
