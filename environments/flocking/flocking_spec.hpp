#pragma once
// What the flocking env reports besides observations and rewards (SPEC sections 5 and 8): its
// outcomes, the six reward terms, its per-step info (d_f and F) and the paper's seven metrics.
// spa::core knows none of these by name; it reads them through flocking_episode_spec().

#include <array>
#include <cstdint>
#include <string_view>

#include "spa/core/types.hpp"

namespace spa {

/// How a flocking episode stands after a step: the codes of StepResult::outcome. Success,
/// collision and crossing terminate (no bootstrap); timeout truncates (the critic bootstraps).
enum class Outcome : std::uint8_t { kRunning = 0, kSuccess, kCollision, kCrossing, kTimeout };

/// "running", "success", "collision", "crossing", "timeout": the names in CSV files and docs.
const char* outcome_name(Outcome outcome);

/// The reward terms, in this order in every array of terms.
enum RewardTerm : int { kTrans = 0, kFlock, kCol, kCross, kStep, kStab, kNumRewardTerms };

/// Names of the reward terms, indexed by RewardTerm ("trans", "flock", ...).
inline const std::array<std::string_view, kNumRewardTerms>& reward_term_names() {
  static const std::array<std::string_view, kNumRewardTerms> names = {"trans", "flock", "col",
                                                                      "cross", "step",  "stab"};
  return names;
}

/// The columns of StepResult::info: d_f after the move (units) and the applied force magnitude F
/// (units/step^2), per agent.
enum InfoColumn : int { kInfoFlockDistance = 0, kInfoForce, kNumInfoColumns };

/// The spec every FlockingEnv returns: the outcomes above (success counts for training progress),
/// the reward terms, the info columns (flock_distance averaged over an episode's steps and agents,
/// force summed over them) and the paper's seven metrics in its table order: success_rate,
/// collision_rate, crossing_rate, reward, flock_distance, time_steps, force.
const EpisodeSpec& flocking_episode_spec();

}  // namespace spa
