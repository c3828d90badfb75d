// The PPO family's run (MAPPO, IPPO): one rollout and its update per advance().
//   T steps of B envs (VecEnv, autoreset within the step): a = tanh(mu(o) + sigma eps), V(o);
//     an episode that ends gets its train.csv row; a truncated one's last observation is valued
//     for its bootstrap (it is not a terminal)
//   -> V of the observation after the last step -> the update (ppo_learner.cpp)
//   -> every train.eval_every episodes an evaluation, every train.save_every a checkpoint, at the
//      first rollout boundary at or past each multiple.
// Episode seeds: the B envs start with training_episode_seed(seed, 0 .. B - 1), and every later
// episode takes the next one in env order (VecEnv's counter), so a run is its seed's whatever the
// thread count. Checkpoints are written only between rollouts, so no rollout is ever in progress
// in one: what is in progress is each env's episode, which resuming replays from its seed and
// its actions so far (VecEnv::replay); a run killed mid-rollout redoes that rollout from its last
// checkpoint, to the same bits.

#include <spdlog/spdlog.h>

#include <cmath>
#include <limits>
#include <memory>

#include "spa/core/vec_env.hpp"
#include "spa/learn/ppo_learner.hpp"
#include "spa/learn/training_run.hpp"

namespace spa {

namespace {

class PpoRun final : public TrainingRun {
 public:
  PpoRun(const TrainingInputs& in, std::filesystem::path run_dir)
      : TrainingRun(in, std::move(run_dir)),
        vec_(in.env, in.ppo.num_envs, in.train.threads, AutoresetMode::kSameStep) {
    Rng init_rng(mix64(in.train.seed) ^ 0x1001);
    const Slice set = in.env.observation_spec().set_slice();
    learner_ = std::make_unique<PpoLearner>(pc_, lc_, algorithm_entry(lc_.algo).value_input, n_, obs_dim_, act_dim_,
                                            init_rng, set);
    // MAPPO's set value reads who fills each neighbour record
    const std::int64_t k = shared_networks(lc_) ? vec_.neighbour_records() : 0;
    rollout_.resize(pc_.rollout_steps, pc_.num_envs, n_, obs_dim_, act_dim_, k);
    const auto B = static_cast<std::size_t>(pc_.num_envs);
    obs_.resize(B * n_ * obs_dim_);
    final_obs_.resize(obs_.size());
    rewards_.resize(B * n_);
    terminated_.reset(new bool[B]);
    truncated_.reset(new bool[B]);
    outcome_.resize(B);
    length_.resize(B);
    seeds_.resize(B);
    ids_.resize(B * n_ * static_cast<std::size_t>(k));
    final_ids_.resize(ids_.size());
    actions_.resize(B * n_ * act_dim_);
    episodes_.resize(B);
    last_ = PpoStats{};
    last_.policy_loss = std::numeric_limits<double>::quiet_NaN();
  }

  /// One rollout of T steps and its update; false once the budget is spent.
  bool advance(const ProgressCallback& report) override {
    if (budget_spent()) return false;
    if (!envs_started_) start_envs();
    const std::int64_t episodes_before = state_.episode, steps_before = state_.env_steps;
    for (std::int64_t t = 0; t < rollout_.steps; ++t) rollout_step(t);
    learner_->bootstrap_values(rollout_, rollout_.steps);
    // the linear decay of the learning rates over the budget in env steps
    const double lr_scale =
        pc_.lr_decay ? std::max(0.0, 1.0 - static_cast<double>(steps_before) / static_cast<double>(tc_.env_steps)) : 1.0;
    last_ = learner_->update(rollout_, state_.sample_rng, lr_scale);
    if (!std::isfinite(last_.policy_loss) || !std::isfinite(last_.value_loss))
      numerical_fault("policy loss " + format_number(last_.policy_loss) + ", value loss " +
                      format_number(last_.value_loss) + " at update " + std::to_string(state_.updates + 1));
    ++state_.updates;
    carry_last_observation();
    const auto crossed = [&](int every) {
      return every > 0 && state_.episode / every > episodes_before / every;
    };
    if (crossed(tc_.eval_every)) periodic_eval(state_.episode);
    if (crossed(tc_.save_every)) save_snapshot("episode", state_.episode);
    if (report) report(progress());
    return !budget_spent();
  }

 private:
  /// One env's episode in progress: its seed, per-agent returns and actions so far.
  struct Episode {
    std::uint64_t seed = 0;
    std::vector<double> returns, actions;
  };

