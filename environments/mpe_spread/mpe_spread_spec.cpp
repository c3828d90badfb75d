#include "spa/mpe_spread/mpe_spread_spec.hpp"

namespace spa {

const char* spread_outcome_name(SpreadOutcome outcome) {
  switch (outcome) {
    case SpreadOutcome::kRunning: return "running";
    case SpreadOutcome::kCovered: return "covered";
    case SpreadOutcome::kUncovered: return "uncovered";
  }
  return "unknown";
}

namespace {

EpisodeSpec make_spec() {
  EpisodeSpec s;
  for (int k = 0; k <= static_cast<int>(SpreadOutcome::kUncovered); ++k)
    s.outcomes.emplace_back(spread_outcome_name(static_cast<SpreadOutcome>(k)));
  s.success_outcome = static_cast<int>(SpreadOutcome::kCovered);
  for (const auto& name : spread_reward_term_names()) s.reward_terms.emplace_back(name);
  s.info = {{"collisions", InfoSpec::Reduce::kSumOverAgentSteps},
            {"min_distance_sum", InfoSpec::Reduce::kMeanOverAgentSteps}};
  using Of = MetricSpec::Of;
  using Better = MetricSpec::Better;
  s.metrics = {{"coverage_rate", Of::kOutcomeRate, static_cast<int>(SpreadOutcome::kCovered), Better::kHigher},
               {"return", Of::kReturn, 0, Better::kHigher},
               {"collisions", Of::kInfo, kSpreadCollisions, Better::kLower},
               {"min_distance_sum", Of::kInfo, kSpreadMinDistanceSum, Better::kLower}};
  s.validate();
  return s;
}

}  // namespace

const EpisodeSpec& mpe_spread_episode_spec() {
  static const EpisodeSpec spec = make_spec();
  return spec;
}

}  // namespace spa
