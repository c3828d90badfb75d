#include "spa/flocking/flocking_spec.hpp"

#include <string>

namespace spa {

const char* outcome_name(Outcome outcome) {
  switch (outcome) {
    case Outcome::kRunning: return "running";
    case Outcome::kSuccess: return "success";
    case Outcome::kCollision: return "collision";
    case Outcome::kCrossing: return "crossing";
    case Outcome::kTimeout: return "timeout";
  }
  return "unknown";
}

namespace {

EpisodeSpec make_spec() {
  EpisodeSpec s;
  for (int k = 0; k <= static_cast<int>(Outcome::kTimeout); ++k)
    s.outcomes.emplace_back(outcome_name(static_cast<Outcome>(k)));
  s.success_outcome = static_cast<int>(Outcome::kSuccess);
  for (const auto& name : reward_term_names()) s.reward_terms.emplace_back(name);
  s.info = {{"flock_distance", InfoSpec::Reduce::kMeanOverAgentSteps},
            {"force", InfoSpec::Reduce::kSumOverAgentSteps}};
  using Of = MetricSpec::Of;
  using Better = MetricSpec::Better;
  // fewer steps or less force is no merit of its own (a run that crashes early has both)
  s.metrics = {{"success_rate", Of::kOutcomeRate, static_cast<int>(Outcome::kSuccess), Better::kHigher},
               {"collision_rate", Of::kOutcomeRate, static_cast<int>(Outcome::kCollision), Better::kLower},
               {"crossing_rate", Of::kOutcomeRate, static_cast<int>(Outcome::kCrossing), Better::kLower},
               {"reward", Of::kReturn, 0, Better::kHigher},
               {"flock_distance", Of::kInfo, kInfoFlockDistance, Better::kLower},
               {"time_steps", Of::kLength, 0, Better::kNeither},
               {"force", Of::kInfo, kInfoForce, Better::kNeither}};
  s.validate();
  return s;
}

}  // namespace

const EpisodeSpec& flocking_episode_spec() {
  static const EpisodeSpec spec = make_spec();
  return spec;
}

}  // namespace spa
