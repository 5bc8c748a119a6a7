#pragma once
/// @file batch_controller.hpp
/// A controller that decides for every robot at once, once per step (for example one call into
/// Python with the perceptions as arrays), instead of one decide() per robot.
#include <cstdint>
#include <vector>

#include "swarmnav/control/controller.hpp"
#include "swarmnav/control/perception.hpp"

namespace swarmnav {

/// Decides all robots' forces in one call. The world senses every robot first (in parallel),
/// then calls decideAll once from the stepping thread, then commits. The locality rule is the
/// implementation's to keep: force i must depend on perceptions[i] (and robot i's own memory) only.
class BatchController {
 public:
  virtual ~BatchController() = default;
  /// @param step the step being decided (0 for the first), @param time its start time, s
  /// @param perceptions robot i's record at index i, valid during the call only
  /// @param forces N entries to fill, robot i's force at index i, m/s²
  /// May throw; the step is then not committed (the world stays at its start state).
  virtual void decideAll(std::int64_t step, double time, Span<Perception> perceptions, Vec2* forces) = 0;
  /// The force terms its decisions carry: none by default (it reports the force alone).
  virtual std::vector<TermInfo> terms() const { return {}; }
};

}  // namespace swarmnav
