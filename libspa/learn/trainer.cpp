// The episode loop of Algorithm 1, the BC pipeline, the run-directory outputs and checkpoints.
//
// Determinism: every random number comes from three spa::Rng streams derived from train.seed
// (network initialisation, exploration noise, mini-batch sampling) and every episode from its
// seed, so a run is a function of its configs. A checkpoint holds everything that evolves: the
// networks, target networks, Adam moments, the replay buffer, both live Rng states, counters, the
// recent-episode window and the byte sizes of the metrics files. A checkpoint taken inside an
// episode also keeps that episode's actions: resuming resets the env with the episode's seed and
// replays them, which restores the env exactly without any env-specific snapshot.

#include "learn/trainer.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <stdexcept>

#include "learn/action_box.hpp"
#include "learn/behaviour_cloning.hpp"
#include "learn/checkpoint_file.hpp"
#include "learn/learner.hpp"
#include "learn/replay_buffer.hpp"

namespace spa {

namespace {

constexpr std::uint32_t kResumable = 1;  // checkpoint flag: holds the replay buffer
constexpr std::int64_t kFitProgressEvery = 1000;
constexpr double kSaturated = 0.99;      // |u0| above this counts as a saturated thrust output

std::string num(double v) {
  if (!std::isfinite(v)) return "nan";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

double mean_or_nan(double sum, std::int64_t count) {
  return count > 0 ? sum / static_cast<double>(count) : std::nan("");
}

// what one episode adds up, for its train.csv row
struct EpisodeTally {
  std::vector<double> returns;
  std::int64_t updates = 0;
  double critic_loss = 0.0, actor_loss = 0.0, alpha = 0.0, clone_fraction = 0.0;
  double actor_grad_norm = 0.0, q_pi = 0.0, q_mu = 0.0;  // q_mu: see Learner::evaluates_q_mu
  std::int64_t thrust_count = 0;
  double thrust_abs = 0.0, thrust_saturated = 0.0;

  Json to_json() const {
    return Json{{"returns", returns},         {"updates", updates},
                {"critic_loss", critic_loss}, {"actor_loss", actor_loss},
                {"alpha", alpha},             {"clone_fraction", clone_fraction},
                {"actor_grad_norm", actor_grad_norm}, {"q_pi", q_pi},
                {"q_mu", q_mu},
                {"thrust_count", thrust_count}, {"thrust_abs", thrust_abs},
                {"thrust_saturated", thrust_saturated}};
  }
  void from_json(const Json& j) {
    returns = j.at("returns").get<std::vector<double>>();
    updates = j.at("updates").get<std::int64_t>();
    critic_loss = j.at("critic_loss").get<double>();
    actor_loss = j.at("actor_loss").get<double>();
    alpha = j.at("alpha").get<double>();
    clone_fraction = j.at("clone_fraction").get<double>();
    actor_grad_norm = j.at("actor_grad_norm").get<double>();
    q_pi = j.at("q_pi").get<double>();
    q_mu = j.at("q_mu").get<double>();
    thrust_count = j.at("thrust_count").get<std::int64_t>();
    thrust_abs = j.at("thrust_abs").get<double>();
    thrust_saturated = j.at("thrust_saturated").get<double>();
  }
};

Json rng_json(const Rng& rng) { return Json(rng.state()); }
void rng_from_json(const Json& j, Rng& rng) { rng.set_state(j.get<Rng::State>()); }

// the keys of two JSON objects whose values differ, "a.b" style
void diff_keys(const Json& a, const Json& b, const std::string& prefix, std::string& out) {
  if (a.is_object() && b.is_object()) {
    for (const auto& item : a.items()) {
      const std::string key = prefix.empty() ? item.key() : prefix + "." + item.key();
      if (!b.contains(item.key())) out += (out.empty() ? "" : ", ") + key + " (missing)";
      else diff_keys(item.value(), b.at(item.key()), key, out);
    }
    for (const auto& item : b.items())
      if (!a.contains(item.key()))
        out += (out.empty() ? "" : ", ") + (prefix.empty() ? item.key() : prefix + "." + item.key()) +
               " (not in this run)";
    return;
  }
  if (a != b) out += (out.empty() ? "" : ", ") + prefix + " = " + a.dump() + " in the checkpoint, " +
                     b.dump() + " now";
}

}  // namespace

std::uint64_t training_episode_seed(std::uint64_t run_seed, std::int64_t episode) {
  return (std::uint64_t{1} << 62) | (run_seed << 32) | static_cast<std::uint64_t>(episode);
}

std::filesystem::path latest_checkpoint(const std::filesystem::path& run_dir) {
  return run_dir / "checkpoints" / "latest.ckpt";
}

struct Trainer::Impl {
  std::shared_ptr<spdlog::logger> log = spdlog::default_logger();
  LearnerConfig lc;
  TrainConfig tc;
  std::unique_ptr<MultiAgentEnv> env;
  std::unique_ptr<Policy> mu;
  std::filesystem::path run_dir;
  int n = 0, obs_dim = 0, act_dim = 0;
  bool bc = false;

