#include "spa/learn/training_run.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#include "spa/learn/network_backend.hpp"
#include "spa/nn/cpu_isa.hpp"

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
                          "bc_save_every", "progress_window", "tensorboard"})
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
    if (tc_.tensorboard) open_tensorboard(state_.train_csv_bytes >= 0);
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
  const bool success = outcome == env_->episode_spec().success_outcome;
  state_.recent.emplace_back(success, mean_return);
  while (static_cast<int>(state_.recent.size()) > tc_.progress_window) state_.recent.pop_front();
  ++state_.episode;
  if (!tb_) return;
  // the window's sums: the return, the success, and the algorithm's columns as the row has them
  std::vector<double> window_values = {mean_return, success ? 1.0 : 0.0};
  for (const auto& field : split_csv_line(values.substr(values.empty() || values[0] != ',' ? 0 : 1)))
    window_values.push_back(field.empty() || field == "nan" ? std::nan("") : std::strtod(field.c_str(), nullptr));
  add_to_window(window_values);
  if (state_.episode % tc_.progress_window == 0) write_window();
}

// --- TensorBoard ------------------------------------------------------------------------------

namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// the hyper-parameters of a section as the HParams dashboard's (section.key: number, string or
// flag; lists as their JSON text)
void add_hparams(std::vector<HParam>& out, const std::string& section, const Json& j) {
  for (const auto& item : j.items()) {
    const std::string name = section + "." + item.key();
    const Json& v = item.value();
    if (v.is_boolean()) out.push_back({name, v.get<bool>()});
    else if (v.is_number()) out.push_back({name, v.get<double>()});
    else if (v.is_string()) out.push_back({name, v.get<std::string>()});
    else out.push_back({name, v.dump()});
  }
}

}  // namespace

template <class F>
void TrainingRun::tb(F&& f) {
  if (!tb_) return;
  try {
    f(*tb_);
  } catch (const std::exception& e) {
    log_->warn("TensorBoard events stop here ({}); training goes on, its CSVs and checkpoints as ever", e.what());
    tb_.reset();
  }
}

void TrainingRun::open_tensorboard(bool resumed) {
  const auto dir = dir_.root / "tb";
  // a resume: the events the earlier process wrote after this checkpoint go, so that no step is
  // written twice; an evaluation at the checkpoint's own step stays only when the checkpoint
  // holds it (a periodic one; a completed run's final evaluation follows its checkpoint)
  if (resumed) {
    try {
      const bool eval_at_checkpoint = state_.has_eval && state_.last_eval_at == eval_position();
      for (const auto& f : trim_event_files(dir, state_.env_steps, eval_at_checkpoint ? "" : "eval/"))
        log_->info("TensorBoard events after the checkpoint removed from {}", f.string());
    } catch (const std::exception& e) {
      log_->warn("the TensorBoard events of before could not be cut back to the checkpoint ({})", e.what());
    }
  }
  try {
    tb_ = std::make_unique<EventFileWriter>(dir, now_s());
  } catch (const std::exception& e) {
    log_->warn("no TensorBoard events ({}); training goes on, its CSVs and checkpoints as ever", e.what());
    return;
  }
  window_.names = {"return", "success"};
  for (const auto& c : split_csv_line(train_columns())) window_.names.push_back(c);
  window_.sums.assign(window_.names.size(), 0.0);
  window_.counts.assign(window_.names.size(), 0);
  window_.since = std::chrono::steady_clock::now();
  window_.updates_at_start = state_.updates;
  if (!resumed) {
    std::vector<HParam> hp;
    Json learner, train;
    fingerprint_algorithm(learner);  // the learner fields the algorithm reads (and ppo's)
    for (const auto& item : learner.items())
      if (item.value().is_object()) add_hparams(hp, item.key(), item.value());
    to_json(train, tc_);
    add_hparams(hp, "train", train);
    hp.push_back({"env.num_agents", static_cast<double>(n_)});
    tb([&](EventFileWriter& w) { w.hparams(hp, "", now_s()); });
    return;
  }
  // the window in progress at the checkpoint, from train.csv's rows since its last multiple
  const std::int64_t in_window = state_.episode % tc_.progress_window;
  if (in_window == 0) return;
  const CsvTable t = read_csv_table(dir_.train_csv());
  std::vector<int> column(window_.names.size(), -1);
  std::vector<int> returns;
  int outcome_col = -1;
  for (int k = 0; k < static_cast<int>(t.header.size()); ++k) {
    if (t.header[k].rfind("return_", 0) == 0) returns.push_back(k);
    if (t.header[k] == "outcome") outcome_col = k;
    for (std::size_t c = 2; c < window_.names.size(); ++c)
      if (t.header[k] == window_.names[c]) column[c] = k;
  }
  const std::string success_name = env_->episode_spec().outcome_name(env_->episode_spec().success_outcome);
  for (std::size_t r = t.rows.size() - static_cast<std::size_t>(std::min<std::int64_t>(in_window, t.rows.size()));
       r < t.rows.size(); ++r) {
    const auto& f = t.rows[r].fields;
    std::vector<double> values(window_.names.size(), std::nan(""));
    double mean_return = 0.0;
    for (int k : returns) mean_return += std::strtod(f[k].c_str(), nullptr) / static_cast<double>(returns.size());
    values[0] = mean_return;
    values[1] = outcome_col >= 0 && f[outcome_col] == success_name ? 1.0 : 0.0;
    for (std::size_t c = 2; c < values.size(); ++c)
      if (column[c] >= 0 && f[column[c]] != "nan") values[c] = std::strtod(f[column[c]].c_str(), nullptr);
    add_to_window(values);
  }
}

void TrainingRun::add_to_window(const std::vector<double>& values) {
  for (std::size_t c = 0; c < values.size() && c < window_.sums.size(); ++c)
    if (std::isfinite(values[c])) {
      window_.sums[c] += values[c];
      ++window_.counts[c];
    }
}

void TrainingRun::write_window() {
  const auto now = std::chrono::steady_clock::now();
  const double seconds = std::chrono::duration<double>(now - window_.since).count();
  const double wall = now_s();
  tb([&](EventFileWriter& w) {
    for (std::size_t c = 0; c < window_.names.size(); ++c)
      if (window_.counts[c] > 0)
        w.scalar("train/" + window_.names[c], state_.env_steps, window_.sums[c] / static_cast<double>(window_.counts[c]),
                 wall);
    if (seconds > 0)
      w.scalar("train/updates_per_s", state_.env_steps, static_cast<double>(state_.updates - window_.updates_at_start) / seconds,
               wall);
    w.flush();
  });
  std::fill(window_.sums.begin(), window_.sums.end(), 0.0);
  std::fill(window_.counts.begin(), window_.counts.end(), 0);
  window_.since = now;
  window_.updates_at_start = state_.updates;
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
  tb([&](EventFileWriter& w) {
    const double wall = now_s();
    for (std::size_t k = 0; k < state_.last_eval.names.size(); ++k) {
      w.scalar("eval/" + state_.last_eval.names[k], state_.env_steps, state_.last_eval.values[k].mean, wall);
      w.scalar("eval/" + state_.last_eval.names[k] + "_se", state_.env_steps, state_.last_eval.values[k].stderr_, wall);
    }
    w.flush();
  });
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
  tb([](EventFileWriter& w) { w.flush(); });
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
