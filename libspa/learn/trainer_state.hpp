#pragma once
// Everything of a training run that evolves, apart from the networks and the replay buffer: the
// trainer's part of a checkpoint ("state.json"), as one plain struct and its JSON form. No torch.

#include <cstdint>
#include <deque>
#include <string>
#include <utility>
#include <vector>

#include "spa/core/config_io.hpp"
#include "spa/core/evaluator.hpp"
#include "spa/core/rng.hpp"

namespace spa {

/// Where a run is: RL trains; BC collects mu's episodes, then fits; both end done.
enum class TrainPhase { kTrain, kCollect, kFit, kDone };

/// "train", "collect", "fit", "done" (the names in checkpoints and progress lines).
const char* phase_name(TrainPhase phase);
/// The inverse; std::invalid_argument naming the value otherwise.
TrainPhase phase_from_name(const std::string& name);

/// What the episode in progress adds up for its train.csv row (BC fit: the regression loss of
/// the iterations since the last progress report).
struct EpisodeTally {
  std::vector<double> returns;  ///< per agent
  std::int64_t updates = 0;
  // sums over the updates
  double critic_loss = 0.0, actor_loss = 0.0, alpha = 0.0, clone_fraction = 0.0;
  double actor_grad_norm = 0.0, q_pi = 0.0, q_mu = 0.0;
  // over the agents' steps: |u0| of the deterministic action, and how often it is saturated
  std::int64_t thrust_count = 0;
  double thrust_abs = 0.0, thrust_saturated = 0.0;
};

struct TrainerState {
  TrainPhase phase = TrainPhase::kTrain;
  std::int64_t episode = 0;    ///< training (BC: collection) episodes completed
  std::int64_t env_steps = 0;  ///< env steps of those and of the episode in progress
  std::int64_t updates = 0;    ///< updates of every agent
  std::int64_t iteration = 0;  ///< BC fit iterations
  bool in_episode = false;
  /// The episode in progress: its actions so far (resuming replays them from the episode's
  /// seed, which restores the env without an env-specific snapshot), the observation they lead
  /// to (checked after the replay) and the Ornstein-Uhlenbeck process, [n * act_dim].
  std::vector<double> episode_actions, obs, ou_state;
  EpisodeTally tally;
  std::deque<std::pair<bool, double>> recent;  ///< (success, mean return) of the last episodes
  Rng explore_rng, sample_rng;
  std::vector<std::int64_t> buffer_layout;     ///< ReplayBuffer::layout() at the checkpoint
  /// Lengths of metrics/train.csv and eval.csv at the checkpoint; a resumed run cuts them back.
  std::int64_t train_csv_bytes = -1, eval_csv_bytes = -1;
  bool has_eval = false;
  EvalMetrics last_eval;
  std::int64_t last_eval_at = -1;  ///< episode (RL) or iteration (BC) of last_eval
};

Json to_json(const TrainerState& s);
/// last_eval is read as the metrics called `metric_names`, in that order (the env's).
/// std::invalid_argument naming the missing or malformed field.
TrainerState trainer_state_from_json(const Json& j, const std::vector<std::string>& metric_names);

}  // namespace spa