  std::unique_ptr<Learner> learner;
  std::unique_ptr<BehaviourCloning> cloner;
  std::unique_ptr<ReplayBuffer> buffer;
  Rng explore_rng, sample_rng;

  // counters and the episode in progress
  std::string phase;
  std::int64_t episode = 0, env_steps = 0, updates = 0, iteration = 0;
  bool in_episode = false;
  std::vector<double> episode_actions;  // the actions of the episode in progress, for resume
  EpisodeTally tally;
  std::deque<std::pair<bool, double>> recent;  // (success, mean return) of the last episodes
  bool has_eval = false;
  EvalMetrics last_eval;
  std::int64_t last_eval_at = -1;  // episode (RL) or iteration (BC) of last_eval

  AgentArray obs, mu_obs, mu_next, action, actor_action;
  double sigma = 0.0;
  std::vector<double> ou_state;  // learner.noise_type = ou: the process, [n * act_dim]

  // outputs
  std::FILE* train_csv = nullptr;
  std::FILE* eval_csv = nullptr;
  std::int64_t resumed_train_bytes = -1, resumed_eval_bytes = -1;
  std::filesystem::path last_checkpoint;
  std::chrono::steady_clock::time_point started;
  std::int64_t episodes_at_start = 0, iterations_at_start = 0;

  ~Impl() {
    if (train_csv) std::fclose(train_csv);
    if (eval_csv) std::fclose(eval_csv);
  }

  // --- setup ---------------------------------------------------------------------------------

  Json fingerprint() const {
    Json train;
    to_json(train, tc);
    // budget and bookkeeping may change between a run and its resumption
    for (const char* key : {"episodes", "bc_iterations", "threads", "save_every", "bc_save_every",
                            "progress_window"})
      train.erase(key);
    Json learner_json;
    to_json(learner_json, lc);
    // matd3's fields change nothing under maddpg: left out there, so that a checkpoint of a
    // build before them resumes, and maddpg's checkpoints stay what they were
    if (lc.base == BaseLearner::kMaddpg)
      for (const char* key : {"base", "target_noise_sigma", "target_noise_clip", "policy_delay"})
        learner_json.erase(key);
    // 2: the replay buffer's queue of episode-ending observations (and learner.noise_type);
    // 3: train.csv's q_mu column
    return Json{{"format", "spa-marl trainer checkpoint 3"},
                {"learner", learner_json},
                {"train", train},
                {"num_agents", n},
                {"obs_dim", obs_dim},
                {"act_dim", act_dim},
                {"max_episode_steps", env->max_episode_steps()},
                {"mu", mu->name()}};
  }