  bool budget_spent() const {
    return state_.episode >= tc_.episodes || (tc_.env_steps > 0 && state_.env_steps >= tc_.env_steps);
  }

  VecEnvOutputs<double> outputs() {
    VecEnvOutputs<double> out;
    out.obs = obs_.data();
    out.rewards = rewards_.data();
    out.final_obs = final_obs_.data();
    out.terminated = terminated_.get();
    out.truncated = truncated_.get();
    out.outcome = outcome_.data();
    out.length = length_.data();
    out.seed = seeds_.data();
    if (rollout_.records > 0) {
      out.neighbour_ids = ids_.data();
      out.final_neighbour_ids = final_ids_.data();
    }
    return out;
  }

  // the observations VecEnv wrote (doubles) into the rollout's slot t (floats)
  void put_observations(std::int64_t t) {
    float* dst = rollout_.obs.data() + rollout_.at(t, 0, 0) * obs_dim_;
    for (std::size_t k = 0; k < obs_.size(); ++k) dst[k] = static_cast<float>(obs_[k]);
    if (rollout_.records > 0)
      std::copy(ids_.begin(), ids_.end(), rollout_.ids.begin() + rollout_.at(t, 0, 0) * rollout_.records);
  }

  void start_envs() {
    vec_.reset(training_episode_seed(tc_.seed, 0), outputs());
    for (std::size_t b = 0; b < episodes_.size(); ++b) begin_episode(b, vec_.episode_seed(static_cast<int>(b)));
    put_observations(0);
    envs_started_ = true;
  }

  void begin_episode(std::size_t b, std::uint64_t seed) {
    episodes_[b].seed = seed;
    episodes_[b].returns.assign(static_cast<std::size_t>(n_), 0.0);
    episodes_[b].actions.clear();
  }

  void rollout_step(std::int64_t t) {
    const std::int64_t B = rollout_.envs, n = n_, A = act_dim_;
    learner_->act(rollout_, t, state_.explore_rng, actions_.data());
    vec_.step(actions_.data(), outputs());
    state_.env_steps += B;
    truncated_envs_.clear();
    for (std::int64_t b = 0; b < B; ++b) {
      Episode& ep = episodes_[static_cast<std::size_t>(b)];
      ep.actions.insert(ep.actions.end(), actions_.begin() + b * n * A, actions_.begin() + (b + 1) * n * A);
      for (std::int64_t i = 0; i < n; ++i) {
        const double r = rewards_[static_cast<std::size_t>(b * n + i)];
        rollout_.reward[static_cast<std::size_t>(rollout_.at(t, b, i))] = static_cast<float>(r);
        ep.returns[static_cast<std::size_t>(i)] += r;
      }
      const std::size_t step = static_cast<std::size_t>(t * B + b);
      rollout_.terminated[step] = terminated_[b];
      // a step that both reaches a terminal state and the time limit is a terminal one
      rollout_.truncated[step] = truncated_[b] && !terminated_[b];
      if (!terminated_[b] && !truncated_[b]) continue;
      if (rollout_.truncated[step]) truncated_envs_.push_back(b);
      append_train_row(seeds_[static_cast<std::size_t>(b)], outcome_[static_cast<std::size_t>(b)],
                       length_[static_cast<std::size_t>(b)], ep.returns, row_values());
      begin_episode(static_cast<std::size_t>(b), vec_.episode_seed(static_cast<int>(b)));
    }
    bootstrap_truncated(t);
    put_observations(t + 1);
  }

  // V of each truncated episode's last observation: its bootstrap in GAE
  void bootstrap_truncated(std::int64_t t) {
    if (truncated_envs_.empty()) return;
    const std::int64_t n = n_, O = obs_dim_, k = rollout_.records;
    const auto count = static_cast<std::int64_t>(truncated_envs_.size());
    final_batch_.resize(static_cast<std::size_t>(count * n * O));
    final_batch_ids_.resize(static_cast<std::size_t>(count * n * k));
    for (std::int64_t c = 0; c < count; ++c) {
      const std::int64_t b = truncated_envs_[static_cast<std::size_t>(c)];
      for (std::int64_t e = 0; e < n * O; ++e)
        final_batch_[static_cast<std::size_t>(c * n * O + e)] = static_cast<float>(final_obs_[static_cast<std::size_t>(b * n * O + e)]);
      for (std::int64_t e = 0; e < n * k; ++e)
        final_batch_ids_[static_cast<std::size_t>(c * n * k + e)] = final_ids_[static_cast<std::size_t>(b * n * k + e)];
    }
    final_values_.resize(static_cast<std::size_t>(count * n));
    learner_->values(final_batch_.data(), k > 0 ? final_batch_ids_.data() : nullptr, count, final_values_.data());
    for (std::int64_t c = 0; c < count; ++c)
      for (std::int64_t i = 0; i < n; ++i)
        rollout_.final_value[static_cast<std::size_t>(rollout_.at(t, truncated_envs_[static_cast<std::size_t>(c)], i))] =
            final_values_[static_cast<std::size_t>(c * n + i)];
  }

