#include "spa/learn/off_policy_run.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace spa {

namespace {

constexpr double kSaturated = 0.99;  // |u0| above this counts as a saturated thrust output

double mean_or_nan(double sum, std::int64_t count) {
  return count > 0 ? sum / static_cast<double>(count) : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

OffPolicyRun::OffPolicyRun(const TrainingInputs& in, std::filesystem::path run_dir)
    : TrainingRun(in, std::move(run_dir)),
      // the set critic reads the neighbours' actions: the buffer keeps who they were
      buffer_(std::make_unique<ReplayBuffer>(
          in.learner.buffer_capacity, n_, obs_dim_, act_dim_,
          shared_networks(in.learner) ? in.env.observation_spec().set_slice().members : 0)) {}

OffPolicyRun::~OffPolicyRun() = default;

// --- playing episodes ------------------------------------------------------------------------

void OffPolicyRun::begin_episode() {
  obs_ = env_->reset(training_episode_seed(tc_.seed, state_.episode));
  mu_->act(obs_, mu_obs_);
  if (buffer_->neighbours() > 0) env_->observed_neighbours(ids_);
  state_.tally = EpisodeTally{};
  state_.tally.returns.assign(n_, 0.0);
  state_.episode_actions.clear();
  // Algorithm 1: "initialise a random process N" with every episode
  state_.ou_state.assign(static_cast<std::size_t>(n_ * act_dim_), 0.0);
  state_.in_episode = true;
}

void OffPolicyRun::tally_thrust(const AgentArray& deterministic) {
  EpisodeTally& t = state_.tally;
  for (int i = 0; i < n_; ++i) {
    const double u0 = std::fabs(deterministic(i, 0));
    t.thrust_abs += u0;
    t.thrust_saturated += u0 > kSaturated ? 1.0 : 0.0;
    ++t.thrust_count;
  }
}

const StepResult& OffPolicyRun::step(const AgentArray& action) {
  const StepResult& r = env_->step(action);
  mu_->act(r.observations, mu_next_);
  if (buffer_->neighbours() > 0) env_->observed_neighbours(next_ids_);
  buffer_->add(obs_, action, r.rewards, r.observations, mu_obs_, mu_next_, r.terminated,
               r.truncated, &ids_, &next_ids_);
  state_.episode_actions.insert(state_.episode_actions.end(), action.data(),
                                action.data() + action.size());
  for (int i = 0; i < n_; ++i) state_.tally.returns[i] += r.rewards[i];
  ++state_.env_steps;
  obs_ = r.observations;
  mu_obs_ = mu_next_;
  ids_.swap(next_ids_);
  return r;
}

void OffPolicyRun::end_episode(const StepResult& r) {
  const EpisodeTally& t = state_.tally;
  const auto per_update = [&](double sum) { return "," + format_number(mean_or_nan(sum, t.updates)); };
  const std::string values =
      "," + std::to_string(t.updates) + per_update(t.critic_loss) + per_update(t.actor_loss) +
      per_update(t.alpha) + per_update(t.clone_fraction) + "," +
      format_number(mean_or_nan(t.thrust_abs, t.thrust_count)) + "," +
      format_number(mean_or_nan(t.thrust_saturated, t.thrust_count)) + "," + format_number(sigma_) +
      per_update(t.actor_grad_norm) + per_update(t.q_pi) + "," +
      format_number(logs_q_mu() ? mean_or_nan(t.q_mu, t.updates) : std::numeric_limits<double>::quiet_NaN()) + "\n";
  append_train_row(training_episode_seed(tc_.seed, state_.episode), r.outcome, r.t, t.returns, values);
  state_.in_episode = false;
  state_.episode_actions.clear();
}

std::string OffPolicyRun::train_columns() const {
  return "updates,critic_loss,actor_loss,alpha,clone_fraction,thrust_abs_mean,thrust_saturation,noise_sigma,"
         "actor_grad_norm,q_pi,q_mu";
}

void OffPolicyRun::fill_progress(TrainProgress& p) const {
  const EpisodeTally& t = state_.tally;
  p.critic_loss = mean_or_nan(t.critic_loss, t.updates);
  p.actor_loss = mean_or_nan(t.actor_loss, t.updates);
  p.alpha = mean_or_nan(t.alpha, t.updates);
  p.clone_fraction = mean_or_nan(t.clone_fraction, t.updates);
  p.noise_sigma = sigma_;
}

// --- checkpoints -----------------------------------------------------------------------------

void OffPolicyRun::save_model(CheckpointWriter& out) const {
  save_networks(out);
  for (const auto& f : buffer_->fields()) out.put(f.name, f.data, f.bytes);
}

void OffPolicyRun::load_model(const CheckpointReader& in, const TrainerState& state) {
  load_networks(in);
  buffer_->restore_layout(state.buffer_layout);
  for (const auto& f : buffer_->fields()) in.get(f.name, f.data, f.bytes);
}

void OffPolicyRun::prepare_state() {
  // the snapshot fields of the state
  state_.obs = state_.in_episode ? std::vector<double>(obs_.data(), obs_.data() + obs_.size())
                                 : std::vector<double>();
  state_.buffer_layout = buffer_->layout();
}

void OffPolicyRun::restore_episodes(const std::string& where) {
  if (!state_.in_episode) return;
  // the env at the checkpoint: the episode's seed and its actions so far
  obs_ = env_->reset(training_episode_seed(tc_.seed, state_.episode));
  const auto per_step = static_cast<std::size_t>(n_ * act_dim_);
  AgentArray a(n_, act_dim_);
  for (std::size_t at = 0; at < state_.episode_actions.size(); at += per_step) {
    std::copy_n(state_.episode_actions.begin() + static_cast<std::ptrdiff_t>(at), per_step, a.data());
    obs_ = env_->step(a).observations;
  }
  if (state_.obs.size() != static_cast<std::size_t>(obs_.size()) ||
      !std::equal(state_.obs.begin(), state_.obs.end(), obs_.data()))
    throw std::invalid_argument(where + "replaying the episode in progress does not reproduce "
                                "its observations (is the env deterministic and configured "
                                "as before?)");
  mu_->act(obs_, mu_obs_);
  if (buffer_->neighbours() > 0) env_->observed_neighbours(ids_);
}

}  // namespace spa