  void open_metrics() {
    const auto dir = run_dir / "metrics";
    std::filesystem::create_directories(dir);
    std::filesystem::create_directories(run_dir / "checkpoints");
    auto open = [&](const char* name, std::int64_t keep_bytes, const std::string& header) {
      const auto path = dir / name;
      std::FILE* f = nullptr;
      if (keep_bytes >= 0) {
        // resumed: cut the rows written after the checkpoint, then append
        std::error_code ec;
        const auto size = std::filesystem::exists(path) ? std::filesystem::file_size(path, ec) : 0;
        if (static_cast<std::int64_t>(size) < keep_bytes)
          throw std::invalid_argument("cannot resume: '" + path.string() + "' has " +
                                      std::to_string(size) + " bytes, the checkpoint expects at least " +
                                      std::to_string(keep_bytes));
        std::filesystem::resize_file(path, static_cast<std::uintmax_t>(keep_bytes));
        f = std::fopen(path.c_str(), "ab");
      } else {
        f = std::fopen(path.c_str(), "wb");
        if (f) std::fputs(header.c_str(), f);
      }
      if (!f) throw std::runtime_error("cannot write '" + path.string() + "'");
      std::fflush(f);
      return f;
    };
    std::string train_header = "episode,seed,outcome,length";
    for (int i = 0; i < n; ++i) train_header += ",return_" + std::to_string(i);
    train_header +=
        ",updates,critic_loss,actor_loss,alpha,clone_fraction,thrust_abs_mean,thrust_saturation,"
        "noise_sigma,actor_grad_norm,q_pi,q_mu\n";
    std::string eval_header = "episode,env_steps,updates,iteration";
    for (const auto& name : metric_names()) eval_header += "," + name + "," + name + "_se";
    eval_header += "\n";
    train_csv = open("train.csv", resumed_train_bytes, train_header);
    eval_csv = open("eval.csv", resumed_eval_bytes, eval_header);
  }

  // --- acting --------------------------------------------------------------------------------

  double noise_sigma(std::int64_t e) const {
    return std::max(lc.noise_sigma_min, lc.noise_sigma * std::pow(lc.noise_decay, static_cast<double>(e)));
  }

  void begin_episode() {
    obs = env->reset(training_episode_seed(tc.seed, episode));
    mu->act(obs, mu_obs);
    tally = EpisodeTally{};
    tally.returns.assign(n, 0.0);
    episode_actions.clear();
    // Algorithm 1: "initialise a random process N" with every episode
    ou_state.assign(static_cast<std::size_t>(n * act_dim), 0.0);
    in_episode = true;
  }

  // a = pi(o) + N(0, sigma^2): thrust clipped to [-1, 1], the angle wrapped into [-1, 1)
  void choose_action() {
    if (bc) {
      action = mu_obs;  // BC data: mu itself acts
    } else {
      learner->act(obs, actor_action);
      action = actor_action;
      const bool ou = lc.noise_type == NoiseType::kOu;
      for (Eigen::Index k = 0; k < action.size(); ++k) {
        const bool periodic = static_cast<int>(k % act_dim) == lc.angle_component;
        double noise = sigma * explore_rng.normal();
        // OU: the Gaussian draw is the increment; the process itself is the noise
        if (ou) noise = ou_step(ou_state[k], lc.ou_theta, noise);
        action.data()[k] = to_box(action.data()[k] + noise, periodic);
      }
    }
    const AgentArray& deterministic = bc ? mu_obs : actor_action;
    for (int i = 0; i < n; ++i) {
      const double u0 = std::fabs(deterministic(i, 0));
      tally.thrust_abs += u0;
      tally.thrust_saturated += u0 > kSaturated ? 1.0 : 0.0;
      ++tally.thrust_count;
    }
  }

  // one env step of Algorithm 1; returns the outcome when the episode ended
  bool step_once(Outcome& outcome, int& length) {
    choose_action();
    const StepResult& r = env->step(action);
    mu->act(r.observations, mu_next);
    buffer->add(obs, action, r.rewards, r.observations, mu_obs, mu_next, r.terminated,
                r.truncated);
    episode_actions.insert(episode_actions.end(), action.data(), action.data() + action.size());
    for (int i = 0; i < n; ++i) tally.returns[i] += r.rewards[i];
    ++env_steps;
    // one update of every agent each update_every env steps, after the warm-up
    if (!bc && buffer->size() >= lc.warmup_transitions && env_steps % lc.update_every == 0) {
      const UpdateStats s = learner->update(*buffer, sample_rng);
      // a non-finite loss poisons every later update: stop, keeping the last good checkpoint
      if (!std::isfinite(s.critic_loss) || !std::isfinite(s.actor_loss))
        numerical_fault("critic loss " + num(s.critic_loss) + ", actor loss " + num(s.actor_loss) +
                        " at update " + std::to_string(updates + 1));
      ++updates;
      ++tally.updates;
      tally.critic_loss += s.critic_loss;
      tally.actor_loss += s.actor_loss;
      tally.alpha += s.alpha;
      tally.clone_fraction += s.clone_fraction;
      tally.actor_grad_norm += s.actor_grad_norm;
      tally.q_pi += s.q_mean;
      if (learner->evaluates_q_mu()) tally.q_mu += s.q_mu_mean;
    }
    obs = r.observations;
    mu_obs = mu_next;
    outcome = r.outcome;
    length = r.t;
    return r.terminated || r.truncated;
  }

