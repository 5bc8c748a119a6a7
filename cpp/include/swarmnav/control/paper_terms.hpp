#pragma once
/// @file paper_terms.hpp
/// The paper's term table (eq. 1: u = α·target + β·group + γ·obstacle − δ·damping). The
/// comparison kinds keep this layout, so that their recordings line up with the paper's term by
/// term (a term a kind does not have stays zero with weight 0).
#include <vector>

#include "swarmnav/control/controller.hpp"

namespace swarmnav {

/// Indices into paperTerms() (Decision::terms and Decision::weights: α β γ δ).
enum class PaperTerm : int { Target = 0, Group = 1, Obstacle = 2, Damping = 3 };

inline std::vector<TermInfo> paperTerms() {
  return {{"target", 1.0}, {"group", 1.0}, {"obstacle", 1.0}, {"damping", -1.0}};
}

}  // namespace swarmnav
