#include "learn/training_run.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "learn/network_backend.hpp"
#include "nn/cpu_isa.hpp"

namespace spa {

std::uint64_t training_episode_seed(std::uint64_t run_seed, std::int64_t episode) {
  return (std::uint64_t{1} << 62) | (run_seed << 32) | static_cast<std::uint64_t>(episode);
}

namespace {

constexpr double kSaturated = 0.99;      // |u0| above this counts as a saturated thrust output

double mean_or_nan(double sum, std::int64_t count) {
  return count > 0 ? sum / static_cast<double>(count) : std::numeric_limits<double>::quiet_NaN();
}

std::string train_csv_header(int n) {
  std::string h = "episode,seed,outcome,length";
  for (int i = 0; i < n; ++i) h += ",return_" + std::to_string(i);
  return h + ",updates,critic_loss,actor_loss,alpha,clone_fraction,thrust_abs_mean,"
             "thrust_saturation,noise_sigma,actor_grad_norm,q_pi,q_mu\n";
}

std::string eval_csv_header(const EpisodeSpec& spec) {
  std::string h = "episode,env_steps,updates,iteration";
  for (const auto& m : spec.metrics) h += "," + m.name + "," + m.name + "_se";
  return h + "\n";
}

}  // namespace

TrainingRun::TrainingRun(const LearnerConfig& learner, const TrainConfig& train,
                         const MultiAgentEnv& env, const Policy& mu, std::filesystem::path run_dir)
    : log_(spdlog::default_logger()),
      lc_(learner),
      tc_(train),
      env_(env.clone()),
      mu_(mu.clone()),
      dir_(std::move(run_dir)),
      n_(env.num_agents()),
      obs_dim_(env.observation_spec().dim()),
      act_dim_(env.action_spec().dim()),
      // the set critic reads the neighbours' actions: the buffer keeps who they were
      buffer_(std::make_unique<ReplayBuffer>(
          learner.buffer_capacity, n_, obs_dim_, act_dim_,
          shared_networks(learner) ? env.observation_spec().set_slice().members : 0)) {
  // three independent streams of the run seed; the subclass draws its networks from the first
  state_.explore_rng = Rng(mix64(train.seed) ^ 0x2002);
  state_.sample_rng = Rng(mix64(train.seed) ^ 0x3003);
}

TrainingRun::~TrainingRun() = default;

// --- setup and resume ------------------------------------------------------------------------

Json TrainingRun::fingerprint() const {
  Json train;
  to_json(train, tc_);
  // budget and bookkeeping may change between a run and its resumption
  for (const char* key : {"episodes", "env_steps", "bc_iterations", "threads", "save_every",
                          "bc_save_every", "progress_window"})
    train.erase(key);
  Json learner_json;
  to_json(learner_json, lc_);
  // matd3's fields change nothing under maddpg: left out there, so that a checkpoint of a
  // build before them resumes, and maddpg's checkpoints stay what they were
  if (lc_.base == BaseLearner::kMaddpg)
    for (const char* key : {"base", "target_noise_sigma", "target_noise_clip", "policy_delay"})
      learner_json.erase(key);
  // likewise the set network's fields under the per-agent MLP: a checkpoint of a build before
  // them resumes
  if (lc_.network == NetworkKind::kMlp)
    for (const char* key : {"network", "set_encoder"}) learner_json.erase(key);
  // the attention heads under any other network; and the backend always: it runs the same update,
  // and a run resumes under either
  if (lc_.network != NetworkKind::kAttention) learner_json.erase("attention_heads");
  learner_json.erase("backend");
  // 2: the replay buffer's queue of episode-ending observations (and learner.noise_type);
  // 3: train.csv's q_mu column
  return Json{{"format", "spa-marl trainer checkpoint 3"},
              {"learner", learner_json},
              {"train", train},
              {"num_agents", n_},
              {"obs_dim", obs_dim_},
              {"act_dim", act_dim_},
              {"max_episode_steps", env_->max_episode_steps()},
              {"mu", mu_->name()}};
}

void TrainingRun::start() {
  network_backend(lc_.backend).set_threads(tc_.threads);
  if (!train_csv_) {
    std::filesystem::create_directories(dir_.metrics());
    std::filesystem::create_directories(dir_.checkpoints());
    // the lengths are -1 in a fresh state (new files) and the checkpoint's after resume()
    train_csv_ = std::make_unique<CsvAppender>(dir_.train_csv(), train_csv_header(n_),
                                               state_.train_csv_bytes);
    eval_csv_ = std::make_unique<CsvAppender>(dir_.eval_csv(), eval_csv_header(env_->episode_spec()),
                                              state_.eval_csv_bytes);
  }
  started_ = std::chrono::steady_clock::now();
  episodes_at_start_ = state_.episode;
  iterations_at_start_ = state_.iteration;
  state_.phase = starting_phase(state_.phase);
  // the kernels' build changes speed only (every build gives the same bits); SPA_ISA forces one
  log_->info("training {} ({} agents, obs {}, act {}) from episode {}, kernels {}", lc_.algo, n_,
             obs_dim_, act_dim_, state_.episode, cpu_isa_summary());
}

void TrainingRun::resume(const std::filesystem::path& path) {
  CheckpointReader in(path);
  const std::string where = "cannot resume from '" + path.string() + "': ";
  if (!(in.flags() & kResumable))
    throw std::invalid_argument(where + "it is a policy snapshot without the replay buffer; "
                                "resume from checkpoints/latest.ckpt");
  // the fingerprint first: a checkpoint of another configuration or format says so, rather
  // than failing on a state field that format lacks
  Json saved;
  try {
    saved = Json::parse(in.get_text("fingerprint"));
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(where + "bad fingerprint record: " + e.what());
  }
  std::string differences;
  for (const auto& d : json_differences(saved, fingerprint(), "in the checkpoint"))
    differences += (differences.empty() ? "" : "; ") + d;
  if (!differences.empty())
    throw std::invalid_argument(where + "the checkpoint was written with another configuration "
                                "or shapes: " + differences);
  TrainerState state;
  try {
    state = trainer_state_from_json(Json::parse(in.get_text("state.json")), env_->episode_spec().metric_names());
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(where + "bad state record: " + e.what());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(where + "bad state record: " + e.what());
  }
  load_model(in);
  buffer_->restore_layout(state.buffer_layout);
  for (const auto& f : buffer_->fields()) in.get(f.name, f.data, f.bytes);
  state_ = std::move(state);
  if (state_.in_episode) {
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
  last_checkpoint_ = path;
  log_->info("resumed from {} at episode {}, {} env steps, {} iterations", path.string(),
             state_.episode, state_.env_steps, state_.iteration);
}

void TrainingRun::init_from(const std::filesystem::path& path) {
  if (state_.episode > 0 || state_.iteration > 0 || buffer_->size() > 0)
    throw std::logic_error("TrainingRun::init_from: the run has started already");
  CheckpointReader in(path);
  if (!(in.flags() & kResumable))
    throw std::invalid_argument("cannot start from '" + path.string() + "': it is a policy snapshot "
                                "without the networks' records; use checkpoints/latest.ckpt");
  try {
    load_weights(in);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("cannot start from '" + path.string() + "': " + e.what());
  }
  log_->info("networks from {}", path.string());
}

// --- playing episodes ------------------------------------------------------------------------

void TrainingRun::begin_episode() {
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

void TrainingRun::tally_thrust(const AgentArray& deterministic) {
  EpisodeTally& t = state_.tally;
  for (int i = 0; i < n_; ++i) {
    const double u0 = std::fabs(deterministic(i, 0));
    t.thrust_abs += u0;
    t.thrust_saturated += u0 > kSaturated ? 1.0 : 0.0;
    ++t.thrust_count;
  }
}

const StepResult& TrainingRun::step(const AgentArray& action) {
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

void TrainingRun::end_episode(const StepResult& r) {
  const EpisodeTally& t = state_.tally;
  std::string row = std::to_string(state_.episode) + "," +
                    std::to_string(training_episode_seed(tc_.seed, state_.episode)) + "," +
                    env_->episode_spec().outcome_name(r.outcome) + "," + std::to_string(r.t);
  double mean_return = 0.0;
  for (double ret : t.returns) {
    row += "," + format_number(ret);
    mean_return += ret / n_;
  }
  const auto per_update = [&](double sum) { return "," + format_number(mean_or_nan(sum, t.updates)); };
  row += "," + std::to_string(t.updates) + per_update(t.critic_loss) + per_update(t.actor_loss) +
         per_update(t.alpha) + per_update(t.clone_fraction) + "," +
         format_number(mean_or_nan(t.thrust_abs, t.thrust_count)) + "," +
         format_number(mean_or_nan(t.thrust_saturated, t.thrust_count)) + "," +
         format_number(sigma_) + per_update(t.actor_grad_norm) + per_update(t.q_pi) + "," +
         format_number(logs_q_mu() ? mean_or_nan(t.q_mu, t.updates)
                                   : std::numeric_limits<double>::quiet_NaN()) +
         "\n";
  train_csv_->append(row);
  state_.recent.emplace_back(r.outcome == env_->episode_spec().success_outcome, mean_return);
  while (static_cast<int>(state_.recent.size()) > tc_.progress_window) state_.recent.pop_front();
  ++state_.episode;
  state_.in_episode = false;
  state_.episode_actions.clear();
}

// --- evaluation and outputs ------------------------------------------------------------------

ActorWeights TrainingRun::actor_weights() const {
  const nn::Parameters& p = actor().params();
  ActorWeights w;
  w.shared = p.groups() == 1 && shared_networks(lc_);
  w.num_agents = w.shared ? 1 : n_;
  w.obs_dim = obs_dim_;
  w.act_dim = act_dim_;
  w.hidden = lc_.actor_hidden;
  w.params.assign(p.values(), p.values() + p.size());
  return w;
}

std::unique_ptr<ActorPolicy> TrainingRun::policy() const {
  return std::make_unique<ActorPolicy>(actor_weights(), lc_.algo + " actor");
}

void TrainingRun::periodic_eval(std::int64_t at) {
  EvalConfig ec;
  ec.episodes = tc_.eval_episodes;
  ec.seed_base = tc_.eval_seed_base;
  ec.threads = tc_.threads;
  const auto p = policy();
  state_.last_eval = evaluate(*env_, *p, ec).metrics;
  state_.has_eval = true;
  state_.last_eval_at = at;
  std::string row = std::to_string(state_.episode) + "," + std::to_string(state_.env_steps) + "," +
                    std::to_string(state_.updates) + "," + std::to_string(state_.iteration);
  std::string summary;
  for (std::size_t k = 0; k < state_.last_eval.names.size(); ++k) {
    const Metric& m = state_.last_eval.values[k];
    row += "," + format_number(m.mean) + "," + format_number(m.stderr_);
    summary += fmt::format("{}{} {:.3f}", k ? ", " : "", state_.last_eval.names[k], m.mean);
  }
  eval_csv_->append(row + "\n");
  // an RL run counts its updates, BC its fit's iterations
  if (is_behaviour_cloning(lc_))
    log_->info("eval after {} episodes, {} iterations: {}", state_.episode, state_.iteration, summary);
  else
    log_->info("eval after {} episodes, {} updates: {}", state_.episode, state_.updates, summary);
}

void TrainingRun::numerical_fault(const std::string& what) {
  const std::string msg =
      "numerical fault: " + what + " (episode " + std::to_string(state_.episode) + ", env step " +
      std::to_string(state_.env_steps) + "); the run stopped, " +
      (last_checkpoint_.empty() ? std::string("no checkpoint was written yet")
                                : "its last good checkpoint is " + last_checkpoint_.string());
  log_->error("{}", msg);
  write_results("numerical_fault", msg);
  throw NumericalFault(msg);
}

void TrainingRun::check_parameters() {
  for (nn::Network* net : networks()) {
    const nn::Parameters& p = net->params();
    if (!std::all_of(p.values(), p.values() + p.size(), [](float x) { return std::isfinite(x); }))
      numerical_fault("a non-finite network parameter");
  }
}

std::filesystem::path TrainingRun::save_checkpoint(const std::string& file, bool resumable) {
  check_parameters();
  // the snapshot fields of the state
  state_.obs = state_.in_episode ? std::vector<double>(obs_.data(), obs_.data() + obs_.size())
                                 : std::vector<double>();
  state_.buffer_layout = buffer_->layout();
  state_.train_csv_bytes = train_csv_->bytes();
  state_.eval_csv_bytes = eval_csv_->bytes();
  const auto path = dir_.checkpoint(file);
  CheckpointWriter out(path, resumable ? kResumable : 0);
  out.put("fingerprint", fingerprint().dump());
  out.put("state.json", to_json(state_).dump());
  const ActorWeights w = actor_weights();
  out.put("policy.json", Json{{"name", lc_.algo + " actor"},
                              {"num_agents", w.num_agents},
                              {"shared", w.shared},
                              {"obs_dim", obs_dim_},
                              {"act_dim", act_dim_},
                              {"hidden", w.hidden}}
                             .dump());
  out.put("policy.actor", w.params.data(), w.params.size() * sizeof(float));
  if (resumable) {
    save_model(out);
    for (const auto& f : buffer_->fields()) out.put(f.name, f.data, f.bytes);
  }
  out.commit();
  log_->debug("checkpoint {}", path.string());
  return path;
}

void TrainingRun::save_snapshot(const char* kind, std::int64_t at) {
  char name[48];
  std::snprintf(name, sizeof name, "%s_%09lld.ckpt", kind, static_cast<long long>(at));
  save_checkpoint(name, false);
  save_latest();
}

void TrainingRun::write_results(const std::string& status, const std::string& error) {
  Json j{{"status", status},
         {"algo", lc_.algo},
         {"episodes", state_.episode},
         {"env_steps", state_.env_steps},
         {"updates", state_.updates},
         {"bc_iterations", state_.iteration},
         {"checkpoint", last_checkpoint_.empty()
                            ? Json()
                            : Json(std::filesystem::relative(last_checkpoint_, dir_.root).string())},
         {"final_eval", state_.has_eval ? to_json(state_.last_eval) : Json()},
         {"final_eval_at", state_.last_eval_at}};
  if (!error.empty()) j["error"] = error;
  write_file_atomic(dir_.results(), j.dump(2) + "\n");
}

TrainProgress TrainingRun::progress() const {
  const EpisodeTally& t = state_.tally;
  TrainProgress p;
  p.phase = state_.phase;
  p.episode = state_.episode;
  p.episodes_total = episodes_total();
  p.iteration = state_.iteration;
  p.iterations_total = iterations_total();
  p.env_steps = state_.env_steps;
  p.updates = state_.updates;
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  if (wall > 0) {
    p.episodes_per_s = static_cast<double>(state_.episode - episodes_at_start_) / wall;
    p.iterations_per_s = static_cast<double>(state_.iteration - iterations_at_start_) / wall;
  }
  for (const auto& [success, ret] : state_.recent) {
    p.recent_success_rate += success ? 1.0 / state_.recent.size() : 0.0;
    p.recent_mean_reward += ret / state_.recent.size();
  }
  p.critic_loss = mean_or_nan(t.critic_loss, t.updates);
  p.actor_loss = mean_or_nan(t.actor_loss, t.updates);
  p.alpha = mean_or_nan(t.alpha, t.updates);
  p.clone_fraction = mean_or_nan(t.clone_fraction, t.updates);
  p.noise_sigma = sigma_;
  p.has_eval = state_.has_eval;
  p.last_eval = state_.last_eval;
  return p;
}

TrainResult TrainingRun::finish(TrainStatus status) {
  if (status == TrainStatus::kInterrupted) {
    log_->info("interrupted after {} episodes, {} env steps; writing a checkpoint",
               state_.episode, state_.env_steps);
    save_latest();
  } else {
    state_.phase = TrainPhase::kDone;
    // checkpoint first: a run resumed from it with a larger budget cuts the final-evaluation
    // row below and so writes the same eval.csv as a run that never stopped
    save_latest();
    // a final evaluation unless the last periodic one saw these very parameters
    if (evaluates() && state_.last_eval_at != eval_position()) periodic_eval(eval_position());
  }
  write_results(status == TrainStatus::kCompleted ? "completed" : "interrupted");
  TrainResult r;
  r.status = status;
  r.episodes = state_.episode;
  r.env_steps = state_.env_steps;
  r.updates = state_.updates;
  r.iterations = state_.iteration;
  r.checkpoint = last_checkpoint_;
  r.has_eval = state_.has_eval;
  r.last_eval = state_.last_eval;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  return r;
}

}  // namespace spa