  void finish_episode(Outcome outcome, int length) {
    std::string row = std::to_string(episode) + "," +
                      std::to_string(training_episode_seed(tc.seed, episode)) + "," +
                      outcome_name(outcome) + "," + std::to_string(length);
    double mean_return = 0.0;
    for (double r : tally.returns) {
      row += "," + num(r);
      mean_return += r / n;
    }
    row += "," + std::to_string(tally.updates) + "," + num(mean_or_nan(tally.critic_loss, tally.updates)) +
           "," + num(mean_or_nan(tally.actor_loss, tally.updates)) + "," +
           num(mean_or_nan(tally.alpha, tally.updates)) + "," +
           num(mean_or_nan(tally.clone_fraction, tally.updates)) + "," +
           num(mean_or_nan(tally.thrust_abs, tally.thrust_count)) + "," +
           num(mean_or_nan(tally.thrust_saturated, tally.thrust_count)) + "," + num(sigma) + "," +
           num(mean_or_nan(tally.actor_grad_norm, tally.updates)) + "," +
           num(mean_or_nan(tally.q_pi, tally.updates)) + "," +
           num(!bc && learner->evaluates_q_mu() ? mean_or_nan(tally.q_mu, tally.updates)
                                               : std::numeric_limits<double>::quiet_NaN()) + "\n";
    std::fputs(row.c_str(), train_csv);
    std::fflush(train_csv);
    recent.emplace_back(outcome == Outcome::kSuccess, mean_return);
    while (static_cast<int>(recent.size()) > tc.progress_window) recent.pop_front();
    ++episode;
    in_episode = false;
    episode_actions.clear();
  }

  // --- evaluation and outputs ----------------------------------------------------------------

  ActorWeights actor_weights() const {
    BatchedMlp& actor = bc ? cloner->actor() : learner->actor();
    ActorWeights w;
    w.num_agents = n;
    w.obs_dim = obs_dim;
    w.act_dim = act_dim;
    w.hidden = lc.actor_hidden;
    const float* p = actor->flat().data_ptr<float>();
    w.params.assign(p, p + actor->flat().numel());
    return w;
  }

  std::unique_ptr<ActorPolicy> policy() const {
    return std::make_unique<ActorPolicy>(actor_weights(), lc.algo + " actor");
  }

  void periodic_eval(std::int64_t at) {
    EvalConfig ec;
    ec.episodes = tc.eval_episodes;
    ec.seed_base = tc.eval_seed_base;
    ec.threads = tc.threads;
    const auto p = policy();
    last_eval = evaluate(*env, *p, ec).metrics;
    has_eval = true;
    last_eval_at = at;
    std::string row = std::to_string(episode) + "," + std::to_string(env_steps) + "," +
                      std::to_string(updates) + "," + std::to_string(iteration);
    for (std::size_t k = 0; k < metric_names().size(); ++k) {
      const Metric& m = metric_at(last_eval, k);
      row += "," + num(m.mean) + "," + num(m.stderr_);
    }
    row += "\n";
    std::fputs(row.c_str(), eval_csv);
    std::fflush(eval_csv);
    log->info("eval after {} episodes, {} iterations: success {:.3f}, reward {:.3f}", episode,
                 iteration, last_eval.success_rate.mean, last_eval.reward.mean);
  }

  Json state_json() {
    std::fflush(train_csv);
    std::fflush(eval_csv);
    Json eval_json = has_eval ? to_json(last_eval) : Json();
    return Json{{"phase", phase},
                {"episode", episode},
                {"env_steps", env_steps},
                {"updates", updates},
                {"iteration", iteration},
                {"in_episode", in_episode},
                {"episode_actions", episode_actions},
                {"ou_state", ou_state},
                {"obs", in_episode ? std::vector<double>(obs.data(), obs.data() + obs.size())
                                   : std::vector<double>()},
                {"tally", tally.to_json()},
                {"recent", recent},
                {"explore_rng", rng_json(explore_rng)},
                {"sample_rng", rng_json(sample_rng)},
                {"buffer_layout", buffer->layout()},
                {"train_csv_bytes", std::ftell(train_csv)},
                {"eval_csv_bytes", std::ftell(eval_csv)},
                {"has_eval", has_eval},
                {"last_eval", eval_json},
                {"last_eval_at", last_eval_at}};
  }

