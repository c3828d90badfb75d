// The RL loop of the paper's Algorithm 1 (MADDPG, SPA-MARL and its ablations, MATD3), one env
// step per advance():
//   a = pi(o) + N  ->  o', r = env(a)  ->  store (o, a, r, o', mu(o), mu(o'))
//   -> one update of every agent each learner.update_every steps after the warm-up
//   -> at an episode's end: its train.csv row, every train.eval_every episodes an evaluation,
//      every train.save_every a checkpoint.
// Which update (the critic target, the actor loss, twin critics) is the Learner's: learner.hpp,
// and its readable statement reference_update.cpp.

#include <algorithm>
#include <cmath>
#include <memory>

#include "spa/learn/action_box.hpp"
#include "spa/learn/learner.hpp"
#include "spa/learn/off_policy_run.hpp"

namespace spa {

namespace {

class RlLoop final : public OffPolicyRun {
 public:
  RlLoop(const TrainingInputs& in, std::filesystem::path run_dir) : OffPolicyRun(in, std::move(run_dir)) {
    Rng init_rng(mix64(in.train.seed) ^ 0x1001);
    learner_ = std::make_unique<Learner>(in.learner, n_, obs_dim_, act_dim_, init_rng,
                                         in.env.observation_spec().set_slice());
  }

  /// One env step of Algorithm 1; false once the budget is spent.
  bool advance(const ProgressCallback& report) override {
    if (budget_spent()) return false;
    sigma_ = noise_sigma(state_.episode);
    if (!state_.in_episode) begin_episode();
    learner_->act(obs_, policy_action_);
    explore();
    tally_thrust(policy_action_);
    const StepResult& r = step(action_);
    if (buffer_->size() >= lc_.warmup_transitions && state_.env_steps % lc_.update_every == 0)
      update();
    if (!r.terminated && !r.truncated) return true;
    end_episode(r);
    if (tc_.eval_every > 0 && state_.episode % tc_.eval_every == 0) periodic_eval(state_.episode);
    if (tc_.save_every > 0 && state_.episode % tc_.save_every == 0)
      save_snapshot("episode", state_.episode);
    if (report) report(progress());
    return !budget_spent();
  }

 private:
  /// train.episodes done, or train.env_steps reached (checked between episodes only, so that
  /// every run ends on an episode's end).
  bool budget_spent() const {
    return state_.episode >= tc_.episodes ||
           (tc_.env_steps > 0 && state_.env_steps >= tc_.env_steps && !state_.in_episode);
  }

  /// sigma_e = max(sigma_min, sigma_0 * decay^e) of episode e.
  double noise_sigma(std::int64_t e) const {
    return std::max(lc_.noise_sigma_min,
                    lc_.noise_sigma * std::pow(lc_.noise_decay, static_cast<double>(e)));
  }

  /// a = pi(o) + N(0, sigma^2) (or the OU process driven by it): the thrust clipped to [-1, 1],
  /// the angle wrapped into [-1, 1); the buffer stores this a, the action the env received.
  void explore() {
    action_ = policy_action_;
    const bool ou = lc_.noise_type == NoiseType::kOu;
    for (Eigen::Index k = 0; k < action_.size(); ++k) {
      const bool periodic = static_cast<int>(k % act_dim_) == lc_.angle_component;
      double noise = sigma_ * state_.explore_rng.normal();
      // OU: the Gaussian draw is the increment; the process itself is the noise
      if (ou) noise = ou_step(state_.ou_state[k], lc_.ou_theta, noise);
      action_.data()[k] = to_box(action_.data()[k] + noise, periodic);
    }
  }

  /// learner.lr_decay_to: the budget's fraction done, episodes or env steps (whichever ends it
  /// first), sets both learning rates; a constant rate touches nothing.
  void decay_learning_rates() {
    if (lc_.lr_decay_to == 1.0) return;
    double done = static_cast<double>(state_.episode) / static_cast<double>(tc_.episodes);
    if (tc_.env_steps > 0)
      done = std::max(done, static_cast<double>(state_.env_steps) / static_cast<double>(tc_.env_steps));
    const double scale = 1.0 - (1.0 - lc_.lr_decay_to) * std::min(1.0, done);
    learner_->actor_adam().set_lr(lc_.actor_lr * scale);
    for (int k = 0; k < (learner_->twin_critics() ? 2 : 1); ++k) learner_->critic_adam(k).set_lr(lc_.critic_lr * scale);
  }

  /// One update of every agent, each from its own mini-batch.
  void update() {
    decay_learning_rates();
    const UpdateStats u = learner_->update(*buffer_, state_.sample_rng);
    // a non-finite loss poisons every later update: stop, keeping the last good checkpoint
    if (!std::isfinite(u.critic_loss) || !std::isfinite(u.actor_loss))
      numerical_fault("critic loss " + format_number(u.critic_loss) + ", actor loss " +
                      format_number(u.actor_loss) + " at update " +
                      std::to_string(state_.updates + 1));
    ++state_.updates;
    EpisodeTally& t = state_.tally;
    ++t.updates;
    t.critic_loss += u.critic_loss;
    t.actor_loss += u.actor_loss;
    t.alpha += u.alpha;
    t.clone_fraction += u.clone_fraction;
    t.actor_grad_norm += u.actor_grad_norm;
    t.q_pi += u.q_mean;
    if (learner_->evaluates_q_mu()) t.q_mu += u.q_mu_mean;
  }

  nn::Network& actor() const override { return learner_->actor(); }
  std::vector<nn::Network*> networks() const override {
    std::vector<nn::Network*> nets = {&learner_->actor(), &learner_->critic(),
                                     &learner_->target_actor(), &learner_->target_critic()};
    if (learner_->twin_critics()) {
      nets.push_back(&learner_->critic2());
      nets.push_back(&learner_->target_critic2());
    }
    return nets;
  }
  void save_networks(CheckpointWriter& out) const override { learner_->save(out); }
  void load_networks(const CheckpointReader& in) override { learner_->load(in); }
  void load_weights(const CheckpointReader& in) override { learner_->load_weights(in); }
  bool logs_q_mu() const override { return learner_->evaluates_q_mu(); }
  TrainPhase starting_phase(TrainPhase) const override { return TrainPhase::kTrain; }
  std::int64_t episodes_total() const override { return tc_.episodes; }

  std::unique_ptr<Learner> learner_;
  AgentArray policy_action_, action_;  // pi(o), and the action sent: pi(o) + N in the box
};

}  // namespace

std::unique_ptr<TrainingRun> make_rl_loop(const TrainingInputs& inputs, std::filesystem::path run_dir) {
  return std::make_unique<RlLoop>(inputs, std::move(run_dir));
}

}  // namespace spa
