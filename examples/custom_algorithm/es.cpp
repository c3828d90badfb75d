#include "es.hpp"

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "spa/core/run_dir.hpp"
#include "spa/learn/algorithm_registry.hpp"
#include "spa/learn/checkpoint_file.hpp"
#include "spa/learn/network_backend.hpp"
#include "spa/learn/training_run.hpp"

namespace es {

namespace {

class EsRun final : public spa::TrainingRun {
 public:
  EsRun(const spa::TrainingInputs& in, std::filesystem::path run_dir) : TrainingRun(in, std::move(run_dir)) {
    // one tanh actor per agent, as the DDPG family's (so evaluation, ONNX and Python take it as is)
    const spa::nn::MlpShape shape{n_, obs_dim_, {lc_.actor_hidden.begin(), lc_.actor_hidden.end()}, act_dim_, true, {}};
    actor_ = spa::network_backend(lc_.backend).network(shape);
    spa::Rng init(spa::mix64(tc_.seed) ^ 0x1001);
    actor_->reset_parameters(init);
    candidate_ = actor_->clone();
    tape_ = actor_->make_tape();
  }

  /// One iteration: the current actors and a perturbed copy on the same episode.
  bool advance(const spa::ProgressCallback& report) override {
    if (state_.episode >= tc_.episodes) return false;
    auto& c = candidate_->params();
    const auto& a = actor_->params();
    for (std::int64_t k = 0; k < c.size(); ++k)
      c.values()[k] = static_cast<float>(a.values()[k] + lc_.noise_sigma * state_.explore_rng.normal());
    const std::uint64_t seed = spa::training_episode_seed(tc_.seed, state_.episode);
    const Episode before = play(*actor_, seed), after = play(*candidate_, seed);
    const bool accepted = after.mean_return > before.mean_return;
    if (accepted) {
      actor_->params().copy_values_from(c);
      ++state_.updates;
    }
    // the candidate's episode is the row; its columns say what the comparison found
    append_train_row(seed, after.outcome, after.length, after.returns,
                     "," + std::to_string(accepted ? 1 : 0) + "," + spa::format_number(before.mean_return) + "," +
                         spa::format_number(after.mean_return) + "\n");
    if (tc_.eval_every > 0 && state_.episode % tc_.eval_every == 0) periodic_eval(state_.episode);
    if (tc_.save_every > 0 && state_.episode % tc_.save_every == 0) save_snapshot("episode", state_.episode);
    if (report) report(progress());
    return state_.episode < tc_.episodes;
  }

 private:
  struct Episode {
    std::vector<double> returns;
    double mean_return = 0.0;
    int outcome = 0, length = 0;
  };

  // one episode of `net` (deterministic) from `seed`
  Episode play(spa::nn::Network& net, std::uint64_t seed) {
    Episode e;
    e.returns.assign(static_cast<std::size_t>(n_), 0.0);
    spa::AgentArray obs = env_->reset(seed), actions(n_, act_dim_);
    spa::nn::Tensor3 in(n_, 1, obs_dim_);
    for (;;) {
      for (int i = 0; i < n_; ++i)
        for (int k = 0; k < obs_dim_; ++k) in.at(i, 0, k) = static_cast<float>(obs(i, k));
      const spa::nn::Tensor3& out = net.evaluate(in, *tape_);
      for (int i = 0; i < n_; ++i)
        for (int k = 0; k < act_dim_; ++k) actions(i, k) = out.at(i, 0, k);
      const spa::StepResult& r = env_->step(actions);
      ++state_.env_steps;
      for (int i = 0; i < n_; ++i) e.returns[static_cast<std::size_t>(i)] += r.rewards[i];
      obs = r.observations;
      if (r.terminated || r.truncated) {
        e.outcome = r.outcome;
        e.length = r.t;
        break;
      }
    }
    for (double x : e.returns) e.mean_return += x / n_;
    return e;
  }

  spa::nn::Network& actor() const override { return *actor_; }
  std::vector<spa::nn::Network*> networks() const override { return {actor_.get()}; }
  // the actors are all this family learns; the exploration generator is the state's
  void save_model(spa::CheckpointWriter& out) const override {
    spa::save_tensors(out, "es.actor", actor_->params(), actor_->params().values());
  }
  void load_model(const spa::CheckpointReader& in, const spa::TrainerState&) override {
    spa::load_tensors(in, "es.actor", actor_->params(), actor_->params().values());
  }
  void load_weights(const spa::CheckpointReader& in) override {
    std::vector<float> values(actor_->params().values(), actor_->params().values() + actor_->params().size());
    spa::load_tensors(in, "es.actor", actor_->params(), values.data());
    std::copy(values.begin(), values.end(), actor_->params().values());
  }
  spa::TrainPhase starting_phase(spa::TrainPhase) const override { return spa::TrainPhase::kTrain; }
  std::int64_t episodes_total() const override { return tc_.episodes; }
  std::string train_columns() const override { return "accepted,return_before,return_candidate"; }

  std::unique_ptr<spa::nn::Network> actor_, candidate_;
  std::unique_ptr<spa::nn::Tape> tape_;
};

}  // namespace

void register_es() {
  spa::AlgorithmEntry e;
  e.name = "es";
  e.family = "es";
  e.kind = spa::RunKind::kCustom;
  e.summary = "(1+1) evolution strategy over the actors' parameters (examples/custom_algorithm)";
  // it reads the actors' widths, the runtime and the perturbation's sigma of the learner section
  for (const auto& row : spa::LearnerConfig{}.fields())
    if (row.name != "learner.algo" && row.name != "learner.actor_hidden" && row.name != "learner.backend" &&
        row.name != "learner.noise_sigma")
      e.unread.push_back(row.name);
  for (const char* k : {"ppo.*", "train.bc_episodes", "train.bc_iterations", "train.bc_eval_every", "train.bc_save_every",
                        "train.env_steps", "train.prior"})
    e.unread.emplace_back(k);
  e.make_run = [](const spa::TrainingInputs& in, std::filesystem::path dir) -> std::unique_ptr<spa::TrainingRun> {
    return std::make_unique<EsRun>(in, std::move(dir));
  };
  spa::register_algorithm(std::move(e));
}

}  // namespace es