  /// Logs the fault with where it happened, marks results.json and throws NumericalFault. No
  /// checkpoint is written after it, so checkpoints/latest.ckpt stays the last good state.
  [[noreturn]] void numerical_fault(const std::string& what) {
    const std::string msg = "numerical fault: " + what + " (episode " + std::to_string(episode) +
                            ", env step " + std::to_string(env_steps) + "); the run stopped, " +
                            (last_checkpoint.empty() ? std::string("no checkpoint was written yet")
                                                     : "its last good checkpoint is " + last_checkpoint.string());
    log->error("{}", msg);
    write_results("numerical_fault", msg);
    throw NumericalFault(msg);
  }

  /// Every parameter of every network finite (checked before a checkpoint is written).
  void check_parameters() {
    std::vector<BatchedMlp*> nets;
    if (bc) nets = {&cloner->actor()};
    else nets = {&learner->actor(), &learner->critic(), &learner->target_actor(), &learner->target_critic()};
    if (!bc && learner->twin_critics()) {
      nets.push_back(&learner->critic2());
      nets.push_back(&learner->target_critic2());
    }
    for (BatchedMlp* net : nets)
      if (!torch::isfinite((*net)->flat()).all().item<bool>()) numerical_fault("a non-finite network parameter");
  }

  std::filesystem::path save_checkpoint(const std::string& file, bool resumable) {
    check_parameters();
    const auto path = run_dir / "checkpoints" / file;
    CheckpointWriter out(path, resumable ? kResumable : 0);
    out.put("fingerprint", fingerprint().dump());
    out.put("state.json", state_json().dump());
    const ActorWeights w = actor_weights();
    out.put("policy.json", Json{{"name", lc.algo + " actor"},
                                {"num_agents", n},
                                {"obs_dim", obs_dim},
                                {"act_dim", act_dim},
                                {"hidden", w.hidden}}
                               .dump());
    out.put("policy.actor", w.params.data(), w.params.size() * sizeof(float));
    if (resumable) {
      if (bc) cloner->save(out);
      else learner->save(out);
      for (const auto& f : buffer->fields()) out.put(f.name, f.data, f.bytes);
    }
    out.commit();
    log->debug("checkpoint {}", path.string());
    return path;
  }

  void save_latest() { last_checkpoint = save_checkpoint("latest.ckpt", true); }

  /// results.json: "completed", "interrupted" or "numerical_fault" (then with the error).
  void write_results(const std::string& status, const std::string& error = "") {
    Json j{{"status", status},
           {"algo", lc.algo},
           {"episodes", episode},
           {"env_steps", env_steps},
           {"updates", updates},
           {"bc_iterations", iteration},
           {"checkpoint", last_checkpoint.empty()
                              ? Json()
                              : Json(std::filesystem::relative(last_checkpoint, run_dir).string())},
           {"final_eval", has_eval ? to_json(last_eval) : Json()},
           {"final_eval_at", last_eval_at}};
    if (!error.empty()) j["error"] = error;
    write_file_atomic(run_dir / "results.json", j.dump(2) + "\n");
  }

  TrainProgress progress() const {
    TrainProgress p;
    p.phase = phase;
    p.episode = episode;
    p.episodes_total = bc ? tc.bc_episodes : tc.episodes;
    p.iteration = iteration;
    p.iterations_total = bc ? tc.bc_iterations : 0;
    p.env_steps = env_steps;
    p.updates = updates;
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    if (wall > 0) {
      p.episodes_per_s = static_cast<double>(episode - episodes_at_start) / wall;
      p.iterations_per_s = static_cast<double>(iteration - iterations_at_start) / wall;
    }
    for (const auto& [success, ret] : recent) {
      p.recent_success_rate += success ? 1.0 / recent.size() : 0.0;
      p.recent_mean_reward += ret / recent.size();
    }
    p.critic_loss = mean_or_nan(tally.critic_loss, tally.updates);
    p.actor_loss = mean_or_nan(tally.actor_loss, tally.updates);
    p.alpha = mean_or_nan(tally.alpha, tally.updates);
    p.clone_fraction = mean_or_nan(tally.clone_fraction, tally.updates);
    p.noise_sigma = sigma;
    p.has_eval = has_eval;
    p.last_eval = last_eval;
    return p;
  }

