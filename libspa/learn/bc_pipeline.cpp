// The behaviour-cloning baseline (SPEC 7): collect train.bc_episodes episodes in which mu acts
// (stored in the replay buffer like RL transitions, logged to train.csv), then fit each actor to
// mu's actions for train.bc_iterations regression steps (BehaviourCloning), evaluating every
// train.bc_eval_every iterations.

#include <spdlog/spdlog.h>

#include <cmath>
#include <memory>
#include <stdexcept>

#include "spa/learn/behaviour_cloning.hpp"
#include "spa/learn/off_policy_run.hpp"

namespace spa {

namespace {

constexpr std::int64_t kFitProgressEvery = 1000;

class BcPipeline final : public OffPolicyRun {
 public:
  BcPipeline(const TrainingInputs& in, std::filesystem::path run_dir) : OffPolicyRun(in, std::move(run_dir)) {
    state_.phase = TrainPhase::kCollect;
    Rng init_rng(mix64(in.train.seed) ^ 0x1001);
    cloner_ = std::make_unique<BehaviourCloning>(in.learner, n_, obs_dim_, act_dim_, init_rng);
  }

  /// One env step of the collection, or one fit iteration; false once both are done.
  bool advance(const ProgressCallback& report) override {
    if (state_.phase == TrainPhase::kCollect) {
      if (collect_step(report)) return true;
      state_.phase = TrainPhase::kFit;
      state_.tally = EpisodeTally{};
      log_->info("BC: {} transitions of mu collected; fitting", buffer_->size());
      return state_.iteration < tc_.bc_iterations;
    }
    return fit_step(report);
  }

 private:
  // one env step with mu acting; false when bc_episodes are done
  bool collect_step(const ProgressCallback& report) {
    if (state_.episode >= tc_.bc_episodes) return false;
    sigma_ = 0.0;
    if (!state_.in_episode) begin_episode();
    action_ = mu_obs_;  // step() moves mu_obs_ on
    tally_thrust(action_);
    const StepResult& r = step(action_);
    if (r.terminated || r.truncated) {
      end_episode(r);
      if (report) report(progress());
    }
    return state_.episode < tc_.bc_episodes;
  }

  // one regression iteration; false when bc_iterations are done
  bool fit_step(const ProgressCallback& report) {
    if (state_.iteration >= tc_.bc_iterations) return false;
    const double loss = cloner_->update(*buffer_, state_.sample_rng);
    if (!std::isfinite(loss))
      numerical_fault("regression loss " + format_number(loss) + " at iteration " +
                      std::to_string(state_.iteration + 1));
    const std::int64_t it = ++state_.iteration;
    state_.tally.actor_loss += loss;
    ++state_.tally.updates;
    if (tc_.bc_eval_every > 0 && it % tc_.bc_eval_every == 0) periodic_eval(it);
    if (tc_.bc_save_every > 0 && it % tc_.bc_save_every == 0) save_snapshot("iteration", it);
    if (it % kFitProgressEvery == 0 || it == tc_.bc_iterations) {
      if (report) report(progress());
      // fit progress: means since the last multiple of kFitProgressEvery (a function of the
      // iteration alone, so that the checkpointed state does not depend on the budget)
      if (it % kFitProgressEvery == 0) state_.tally = EpisodeTally{};
    }
    return it < tc_.bc_iterations;
  }

  nn::Network& actor() const override { return cloner_->actor(); }
  std::vector<nn::Network*> networks() const override { return {&cloner_->actor()}; }
  void save_networks(CheckpointWriter& out) const override { cloner_->save(out); }
  void load_networks(const CheckpointReader& in) override { cloner_->load(in); }
  void load_weights(const CheckpointReader&) override {
    throw std::invalid_argument("--init-from starts the RL algorithms' networks; bc fits its "
                                "actors to mu's data from scratch");
  }
  bool logs_q_mu() const override { return false; }
  TrainPhase starting_phase(TrainPhase left_in) const override {
    // a finished BC run given more iterations fits on
    return left_in == TrainPhase::kDone ? TrainPhase::kFit : left_in;
  }
  std::int64_t episodes_total() const override { return tc_.bc_episodes; }
  std::int64_t iterations_total() const override { return tc_.bc_iterations; }
  std::int64_t eval_position() const override { return state_.iteration; }
  bool evaluates() const override { return tc_.bc_eval_every > 0; }

  std::unique_ptr<BehaviourCloning> cloner_;
  AgentArray action_;
};

}  // namespace

std::unique_ptr<TrainingRun> make_bc_pipeline(const TrainingInputs& inputs, std::filesystem::path run_dir) {
  return std::make_unique<BcPipeline>(inputs, std::move(run_dir));
}

}  // namespace spa
