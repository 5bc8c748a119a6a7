#pragma once
/// @file paper_controller.hpp
/// The controller of the paper (eq. 1): u = α·u_target + β·u_group + γ·u_obstacle − δ·u_damping,
/// with α β γ δ from the event-driven priority system. Registered as kind "paper".
#include <string>
#include <vector>

#include "swarmnav/control/clustering.hpp"
#include "swarmnav/control/controller.hpp"
#include "swarmnav/control/controller_params.hpp"
#include "swarmnav/control/paper_memory.hpp"
#include "swarmnav/control/paper_terms.hpp"

namespace swarmnav {

/// The paper's controller; every part can be switched off through ControllerParams.
class PaperController final : public ControllerWithMemory<PaperController, PaperMemory> {
 public:
  explicit PaperController(const ControllerParams& params = {});
  /// One robot's decision from its perception; advances its memory.
  Decision decide(const Perception& perception, PaperMemory& memory) const;
  std::vector<std::string> eventNames() const override;
  /// target, group, obstacle, damping (the last with sign −1: eq. 1), weights α β γ δ.
  std::vector<TermInfo> terms() const override;
  /// The virtual obstacles decide() works with: the clustered ray hits (every hit its own
  /// obstacle when clustering is off).
  void virtualObstacles(const Perception& perception, std::vector<VirtualObstacle>& out) const;
  const ControllerParams& params() const { return params_; }

 private:
  ControllerParams params_;
};

}  // namespace swarmnav
