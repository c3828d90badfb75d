// Trainer: one run (RL loop or BC pipeline, training_run.hpp) or a pack of them in lock-step.

#include "learn/trainer.hpp"

#include "learn/training_run.hpp"
#include "nn/cpu_isa.hpp"

namespace spa {

std::filesystem::path latest_checkpoint(const std::filesystem::path& run_dir) {
  return RunDir(run_dir).latest_checkpoint();
}

struct Trainer::Impl {
  std::unique_ptr<TrainingRun> run;
};

Trainer::Trainer(const LearnerConfig& learner, const TrainConfig& train, const MultiAgentEnv& env,
                 const Policy& mu, std::filesystem::path run_dir)
    : impl_(std::make_unique<Impl>()) {
  learner.validate();
  train.validate();
  if (!std::filesystem::is_directory(run_dir))
    throw std::invalid_argument("run directory '" + run_dir.string() + "' does not exist");
  const int n = env.num_agents();
  const int obs_dim = env.observation_spec().dim();
  const int act_dim = env.action_spec().dim();
  if (n < 1 || obs_dim < 1 || act_dim < 1)
    throw std::invalid_argument("the env declares " + std::to_string(n) + " agents, obs_dim " +
                                std::to_string(obs_dim) + ", act_dim " + std::to_string(act_dim) +
                                ": expected all >= 1");
  // before any file is written: a spec that does not hold would fail at the first evaluation,
  // a bad SPA_ISA at the first update
  env.episode_spec().validate();
  cpu_isa();
  // the periodic component the learner wraps: the one the env declares (learner.angle_component
  // = auto, the default), or a number given, which must equal it
  const auto& periodic = env.action_spec().periodic;
  int declared = -1;
  for (int k = 0; k < static_cast<int>(periodic.size()); ++k)
    if (periodic[k]) declared = k;
  LearnerConfig resolved = learner;
  if (!learner.angle_component) {
    resolved.angle_component = declared;
  } else if (!periodic.empty() && *learner.angle_component != declared) {
    throw std::invalid_argument(
        "invalid learner.angle_component = " + std::to_string(*learner.angle_component) +
        ": the env's periodic action component is " + std::to_string(declared) +
        " (-1: none; env.action_mode sets it); set learner.angle_component=auto (or " +
        std::to_string(declared) + ")");
  }
  if (*resolved.angle_component >= act_dim)
    throw std::invalid_argument("invalid learner.angle_component = " +
                                std::to_string(*resolved.angle_component) +
                                ": expected -1 or an action index < " + std::to_string(act_dim));
  impl_->run = is_behaviour_cloning(resolved)
                   ? make_bc_pipeline(resolved, train, env, mu, std::move(run_dir))
                   : make_rl_loop(resolved, train, env, mu, std::move(run_dir));
}

Trainer::~Trainer() = default;

void Trainer::resume(const std::filesystem::path& checkpoint_or_run_dir) {
  impl_->run->resume(std::filesystem::is_directory(checkpoint_or_run_dir)
                         ? latest_checkpoint(checkpoint_or_run_dir)
                         : checkpoint_or_run_dir);
}

void Trainer::init_from(const std::filesystem::path& checkpoint_or_run_dir) {
  impl_->run->init_from(std::filesystem::is_directory(checkpoint_or_run_dir)
                            ? latest_checkpoint(checkpoint_or_run_dir)
                            : checkpoint_or_run_dir);
}

TrainResult Trainer::run(const ProgressCallback& progress, const std::atomic<bool>* stop) {
  TrainingRun& r = *impl_->run;
  r.start();
  while (r.advance(progress))
    if (stop && stop->load()) return r.finish(TrainStatus::kInterrupted);
  return r.finish(TrainStatus::kCompleted);
}

std::vector<TrainResult> Trainer::run_pack(const std::vector<Trainer*>& runs,
                                           const PackProgressCallback& progress,
                                           const std::atomic<bool>* stop) {
  const std::size_t K = runs.size();
  std::vector<TrainResult> results(K);
  std::vector<ProgressCallback> reports(K);
  std::vector<bool> active(K, true);
  for (std::size_t k = 0; k < K; ++k) {
    if (progress) reports[k] = [&progress, k](const TrainProgress& p) { progress(k, p); };
    runs[k]->impl_->run->start();
  }
  for (std::size_t left = K; left > 0;) {
    // lock-step: one unit of work of every run still going
    for (std::size_t k = 0; k < K; ++k) {
      if (!active[k]) continue;
      TrainingRun& r = *runs[k]->impl_->run;
      try {
        if (r.advance(reports[k])) continue;
        results[k] = r.finish(TrainStatus::kCompleted);
      } catch (const NumericalFault& e) {
        // it ends its own run (results.json says so); the others go on
        results[k].status = TrainStatus::kNumericalFault;
        results[k].error = e.what();
      }
      active[k] = false;
      --left;
    }
    if (left > 0 && stop && stop->load()) {
      for (std::size_t k = 0; k < K; ++k)
        if (active[k]) results[k] = runs[k]->impl_->run->finish(TrainStatus::kInterrupted);
      break;
    }
  }
  return results;
}

std::unique_ptr<ActorPolicy> Trainer::policy() const { return impl_->run->policy(); }

void Trainer::set_logger(std::shared_ptr<spdlog::logger> logger) {
  if (logger) impl_->run->set_logger(std::move(logger));
}

}  // namespace spa