  // --- the loop, one unit of work at a time (a pack interleaves several runs) ---------------

  void start() {
    torch::set_num_threads(tc.threads);
    if (!train_csv) open_metrics();
    started = std::chrono::steady_clock::now();
    episodes_at_start = episode;
    iterations_at_start = iteration;
    if (!bc) phase = "train";
    else if (phase == "done") phase = "fit";
    log->info("training {} ({} agents, obs {}, act {}) from episode {}", lc.algo, n, obs_dim,
              act_dim, episode);
  }

  /// One env step (RL training, BC collection) or one regression iteration (BC fit), with what
  /// ends an episode or an iteration (metrics rows, evaluations, checkpoints, progress); false
  /// once the budget is spent (then without doing anything).
  bool advance(const ProgressCallback& report) {
    if (!bc) return play_step(tc.episodes, report);
    if (phase == "collect") {
      if (play_step(tc.bc_episodes, report)) return true;
      phase = "fit";
      tally = EpisodeTally{};
      log->info("BC: {} transitions of mu collected; fitting", buffer->size());
      return iteration < tc.bc_iterations;
    }
    return fit_step(report);
  }

  // one env step of the episodes up to `total`; false when `total` episodes are done
  bool play_step(std::int64_t total, const ProgressCallback& report) {
    if (episode >= total) return false;
    sigma = bc ? 0.0 : noise_sigma(episode);
    if (!in_episode) begin_episode();
    Outcome outcome = Outcome::kRunning;
    int length = 0;
    if (step_once(outcome, length)) {
      finish_episode(outcome, length);
      if (!bc && tc.eval_every > 0 && episode % tc.eval_every == 0) periodic_eval(episode);
      if (!bc && tc.save_every > 0 && episode % tc.save_every == 0) {
        char name[48];
        std::snprintf(name, sizeof name, "episode_%09lld.ckpt", static_cast<long long>(episode));
        save_checkpoint(name, false);
        save_latest();
      }
      if (report) report(progress());
    }
    return episode < total;
  }

  // BC: one regression iteration; false when bc_iterations are done
  bool fit_step(const ProgressCallback& report) {
    if (iteration >= tc.bc_iterations) return false;
    const double loss = cloner->update(*buffer, sample_rng);
    if (!std::isfinite(loss))
      numerical_fault("regression loss " + num(loss) + " at iteration " + std::to_string(iteration + 1));
    ++iteration;
    tally.actor_loss += loss;
    ++tally.updates;
    if (tc.bc_eval_every > 0 && iteration % tc.bc_eval_every == 0) periodic_eval(iteration);
    if (tc.bc_save_every > 0 && iteration % tc.bc_save_every == 0) {
      char name[48];
      std::snprintf(name, sizeof name, "iteration_%09lld.ckpt", static_cast<long long>(iteration));
      save_checkpoint(name, false);
      save_latest();
    }
    if (iteration % kFitProgressEvery == 0 || iteration == tc.bc_iterations) {
      if (report) report(progress());
      // fit progress: means since the last multiple of kFitProgressEvery (a function of the
      // iteration alone, so that the checkpointed state does not depend on the budget)
      if (iteration % kFitProgressEvery == 0) tally = EpisodeTally{};
    }
    return iteration < tc.bc_iterations;
  }

