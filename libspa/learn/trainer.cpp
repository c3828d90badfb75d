// Trainer: one run (RL loop or BC pipeline, training_run.hpp) or a pack of them in lock-step.

#include "spa/learn/trainer.hpp"

#include "spa/learn/learner.hpp"
#include "spa/learn/ppo_learner.hpp"
#include "spa/learn/training_run.hpp"
#include "spa/nn/cpu_isa.hpp"

namespace spa {

std::filesystem::path latest_checkpoint(const std::filesystem::path& run_dir) {
  return RunDir(run_dir).latest_checkpoint();
}

struct Trainer::Impl {
  std::unique_ptr<TrainingRun> run;
};

Trainer::Trainer(const LearnerConfig& learner, const TrainConfig& train, const MultiAgentEnv& env,
                 const Policy& mu, std::filesystem::path run_dir, const PpoConfig& ppo)
    : impl_(std::make_unique<Impl>()) {
  learner.validate();
  train.validate();
  ppo.validate();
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
  validate_with_train(ppo, train.env_steps, run_kind(resolved) == RunKind::kOnPolicy);
  impl_->run = make_training_run(TrainingInputs{resolved, train, ppo, env, mu}, std::move(run_dir));
}

std::unique_ptr<TrainingRun> make_training_run(const TrainingInputs& inputs, std::filesystem::path run_dir) {
  const AlgorithmEntry& entry = algorithm_entry(inputs.learner.algo);
  if (entry.make_run) return entry.make_run(inputs, std::move(run_dir));
  switch (entry.kind) {
    case RunKind::kOffPolicy: return make_rl_loop(inputs, std::move(run_dir));
    case RunKind::kBehaviourCloning: return make_bc_pipeline(inputs, std::move(run_dir));
    case RunKind::kOnPolicy: return make_ppo_run(inputs, std::move(run_dir));
    case RunKind::kCustom: break;  // an outside family's: register_algorithm requires its make_run
  }
  throw std::logic_error("make_training_run: an unknown kind of run");
}

void check_init_from(const TrainingInputs& in, const std::filesystem::path& checkpoint) {
  const AlgorithmEntry& entry = algorithm_entry(in.learner.algo);
  if (entry.kind == RunKind::kBehaviourCloning)
    throw std::invalid_argument("--init-from starts an RL algorithm's networks; learner.algo = " + in.learner.algo +
                                " fits its actors to mu's data from scratch");
  const CheckpointReader reader(checkpoint);
  if (!(reader.flags() & kResumable))
    throw std::invalid_argument("it is a policy snapshot without the networks' records; use checkpoints/latest.ckpt");
  // another family's networks are refused as such, not as a missing tensor
  try {
    const Json saved = Json::parse(reader.get_text("fingerprint"));
    const std::string theirs = saved.at("learner").at("algo").get<std::string>();
    const std::string family = has_algorithm(theirs) ? algorithm_entry(theirs).family : "unknown";
    if (family != entry.family)
      throw std::invalid_argument("it is a checkpoint of learner.algo = " + theirs + " (the " + family + " family), and " +
                                  in.learner.algo + " of the " + entry.family +
                                  " family starts only from its own family's networks");
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("its fingerprint record is unreadable: ") + e.what());
  }
  const int n = in.env.num_agents(), obs = in.env.observation_spec().dim(), act = in.env.action_spec().dim();
  Rng rng(0);
  try {
    if (entry.make_run) {
      // an outside family: its own run, built in memory (nothing is written before start())
      make_training_run(in, checkpoint.parent_path())->init_from(checkpoint);
    } else if (entry.kind == RunKind::kOnPolicy) {
      PpoLearner probe(in.ppo, in.learner, entry.value_input, n, obs, act, rng, in.env.observation_spec().set_slice());
      probe.load_weights(reader);
    } else {
      Learner probe(in.learner, n, obs, act, rng, in.env.observation_spec().set_slice());
      probe.load_weights(reader);
    }
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("its networks do not fit this run's (") + e.what() +
                                "); the shapes follow the env's observation and action sizes, the network kind "
                                "and the hidden widths, and only the set network's do not depend on the number of agents");
  }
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
