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

// train.csv's columns every run has; the algorithm's follow
std::string train_csv_header(int n) {
  std::string h = "episode,seed,outcome,length";
  for (int i = 0; i < n; ++i) h += ",return_" + std::to_string(i);
  return h + ",";
}

std::string eval_csv_header(const EpisodeSpec& spec) {
  std::string h = "episode,env_steps,updates,iteration";
  for (const auto& m : spec.metrics) h += "," + m.name + "," + m.name + "_se";
  return h + "\n";
}

}  // namespace

TrainingRun::TrainingRun(const TrainingInputs& in, std::filesystem::path run_dir)
    : log_(spdlog::default_logger()),
      lc_(in.learner),
      tc_(in.train),
      pc_(in.ppo),
      env_(in.env.clone()),
      mu_(in.mu.clone()),
      dir_(std::move(run_dir)),
      n_(in.env.num_agents()),
      obs_dim_(in.env.observation_spec().dim()),
      act_dim_(in.env.action_spec().dim()) {
  // independent streams of the run seed; the subclass draws its networks from 0x1001's
  state_.explore_rng = Rng(mix64(in.train.seed) ^ 0x2002);
  state_.sample_rng = Rng(mix64(in.train.seed) ^ 0x3003);
}

TrainingRun::~TrainingRun() = default;

// --- setup and resume ------------------------------------------------------------------------

void TrainingRun::fingerprint_algorithm(Json& fp) const {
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
  // a constant learning rate (the default, and every run before the decay existed) leaves the
  // field out, so that those checkpoints resume
  if (lc_.lr_decay_to == 1.0) learner_json.erase("lr_decay_to");
  fp["learner"] = learner_json;
}

Json TrainingRun::fingerprint() const {
  Json train;
  to_json(train, tc_);
  // budget and bookkeeping may change between a run and its resumption
  for (const char* key : {"episodes", "env_steps", "bc_iterations", "threads", "save_every",
                          "bc_save_every", "progress_window"})
    train.erase(key);
  // 2: the replay buffer's queue of episode-ending observations (and learner.noise_type);
  // 3: train.csv's q_mu column
  Json fp{{"format", "spa-marl trainer checkpoint 3"}};
  fingerprint_algorithm(fp);
  fp["train"] = train;
  fp["num_agents"] = n_;
  fp["obs_dim"] = obs_dim_;
  fp["act_dim"] = act_dim_;
  fp["max_episode_steps"] = env_->max_episode_steps();
  fp["mu"] = mu_->name();
  return fp;
}

void TrainingRun::start() {
  network_backend(lc_.backend).set_threads(tc_.threads);
  if (!train_csv_) {
    std::filesystem::create_directories(dir_.metrics());
    std::filesystem::create_directories(dir_.checkpoints());
    // the lengths are -1 in a fresh state (new files) and the checkpoint's after resume()
    train_csv_ = std::make_unique<CsvAppender>(dir_.train_csv(), train_csv_header(n_) + train_columns() + "\n",
                                               state_.train_csv_bytes);
    eval_csv_ = std::make_unique<CsvAppender>(dir_.eval_csv(), eval_csv_header(env_->episode_spec()),
                                              state_.eval_csv_bytes);
  }
  started_ = std::chrono::steady_clock::now();
  episodes_at_start_ = state_.episode;
  iterations_at_start_ = state_.iteration;
  state_.phase = starting_phase(state_.phase);
  // the kernels' build changes speed only (every build gives the same bits); SPA_ISA forces one
  log_->info("training {} ({} agents, obs {}, act {}; network {}, backend {}) from episode {}, kernels {}",
             lc_.algo, n_, obs_dim_, act_dim_, network_kind_name(lc_.network), backend_name(lc_.backend),
             state_.episode, cpu_isa_summary());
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
  // another family's checkpoint says so, not as a list of the fields the families do not share
  if (saved.contains("learner") && saved["learner"].contains("algo") && saved["learner"]["algo"].is_string()) {
    const std::string theirs = saved["learner"]["algo"].get<std::string>();
    const std::string their_family = has_algorithm(theirs) ? algorithm_entry(theirs).family : "unknown";
    const std::string our_family = algorithm_entry(lc_.algo).family;
    if (their_family != our_family)
      throw std::invalid_argument(where + "it is a checkpoint of learner.algo = " + theirs + " (the " + their_family +
                                  " family), and this run is " + lc_.algo + " (the " + our_family +
                                  " family): a run resumes only under its own algorithm");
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
  load_model(in, state);
  state_ = std::move(state);
  restore_episodes(where);
  last_checkpoint_ = path;
  log_->info("resumed from {} at episode {}, {} env steps, {} iterations", path.string(),
             state_.episode, state_.env_steps, state_.iteration);
}

void TrainingRun::init_from(const std::filesystem::path& path) {
  if (state_.episode > 0 || state_.iteration > 0 || state_.env_steps > 0)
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

// --- episodes' rows ------------------------------------------------------------------------

void TrainingRun::append_train_row(std::uint64_t seed, int outcome, int length, const std::vector<double>& returns,
                                   const std::string& values) {
  std::string row = std::to_string(state_.episode) + "," + std::to_string(seed) + "," +
                    env_->episode_spec().outcome_name(outcome) + "," + std::to_string(length);
  double mean_return = 0.0;
  for (double ret : returns) {
    row += "," + format_number(ret);
    mean_return += ret / n_;
  }
  train_csv_->append(row + values);
  state_.recent.emplace_back(outcome == env_->episode_spec().success_outcome, mean_return);
  while (static_cast<int>(state_.recent.size()) > tc_.progress_window) state_.recent.pop_front();
  ++state_.episode;
}

// --- evaluation and outputs ------------------------------------------------------------------

ActorWeights TrainingRun::actor_weights() const {
  // the DDPG family's and BC's actor: a tanh MLP of learner.actor_hidden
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
  prepare_state();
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
  if (resumable) save_model(out);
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
  p.env_steps_total = tc_.env_steps;
  p.has_eval = state_.has_eval;
  p.last_eval = state_.last_eval;
  fill_progress(p);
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
