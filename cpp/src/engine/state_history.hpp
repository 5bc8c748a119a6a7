#pragma once
// The last few states of every robot, so that sensing with latency k can report where a neighbour
// was k steps ago. A ring of depth + 1 frames: the newest is the state now.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "swarmnav/vec2.hpp"

namespace swarmnav {

class StateHistory {
 public:
  /// Starts the history at the start state (pos and vel row-major N×2); keeps up to `depth` past steps.
  void reset(int robots, int depth, const double* pos, const double* vel) {
    n_ = robots;
    depth_ = std::max(depth, 0);
    frames_ = 1;
    newest_ = 0;
    pos_.assign(static_cast<std::size_t>(depth_ + 1) * 2 * n_, 0.0);
    vel_.assign(pos_.size(), 0.0);
    std::copy(pos, pos + 2 * n_, pos_.begin());
    std::copy(vel, vel + 2 * n_, vel_.begin());
  }
  /// Appends the state of the next step, forgetting the oldest when the ring is full.
  void push(const double* pos, const double* vel) {
    if (depth_ == 0) {
      std::copy(pos, pos + 2 * n_, pos_.begin());
      std::copy(vel, vel + 2 * n_, vel_.begin());
      return;
    }
    newest_ = (newest_ + 1) % (depth_ + 1);
    frames_ = std::min(frames_ + 1, depth_ + 1);
    std::copy(pos, pos + 2 * n_, pos_.begin() + slot(0));
    std::copy(vel, vel + 2 * n_, vel_.begin() + slot(0));
  }
  /// Robot j's position `lag` steps before the newest state; before the start it is the start.
  Vec2 position(int lag, int j) const {
    const std::size_t s = slot(lag) + 2 * static_cast<std::size_t>(j);
    return Vec2(pos_[s], pos_[s + 1]);
  }
  /// Robot j's velocity `lag` steps before the newest state.
  Vec2 velocity(int lag, int j) const {
    const std::size_t s = slot(lag) + 2 * static_cast<std::size_t>(j);
    return Vec2(vel_[s], vel_[s + 1]);
  }
  int depth() const { return depth_; }

 private:
  std::size_t slot(int lag) const {
    const int back = std::min(std::max(lag, 0), frames_ - 1);
    const int f = (newest_ - back + (depth_ + 1)) % (depth_ + 1);
    return static_cast<std::size_t>(f) * 2 * n_;
  }
  int n_ = 0, depth_ = 0, frames_ = 0, newest_ = 0;
  std::vector<double> pos_, vel_;
};

}  // namespace swarmnav
