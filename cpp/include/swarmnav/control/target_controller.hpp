#pragma once
/// @file target_controller.hpp
/// The simplest controller: the paper's target term alone (eq. 2) with damping. A sanity baseline,
/// registered as kind "target_only".
#include "swarmnav/control/controller.hpp"

namespace swarmnav {

/// u = sat(q_target − q, u_max) − δ·p; ignores neighbours and obstacles.
class TargetController final : public ControllerWithMemory<TargetController, ClockMemory> {
 public:
  explicit TargetController(double u_max = 10.0, double damping = 0.5)
      : u_max_(u_max), damping_(damping) {}
  Decision decide(const Perception& perception, ClockMemory& memory) const;
  /// The paper's four-term layout, group and obstacle always zero (a paper recording without them).
  std::vector<TermInfo> terms() const override;
  std::vector<std::string> eventNames() const override { return {"target_only"}; }

 private:
  double u_max_, damping_;
};

}  // namespace swarmnav
