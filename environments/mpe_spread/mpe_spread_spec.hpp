#pragma once
// What the MPE spread env reports besides observations and rewards: its outcomes (whether every
// landmark is covered when the episode ends), the two unweighted reward terms, its per-step info
// (collisions, the summed minimum distance: MPE2's benchmark_data) and its evaluation table.

#include <array>
#include <cstdint>
#include <string_view>

#include "spa/core/types.hpp"

namespace spa {

/// How a spread episode stands after a step: the codes of StepResult::outcome. The last step
/// (max_cycles) truncates with covered or uncovered; under env.terminate_on_success an earlier
/// step on which every landmark is covered terminates with covered.
enum class SpreadOutcome : std::uint8_t { kRunning = 0, kCovered, kUncovered };

/// "running", "covered", "uncovered": the names in CSV files and docs.
const char* spread_outcome_name(SpreadOutcome outcome);

/// The reward terms, in this order in every array of terms: the global (coverage) reward, minus
/// the sum over landmarks of the nearest agent's distance, the same for every agent; the local
/// (collision) reward, minus the number of other agents overlapping this one (0 under
/// env.collision_penalty = false). The reward is global (1 - local_ratio) + local local_ratio.
enum SpreadRewardTerm : int { kSpreadGlobal = 0, kSpreadLocal, kNumSpreadRewardTerms };

/// Names of the reward terms, indexed by SpreadRewardTerm ("global", "local").
inline const std::array<std::string_view, kNumSpreadRewardTerms>& spread_reward_term_names() {
  static const std::array<std::string_view, kNumSpreadRewardTerms> names = {"global", "local"};
  return names;
}

/// The columns of StepResult::info, per agent, after the move:
/// - collisions: half the number of other agents whose disc overlaps this agent's (centre
///   distance < 2 agent_size, MPE2's is_collision; half MPE2's benchmark count), so that the sum
///   over an episode's agents and steps counts each overlapping pair once per step it overlaps:
///   the collisions of an episode;
/// - min_distance_sum: the sum over landmarks of the nearest agent's distance (minus the global
///   term; MPE2's benchmark min_dists), the same for every agent, so that the mean over agents
///   and steps is its mean over the episode's steps.
enum SpreadInfoColumn : int { kSpreadCollisions = 0, kSpreadMinDistanceSum, kNumSpreadInfoColumns };

/// The spec every MpeSpreadEnv returns: the outcomes above (covered counts for training
/// progress), the reward terms, the info columns (collisions summed over an episode's
/// agent-steps, min_distance_sum averaged over them) and the metrics in this order:
/// coverage_rate (the rate of covered), return, collisions (per episode), min_distance_sum (the
/// episode's mean).
const EpisodeSpec& mpe_spread_episode_spec();

}  // namespace spa