  // the observation after the last step is the next rollout's first
  void carry_last_observation() {
    const std::int64_t per_slot = rollout_.envs * n_;
    std::copy_n(rollout_.obs.begin() + rollout_.steps * per_slot * obs_dim_, per_slot * obs_dim_, rollout_.obs.begin());
    if (rollout_.records > 0)
      std::copy_n(rollout_.ids.begin() + rollout_.steps * per_slot * rollout_.records, per_slot * rollout_.records,
                  rollout_.ids.begin());
    std::fill(rollout_.final_value.begin(), rollout_.final_value.end(), 0.0f);
  }

  // train.csv's PPO columns: the last update's (NaN before the first)
  std::string row_values() const {
    const bool any = state_.updates > 0;
    const auto v = [&](double x) { return "," + format_number(any ? x : std::numeric_limits<double>::quiet_NaN()); };
    return "," + std::to_string(state_.updates) + v(last_.policy_loss) + v(last_.value_loss) + v(last_.entropy) +
           v(last_.approx_kl) + v(last_.clip_fraction) + v(last_.explained_variance) + v(last_.log_std_mean) +
           v(last_.log_std_max) + v(last_.actor_grad_norm) + v(last_.critic_grad_norm) + v(last_.lr) + "\n";
  }

  std::string train_columns() const override {
    return "updates,policy_loss,value_loss,entropy,approx_kl,clip_fraction,explained_variance,log_std_mean,"
           "log_std_max,actor_grad_norm,critic_grad_norm,lr";
  }

  void fingerprint_algorithm(Json& fp) const override {
    // what the PPO family reads of the learner section; its own section whole
    Json learner{{"algo", lc_.algo}, {"network", network_kind_name(lc_.network)}};
    if (lc_.network != NetworkKind::kMlp) learner["set_encoder"] = lc_.set_encoder;
    if (lc_.network == NetworkKind::kAttention) learner["attention_heads"] = lc_.attention_heads;
    fp["learner"] = learner;
    Json ppo;
    to_json(ppo, pc_);
    fp["ppo"] = ppo;
  }

  void fill_progress(TrainProgress& p) const override {
    const bool any = state_.updates > 0;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    p.critic_loss = any ? last_.value_loss : nan;
    p.actor_loss = any ? last_.policy_loss : nan;
    p.alpha = nan;
    p.clone_fraction = nan;
    p.noise_sigma = std::exp(any ? last_.log_std_mean : pc_.log_std_init);
  }

  ActorWeights actor_weights() const override { return learner_->actor_weights(); }
  nn::Network& actor() const override { return learner_->actor(); }
  std::vector<nn::Network*> networks() const override { return {&learner_->actor(), &learner_->critic()}; }

  // --- checkpoints: between rollouts only ---
  void save_model(CheckpointWriter& out) const override {
    learner_->save(out);
    Json run{{"env_seeds", Json::array()}, {"returns", Json::array()}, {"actions", Json::array()},
             {"next_seed", vec_.next_seed()}, {"envs_started", envs_started_},
             {"last_stats", {last_.policy_loss, last_.value_loss, last_.entropy, last_.approx_kl, last_.clip_fraction,
                             last_.explained_variance, last_.log_std_mean, last_.log_std_max, last_.actor_grad_norm,
                             last_.critic_grad_norm, last_.lr}}};
    std::vector<double> actions;
    for (const auto& ep : episodes_) {
      run["env_seeds"].push_back(ep.seed);
      run["returns"].push_back(ep.returns);
      run["actions"].push_back(ep.actions.size());
      actions.insert(actions.end(), ep.actions.begin(), ep.actions.end());
    }
    out.put("ppo_run.json", run.dump());
    out.put("ppo_run.actions", actions.data(), actions.size() * sizeof(double));
    // the observations the next rollout starts from, which resuming must reproduce
    const std::int64_t first = rollout_.envs * n_ * obs_dim_;
    out.put("ppo_run.obs", rollout_.obs.data(), static_cast<std::size_t>(first) * sizeof(float));
  }

