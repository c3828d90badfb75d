#pragma once
// The six reward terms of SPEC section 5: the columns of StepResult::reward_terms for this env
// (spa::core only knows that an env may report its reward's unweighted terms, not which).

#include <array>
#include <string_view>

namespace spa {

/// In this order in every array of terms.
enum RewardTerm : int { kTrans = 0, kFlock, kCol, kCross, kStep, kStab, kNumRewardTerms };

/// Names of the reward terms, indexed by RewardTerm ("trans", "flock", ...).
inline const std::array<std::string_view, kNumRewardTerms>& reward_term_names() {
  static const std::array<std::string_view, kNumRewardTerms> names = {"trans", "flock", "col",
                                                                      "cross", "step",  "stab"};
  return names;
}

}  // namespace spa
