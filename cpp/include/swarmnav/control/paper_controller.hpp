#pragma once
/// @file paper_controller.hpp
/// The controller of the paper (eq. 1): u = α·u_target + β·u_group + γ·u_obstacle − δ·u_damping,
/// with α β γ δ from the event-driven priority system.
#include "swarmnav/control/controller.hpp"
#include "swarmnav/control/controller_params.hpp"

namespace swarmnav {

/// The paper's controller; every part can be switched off through ControllerParams.
class PaperController final : public Controller {
 public:
  explicit PaperController(const ControllerParams& params = {});
  Decision decide(const Perception& perception, RobotMemory& memory) const override;
  std::vector<std::string> eventNames() const override;
  const ControllerParams& params() const { return params_; }

 private:
  ControllerParams params_;
};

}  // namespace swarmnav