  void load_model(const CheckpointReader& in, const TrainerState&) override {
    learner_->load(in);
    const std::string where = "the on-policy state of " + in.path().string() + ": ";
    try {
      const Json run = Json::parse(in.get_text("ppo_run.json"));
      saved_.seeds = run.at("env_seeds").get<std::vector<std::uint64_t>>();
      saved_.returns = run.at("returns").get<std::vector<std::vector<double>>>();
      saved_.lengths = run.at("actions").get<std::vector<std::size_t>>();
      saved_.next_seed = run.at("next_seed").get<std::uint64_t>();
      saved_.started = run.at("envs_started").get<bool>();
      const auto s = run.at("last_stats").get<std::vector<double>>();
      if (s.size() != 11) throw std::invalid_argument("last_stats holds " + std::to_string(s.size()) + " numbers, expected 11");
      last_ = PpoStats{s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7], s[8], s[9], s[10]};
    } catch (const nlohmann::json::exception& e) {
      throw std::invalid_argument(where + e.what());
    }
    if (saved_.seeds.size() != episodes_.size() || saved_.returns.size() != episodes_.size() ||
        saved_.lengths.size() != episodes_.size())
      throw std::invalid_argument(where + std::to_string(saved_.seeds.size()) + " envs, this run has " +
                                  std::to_string(episodes_.size()));
    std::size_t total = 0;
    for (auto l : saved_.lengths) total += l;
    saved_.actions.resize(total);
    in.get("ppo_run.actions", saved_.actions.data(), total * sizeof(double));
    saved_.obs.resize(static_cast<std::size_t>(rollout_.envs * n_ * obs_dim_));
    in.get("ppo_run.obs", saved_.obs.data(), saved_.obs.size() * sizeof(float));
  }

  void restore_episodes(const std::string& where) override {
    if (!saved_.started) return;
    // every env at the checkpoint: its episode's seed and its actions so far
    std::size_t at = 0;
    for (std::size_t b = 0; b < episodes_.size(); ++b) {
      const std::vector<double> actions(saved_.actions.begin() + static_cast<std::ptrdiff_t>(at),
                                        saved_.actions.begin() + static_cast<std::ptrdiff_t>(at + saved_.lengths[b]));
      at += saved_.lengths[b];
      try {
        vec_.replay(static_cast<int>(b), saved_.seeds[b], actions);
      } catch (const std::logic_error& e) {
        throw std::invalid_argument(where + e.what() + " (is the env deterministic and configured as before?)");
      }
      episodes_[b] = Episode{saved_.seeds[b], saved_.returns[b], actions};
    }
    vec_.set_next_seed(saved_.next_seed);
    vec_.observe(outputs());
    put_observations(0);
    if (!std::equal(saved_.obs.begin(), saved_.obs.end(), rollout_.obs.begin()))
      throw std::invalid_argument(where + "replaying the episodes in progress does not reproduce their observations "
                                  "(is the env deterministic and configured as before?)");
    envs_started_ = true;
  }

  void load_weights(const CheckpointReader& in) override { learner_->load_weights(in); }
  TrainPhase starting_phase(TrainPhase) const override { return TrainPhase::kTrain; }
  std::int64_t episodes_total() const override { return tc_.episodes; }

  VecEnv vec_;
  std::unique_ptr<PpoLearner> learner_;
  PpoRollout rollout_;
  PpoStats last_;
  bool envs_started_ = false;
  std::vector<Episode> episodes_;
  // VecEnv's outputs of one step
  std::vector<double> obs_, final_obs_, rewards_, actions_;
  std::unique_ptr<bool[]> terminated_, truncated_;
  std::vector<std::int8_t> outcome_;
  std::vector<std::int32_t> length_, ids_, final_ids_;
  std::vector<std::uint64_t> seeds_;
  // the truncated episodes of a step, their last observations and values
  std::vector<std::int64_t> truncated_envs_;
  std::vector<float> final_batch_, final_values_;
  std::vector<std::int32_t> final_batch_ids_;
  // what load_model read, which restore_episodes applies
  struct {
    std::vector<std::uint64_t> seeds;
    std::vector<std::vector<double>> returns;
    std::vector<std::size_t> lengths;
    std::vector<double> actions;
    std::vector<float> obs;
    std::uint64_t next_seed = 0;
    bool started = false;
  } saved_;
};

}  // namespace

std::unique_ptr<TrainingRun> make_ppo_run(const TrainingInputs& inputs, std::filesystem::path run_dir) {
  return std::make_unique<PpoRun>(inputs, std::move(run_dir));
}

}  // namespace spa