  TrainResult finish(TrainStatus status) {
    if (status == TrainStatus::kInterrupted) {
      log->info("interrupted after {} episodes, {} env steps; writing a checkpoint", episode,
                   env_steps);
      save_latest();
    } else {
      phase = "done";
      // checkpoint first: a run resumed from it with a larger budget cuts the final-evaluation
      // row below and so writes the same eval.csv as a run that never stopped
      save_latest();
      // a final evaluation unless the last periodic one saw these very parameters
      const std::int64_t at = bc ? iteration : episode;
      const bool evals = bc ? tc.bc_eval_every > 0 : tc.eval_every > 0;
      if (evals && last_eval_at != at) periodic_eval(at);
    }
    write_results(status == TrainStatus::kCompleted ? "completed" : "interrupted");
    TrainResult r;
    r.status = status;
    r.episodes = episode;
    r.env_steps = env_steps;
    r.updates = updates;
    r.iterations = iteration;
    r.checkpoint = last_checkpoint;
    r.has_eval = has_eval;
    r.last_eval = last_eval;
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return r;
  }
};

Trainer::Trainer(const LearnerConfig& learner, const TrainConfig& train, const MultiAgentEnv& env,
                 const Policy& mu, std::filesystem::path run_dir)
    : impl_(std::make_unique<Impl>()) {
  learner.validate();
  train.validate();
  Impl& s = *impl_;
  s.lc = learner;
  s.tc = train;
  s.env = env.clone();
  s.mu = mu.clone();
  s.run_dir = std::move(run_dir);
  if (!std::filesystem::is_directory(s.run_dir))
    throw std::invalid_argument("run directory '" + s.run_dir.string() + "' does not exist");
  s.n = env.num_agents();
  s.obs_dim = env.observation_spec().dim();
  s.act_dim = env.action_spec().dim();
  if (s.n < 1 || s.obs_dim < 1 || s.act_dim < 1)
    throw std::invalid_argument("the env declares " + std::to_string(s.n) + " agents, obs_dim " +
                                std::to_string(s.obs_dim) + ", act_dim " +
                                std::to_string(s.act_dim) + ": expected all >= 1");
  // the periodic component the learner wraps must be the one the env declares
  const auto& periodic = env.action_spec().periodic;
  if (!periodic.empty()) {
    int declared = -1;
    for (int k = 0; k < static_cast<int>(periodic.size()); ++k)
      if (periodic[k]) declared = k;
    if (declared != learner.angle_component)
      throw std::invalid_argument(
          "invalid learner.angle_component = " + std::to_string(learner.angle_component) +
          ": the env's periodic action component is " + std::to_string(declared) +
          " (-1: none; env.action_mode sets it); set learner.angle_component=" +
          std::to_string(declared));
  }
  if (learner.angle_component >= s.act_dim)
    throw std::invalid_argument("invalid learner.angle_component = " +
                                std::to_string(learner.angle_component) +
                                ": expected -1 or an action index < " + std::to_string(s.act_dim));
  s.bc = is_behaviour_cloning(learner);
  s.phase = s.bc ? "collect" : "train";
  // three independent streams of the run seed
  Rng init_rng(mix64(train.seed) ^ 0x1001);
  s.explore_rng = Rng(mix64(train.seed) ^ 0x2002);
  s.sample_rng = Rng(mix64(train.seed) ^ 0x3003);
  if (s.bc) s.cloner = std::make_unique<BehaviourCloning>(learner, s.n, s.obs_dim, s.act_dim, init_rng);
  else s.learner = std::make_unique<Learner>(learner, s.n, s.obs_dim, s.act_dim, init_rng);
  s.buffer = std::make_unique<ReplayBuffer>(learner.buffer_capacity, s.n, s.obs_dim, s.act_dim);
}

Trainer::~Trainer() = default;

void Trainer::resume(const std::filesystem::path& checkpoint_or_run_dir) {
  Impl& s = *impl_;
  const auto path = std::filesystem::is_directory(checkpoint_or_run_dir)
                        ? latest_checkpoint(checkpoint_or_run_dir)
                        : checkpoint_or_run_dir;
  CheckpointReader in(path);
  const std::string where = "cannot resume from '" + path.string() + "': ";
  if (!(in.flags() & kResumable))
    throw std::invalid_argument(where + "it is a policy snapshot without the replay buffer; "
                                "resume from checkpoints/latest.ckpt");
  Json saved, state;
  try {
    saved = Json::parse(in.get_text("fingerprint"));
    state = Json::parse(in.get_text("state.json"));
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(where + "bad state record: " + e.what());
  }
  std::string differences;
  diff_keys(saved, s.fingerprint(), "", differences);
  if (!differences.empty())
    throw std::invalid_argument(where + "the checkpoint was written with another configuration "
                                "or shapes: " + differences);
  try {
    if (s.bc) s.cloner->load(in);
    else s.learner->load(in);
    s.buffer->restore_layout(state.at("buffer_layout").get<std::vector<std::int64_t>>());
    for (const auto& f : s.buffer->fields()) in.get(f.name, f.data, f.bytes);
    s.phase = state.at("phase").get<std::string>();
    s.episode = state.at("episode").get<std::int64_t>();
    s.env_steps = state.at("env_steps").get<std::int64_t>();
    s.updates = state.at("updates").get<std::int64_t>();
    s.iteration = state.at("iteration").get<std::int64_t>();
    s.in_episode = state.at("in_episode").get<bool>();
    s.episode_actions = state.at("episode_actions").get<std::vector<double>>();
    s.ou_state = state.at("ou_state").get<std::vector<double>>();
    s.tally.from_json(state.at("tally"));
    s.recent = state.at("recent").get<std::deque<std::pair<bool, double>>>();
    rng_from_json(state.at("explore_rng"), s.explore_rng);
    rng_from_json(state.at("sample_rng"), s.sample_rng);
    s.has_eval = state.at("has_eval").get<bool>();
    if (s.has_eval) s.last_eval = metrics_from_json(state.at("last_eval"));
    s.last_eval_at = state.at("last_eval_at").get<std::int64_t>();
    s.resumed_train_bytes = state.at("train_csv_bytes").get<std::int64_t>();
    s.resumed_eval_bytes = state.at("eval_csv_bytes").get<std::int64_t>();
    if (s.in_episode) {
      // the env at the checkpoint: the episode's seed and its actions so far
      s.obs = s.env->reset(training_episode_seed(s.tc.seed, s.episode));
      const auto per_step = static_cast<std::size_t>(s.n * s.act_dim);
      AgentArray a(s.n, s.act_dim);
      for (std::size_t at = 0; at < s.episode_actions.size(); at += per_step) {
        std::copy_n(s.episode_actions.begin() + static_cast<std::ptrdiff_t>(at), per_step, a.data());
        s.obs = s.env->step(a).observations;
      }
      const auto saved_obs = state.at("obs").get<std::vector<double>>();
      if (saved_obs.size() != static_cast<std::size_t>(s.obs.size()) ||
          !std::equal(saved_obs.begin(), saved_obs.end(), s.obs.data()))
        throw std::invalid_argument(where + "replaying the episode in progress does not reproduce "
                                    "its observations (is the env deterministic and configured "
                                    "as before?)");
      s.mu->act(s.obs, s.mu_obs);
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(where + "bad state record: " + e.what());
  }
  s.last_checkpoint = path;
  s.log->info("resumed from {} at episode {}, {} env steps, {} iterations", path.string(),
               s.episode, s.env_steps, s.iteration);
}

TrainResult Trainer::run(const ProgressCallback& progress, const std::atomic<bool>* stop) {
  Impl& s = *impl_;
  s.start();
  while (s.advance(progress))
    if (stop && stop->load()) return s.finish(TrainStatus::kInterrupted);
  return s.finish(TrainStatus::kCompleted);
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
    runs[k]->impl_->start();
  }
  // a numerical fault ends its own run (results.json says so); the others go on
  auto fault = [&](std::size_t k, const NumericalFault& e) {
    results[k].status = TrainStatus::kNumericalFault;
    results[k].error = e.what();
    active[k] = false;
  };
  for (std::size_t left = K; left > 0;) {
    // lock-step: one unit of work of every run still going
    for (std::size_t k = 0; k < K; ++k) {
      if (!active[k]) continue;
      try {
        if (runs[k]->impl_->advance(reports[k])) continue;
        results[k] = runs[k]->impl_->finish(TrainStatus::kCompleted);
        active[k] = false;
      } catch (const NumericalFault& e) {
        fault(k, e);
      }
      --left;
    }
    if (left > 0 && stop && stop->load()) {
      for (std::size_t k = 0; k < K; ++k)
        if (active[k]) results[k] = runs[k]->impl_->finish(TrainStatus::kInterrupted);
      break;
    }
  }
  return results;
}

std::unique_ptr<ActorPolicy> Trainer::policy() const { return impl_->policy(); }

void Trainer::set_logger(std::shared_ptr<spdlog::logger> logger) {
  if (logger) impl_->log = std::move(logger);
}

}  // namespace spa
