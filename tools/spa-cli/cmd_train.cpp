// spa-cli train: one training run (MADDPG, SPA-MARL, its ablations or BC) into runs/<name>/.

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iterator>
#include <memory>
#include <set>
#include <sys/resource.h>
#include <unistd.h>

#include "commands.hpp"
#include "common.hpp"
#include "spa/core/run_dir.hpp"
#include "spa/core/run_lock.hpp"
#include "spa/core/run_paths.hpp"
#include "deferred_file_sink.hpp"
#include "interrupt.hpp"
#include "spa/nn/cpu_isa.hpp"
#include "spa/learn/checkpoint_file.hpp"
#include "spa/learn/learner.hpp"
#include "spa/learn/trainer.hpp"

namespace spa::cli {

namespace fs = std::filesystem;

namespace {

struct TrainOptions {
  std::string algo = "spa-marl";
  std::string prior;          ///< empty: train.prior of the config (apf)
  std::int64_t episodes = 0;  ///< unless given: train.episodes of the config
  std::int64_t env_steps = 0;  ///< unless given: train.env_steps of the config
  std::string seed;           ///< empty: train.seed of the config
  std::vector<std::string> seeds;  ///< --seeds: a pack, trained in lock-step
  int threads = 0;            ///< unless given: train.threads of the config
  CLI::Option* episodes_flag = nullptr;
  CLI::Option* env_steps_flag = nullptr;
  CLI::Option* threads_flag = nullptr;
  CLI::Option* name_flag = nullptr;
  CLI::Option* algo_flag = nullptr;
  CLI::Option* runs_dir_flag = nullptr;
  ConfigFlags config;
  std::string name;           ///< empty: <algo>-s<seed>-<timestamp>
  std::string runs_dir = "runs";
  std::string resume;         ///< a run directory to continue
  std::string init_from;      ///< a run directory or checkpoint whose networks a fresh run starts from
  bool force = false;
  std::string command_line;
};

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

/// A progress bar on a terminal; plain periodic log lines when stderr is not one or CI is set.
class ProgressReporter {
 public:
  /// `success_metric`: the env's metric of its success outcome (flocking: success_rate).
  explicit ProgressReporter(std::string success_metric)
      : bar_(::isatty(STDERR_FILENO) && std::getenv("CI") == nullptr), success_metric_(std::move(success_metric)) {}

  void operator()(const TrainProgress& p, const std::string& extra = "") {
    const auto now = std::chrono::steady_clock::now();
    const bool fit = p.phase == TrainPhase::kFit;
    // a budget in env steps that ends training before the episodes do: the bar counts steps
    const bool by_steps = !fit && p.env_steps_total > 0 && p.episodes_total > 0 &&
                          double(p.env_steps) / double(p.env_steps_total) > double(p.episode) / double(p.episodes_total);
    const double done = fit ? double(p.iteration) : by_steps ? double(p.env_steps) : double(p.episode);
    const double total = fit ? double(p.iterations_total) : by_steps ? double(p.env_steps_total) : double(p.episodes_total);
    const double rate = fit ? p.iterations_per_s : p.episodes_per_s;
    const bool finished = done >= total;
    const double since = std::chrono::duration<double>(now - last_).count();
    if (bar_ ? since < 0.2 && !finished : since < 10.0 && !finished) return;
    last_ = now;
    const double frac = total > 0 ? std::min(1.0, done / total) : 0.0;
    const std::string eta = fit ? format_duration(rate > 0 ? (total - done) / rate : NAN) : training_eta(p, now, finished, done, total);
    char stats[256];
    if (fit)
      std::snprintf(stats, sizeof stats, "%s %lld/%lld it  %.0f it/s  ETA %s  loss %.4g",
                    phase_name(p.phase), static_cast<long long>(p.iteration),
                    static_cast<long long>(p.iterations_total), rate, eta.c_str(), p.actor_loss);
    else if (by_steps)
      std::snprintf(stats, sizeof stats,
                    "%s %lld/%lld steps (%lld ep)  %.1f ep/s  ETA %s  success %.2f  reward %.2f%s",
                    phase_name(p.phase), static_cast<long long>(p.env_steps),
                    static_cast<long long>(p.env_steps_total), static_cast<long long>(p.episode), rate, eta.c_str(),
                    p.recent_success_rate, p.recent_mean_reward,
                    p.has_eval ? ("  eval success " + fmt::format("{:.2f}", p.last_eval.at(success_metric_).mean)).c_str() : "");
    else
      std::snprintf(stats, sizeof stats,
                    "%s %lld/%lld ep  %.1f ep/s  ETA %s  success %.2f  reward %.2f%s",
                    phase_name(p.phase), static_cast<long long>(p.episode),
                    static_cast<long long>(p.episodes_total), rate, eta.c_str(),
                    p.recent_success_rate, p.recent_mean_reward,
                    p.has_eval ? ("  eval success " + fmt::format("{:.2f}", p.last_eval.at(success_metric_).mean)).c_str() : "");
    const std::string line = stats + extra;
    if (bar_) {
      const int width = 24, filled = static_cast<int>(frac * width);
      std::fprintf(stderr, "\r[%s%s] %3.0f%% %s\033[K", std::string(filled, '#').c_str(),
                   std::string(width - filled, '.').c_str(), frac * 100, line.c_str());
      if (finished) std::fputc('\n', stderr);
      std::fflush(stderr);
    } else {
      spdlog::info("{}", line);
    }
  }

  void end_line() const {
    if (bar_) std::fputc('\n', stderr);
  }

 private:
  /// An RL run's remaining time at the rate since its updates began: the episodes before them
  /// (the warm-up, no update) run many times faster, and an ETA from them is far too short.
  /// "estimating" until a second of updates has passed.
  std::string training_eta(const TrainProgress& p, std::chrono::steady_clock::time_point now, bool finished,
                           double done, double total) {
    if (finished) return format_duration(0.0);
    if (p.updates > 0 && !updating_) {
      updating_ = true;
      updates_from_ = now;
      updates_from_done_ = done;
    }
    const double seconds = updating_ ? std::chrono::duration<double>(now - updates_from_).count() : 0.0;
    const double progressed = done - updates_from_done_;
    if (!updating_ || seconds < 1.0 || progressed <= 0.0) return "estimating";
    return format_duration((total - done) * seconds / progressed);
  }

  bool bar_;
  bool updating_ = false;
  std::chrono::steady_clock::time_point updates_from_{};
  double updates_from_done_ = 0;  // episodes (or env steps) done when the updates began
  std::string success_metric_;
  std::chrono::steady_clock::time_point last_{};
};

std::string time_stamp() {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  return stamp;
}

/// One run of this command: its config, directory and, in a pack, its own logger.
struct Member {
  ExperimentConfig cfg;
  fs::path dir;
  std::shared_ptr<spdlog::logger> log;
  std::int64_t done_episodes = 0;  ///< resumed: the episodes its results.json records
  std::int64_t done_env_steps = 0;  ///< and its env steps
  bool completed = false;          ///< resumed: finished, and no budget flag raises it
};

/// A pack's progress as one line: the slowest seed's episodes, the pack's rate, every seed's
/// recent success rate.
class PackProgress {
 public:
  explicit PackProgress(std::size_t k) : latest_(k) {}
  TrainProgress combined(std::size_t index, const TrainProgress& p, std::string& seeds_line) {
    latest_[index] = p;
    TrainProgress c = p;
    double rate = 0.0;
    seeds_line.clear();
    for (const auto& q : latest_) {
      const bool fit = q.phase == TrainPhase::kFit;
      if (fit ? q.iteration < c.iteration : q.episode < c.episode) {
        c.episode = q.episode;
        c.iteration = q.iteration;
        c.phase = q.phase;
      }
      rate += fit ? q.iterations_per_s : q.episodes_per_s;
      seeds_line += fmt::format(" {:.2f}", q.recent_success_rate);
    }
    // the pack's ETA is its slowest member's: the rate of one member
    if (c.phase == TrainPhase::kFit) c.iterations_per_s = rate / static_cast<double>(latest_.size());
    else c.episodes_per_s = rate / static_cast<double>(latest_.size());
    return c;
  }

 private:
  std::vector<TrainProgress> latest_;
};

/// --init-from for the run of `seed`: each "{seed}" replaced by it, so that the seeds of a pack
/// (or a sweep's runs) each start from their own seed's run.
std::string init_from_for(std::string source, std::uint64_t seed) {
  const std::string key = "{seed}", value = std::to_string(seed);
  for (auto at = source.find(key); at != std::string::npos; at = source.find(key, at + value.size()))
    source.replace(at, key.size(), value);
  return source;
}

/// The checkpoint --init-from names: a run directory's latest.ckpt, or a checkpoint file.
fs::path init_from_checkpoint(const std::string& source) {
  validate_user_path(source, "--init-from");
  const fs::path path = fs::is_directory(source) ? RunDir(source).latest_checkpoint() : fs::path(source);
  if (!fs::is_regular_file(path))
    throw std::invalid_argument("--init-from " + source + ": no checkpoint at '" + path.string() +
                                "' (expected a run directory with checkpoints/latest.ckpt, or a .ckpt file)");
  return path;
}

/// --init-from's networks must fit this run's: loaded into a learner built in memory with the
/// run's config, before any directory is made, so that a mismatch leaves nothing behind.
void check_init_from(const ExperimentConfig& cfg, const std::string& source) {
  const fs::path path = init_from_checkpoint(source);
  refuse_checkpoint_of_other_env("--init-from", path, cfg.env_name());
  const auto env = make_env(cfg);
  const auto mu = make_policy(cfg.train.prior, cfg);
  try {
    spa::check_init_from(TrainingInputs{cfg.learner, cfg.train, cfg.ppo, *env, *mu}, path);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("--init-from " + source + ": " + e.what());
  }
}

/// The members of a fresh run: one per seed; a single --seed (or none) is a pack of one.
std::vector<Member> fresh_members(const TrainOptions& opt) {
  // the user's names first, before anything is read or created
  validate_user_path(opt.runs_dir, "--runs-dir");
  if (opt.name_flag->count() > 0) validate_run_name(opt.name, "--name");
  std::vector<std::string> seeds = opt.seeds;
  if (seeds.empty()) seeds.push_back(opt.seed);  // "" = the config's train.seed
  if (seeds.size() > 1) {
    std::set<std::string> seen;
    for (const auto& sd : seeds)
      if (!seen.insert(sd).second)
        throw std::invalid_argument("--seeds: seed " + sd + " is given twice");
  }
  const std::string stamp = time_stamp();
  std::vector<Member> members;
  for (const auto& seed : seeds) {
    ConfigFlags flags = opt.config;
    // the preset goes first, so that --set can still change the flags it implies
    flags.overrides.insert(flags.overrides.begin(), "learner.algo=" + opt.algo);
    if (opt.episodes_flag->count() > 0) {
      require(opt.episodes > 0, "--episodes", opt.episodes, ">= 1");
      // behaviour cloning's episodes are those of mu it collects (then train.bc_iterations fit)
      const char* key = opt.algo == "bc" ? "train.bc_episodes=" : "train.episodes=";
      flags.overrides.push_back(key + std::to_string(opt.episodes));
    }
    if (opt.env_steps_flag->count() > 0) {
      require(opt.env_steps > 0, "--env-steps", opt.env_steps, ">= 1");
      flags.overrides.push_back("train.env_steps=" + std::to_string(opt.env_steps));
    }
    if (!seed.empty()) flags.overrides.push_back("train.seed=" + seed);
    if (!opt.prior.empty()) flags.overrides.push_back("train.prior=" + opt.prior);
    if (opt.threads_flag->count() > 0) {
      require(opt.threads > 0, "--threads", opt.threads, ">= 1");
      flags.overrides.push_back("train.threads=" + std::to_string(opt.threads));
    }
    Member m;
    m.cfg = load_experiment(flags);
    if (members.empty()) warn_unread_fields(m.cfg.learner.algo, opt.config);
    network_backend(m.cfg.learner.backend);  // one this build has: refused before anything is written
    if (!opt.init_from.empty()) check_init_from(m.cfg, init_from_for(opt.init_from, m.cfg.train.seed));
    const std::string s = std::to_string(m.cfg.train.seed);
    std::string name;
    if (opt.seeds.empty()) name = opt.name.empty() ? m.cfg.learner.algo + "-s" + s + "-" + stamp : opt.name;
    else name = (opt.name.empty() ? m.cfg.learner.algo : opt.name) + "-s" + s + (opt.name.empty() ? "-" + stamp : "");
    // one path component, so the run stays a child of --runs-dir whatever --name says
    validate_run_name(name, seeds.size() > 1 ? "--name (with its -s<seed>)" : "--name");
    m.dir = fs::path(opt.runs_dir) / name;
    if (fs::exists(fs::symlink_status(m.dir))) {
      if (!opt.force)
        throw std::invalid_argument("run directory '" + m.dir.string() +
                                    "' already exists; choose another --name, --resume it, or pass --force to replace it");
      require_replaceable_run(m.dir, "--force");
    }
    members.push_back(std::move(m));
  }
  return members;
}

/// The members of the run (or pack) in `dir`, from their config.json files.
std::vector<Member> resumed_members(const TrainOptions& opt) {
  validate_user_path(opt.resume, "--resume");
  // resolved once: "R/x/", "." or "../x" all name the run whose siblings a pack's members are
  fs::path dir = fs::absolute(opt.resume).lexically_normal();
  if (dir.filename().empty()) dir = dir.parent_path();
  if (!fs::exists(RunDir(dir).config()))
    throw std::invalid_argument("--resume " + opt.resume + ": not a run directory (no config.json)");
  // every flag that would change what the run is: refused, not silently ignored
  std::vector<std::string> refused;
  if (opt.algo_flag->count() > 0) refused.push_back("--algo");
  if (!opt.prior.empty()) refused.push_back("--prior");
  if (!opt.config.env.empty()) refused.push_back("--env");
  if (!opt.config.preset.empty()) refused.push_back("--preset");
  if (!opt.config.config_file.empty()) refused.push_back("--config");
  if (!opt.config.env_config_file.empty()) refused.push_back("--env-config");
  // the runtime may change: both run the same update from the same checkpoint
  std::string backend;
  for (const auto& o : opt.config.overrides) {
    if (o.rfind("learner.backend=", 0) == 0) backend = o.substr(std::string("learner.backend=").size());
    else refused.push_back("--set " + o);
  }
  if (!opt.seed.empty()) refused.push_back("--seed");
  if (!opt.seeds.empty()) refused.push_back("--seeds");
  if (!opt.init_from.empty()) refused.push_back("--init-from");
  if (opt.name_flag->count() > 0) refused.push_back("--name");
  if (opt.runs_dir_flag->count() > 0) refused.push_back("--runs-dir");
  if (opt.force) refused.push_back("--force");
  if (!refused.empty())
    throw std::invalid_argument("--resume continues a run with its own config.json; " + join(refused, ", ") +
                                (refused.size() == 1 ? " is" : " are") +
                                " not allowed with it (only --episodes, --env-steps, --threads and "
                                "--set learner.backend=native|torch may change)");
  std::vector<fs::path> dirs = {dir};
  if (fs::exists(RunDir(dir).pack())) {
    // a pack is resumed whole, from any of its members
    dirs.clear();
    try {
      for (const auto& name : read_json_file(RunDir(dir).pack()).at("runs").get<std::vector<std::string>>()) {
        // a member is a sibling of this run: a name that leaves the runs directory is refused
        validate_run_name(name, "a member of " + RunDir(dir).pack().string());
        dirs.push_back(dir.parent_path() / name);
      }
    } catch (const nlohmann::json::exception& e) {
      throw std::invalid_argument("--resume " + opt.resume + ": bad " + RunDir(dir).pack().string() + ": " + e.what());
    }
  }
  std::vector<Member> members;
  for (const auto& d : dirs) {
    if (!fs::exists(RunDir(d).config()))
      throw std::invalid_argument("--resume " + opt.resume + ": its pack member '" + d.string() +
                                  "' is missing (no config.json); a pack resumes only whole");
    Member m;
    m.dir = d;
    m.cfg = experiment_from_file(RunDir(d).config());
    // what the run has done (results.json, written when it stopped; absent after a kill)
    if (fs::is_regular_file(RunDir(d).results())) {
      const Json done = read_json_file(RunDir(d).results());
      m.done_episodes = done.value("episodes", std::int64_t{0});
      m.done_env_steps = done.value("env_steps", std::int64_t{0});
      m.completed = done.value("status", std::string()) == "completed";
    }
    if (opt.episodes_flag->count() > 0 && is_behaviour_cloning(m.cfg.learner))
      throw std::invalid_argument("--resume " + opt.resume + " --episodes: a BC run's episodes (train.bc_episodes, " +
                                  std::to_string(m.cfg.train.bc_episodes) +
                                  ") are collected before its fit and cannot grow; it resumes its fit as it is");
    if (opt.episodes_flag->count() > 0 && opt.episodes < m.done_episodes)
      throw std::invalid_argument("--resume " + opt.resume + " --episodes " + std::to_string(opt.episodes) + ": " +
                                  d.filename().string() + " has done " + std::to_string(m.done_episodes) +
                                  " episodes already; a resumed run goes on from there (give --episodes above " +
                                  std::to_string(m.done_episodes) + ")");
    const bool raised = (opt.episodes_flag->count() > 0 && opt.episodes > m.cfg.train.episodes) ||
                        (opt.env_steps_flag->count() > 0 && opt.env_steps > m.cfg.train.env_steps);
    m.completed = m.completed && !raised;
    if (opt.episodes_flag->count() > 0) m.cfg.train.episodes = opt.episodes;
    if (opt.env_steps_flag->count() > 0) m.cfg.train.env_steps = opt.env_steps;
    if (opt.threads_flag->count() > 0) m.cfg.train.threads = opt.threads;
    // config.json records a raised budget when the resume starts (record_resume): a run whose
    // results.json is of the smaller budget before (a resume that failed, a kill) is not complete
    if (m.completed && !is_behaviour_cloning(m.cfg.learner))
      m.completed = m.done_episodes >= m.cfg.train.episodes ||
                    (m.cfg.train.env_steps > 0 && m.done_env_steps >= m.cfg.train.env_steps);
    if (!backend.empty()) {
      const Backend was = m.cfg.learner.backend;
      Json learner;
      to_json(learner, m.cfg.learner);
      learner["backend"] = backend;
      from_json(learner, m.cfg.learner);
      m.cfg.learner.validate();
      // config.json then records it (record_resume), so that a later --resume keeps it
      if (m.cfg.learner.backend != was)
        spdlog::info("{}: resumed under learner.backend = {} (trained so far under {})", d.filename().string(),
                     backend_name(m.cfg.learner.backend), backend_name(was));
    }
    m.cfg.train.validate();
    network_backend(m.cfg.learner.backend);  // one this build has: refused before anything is touched
    members.push_back(std::move(m));
  }
  return members;
}

// a fresh run's files, written under its lock: config.json, command.txt and (in a pack) pack.json
void write_run_files(const std::vector<Member>& members, bool pack, const std::string& command_line) {
  Json pack_json;
  if (pack) {
    pack_json["seeds"] = Json::array();
    pack_json["runs"] = Json::array();
    for (const auto& m : members) {
      pack_json["seeds"].push_back(m.cfg.train.seed);
      pack_json["runs"].push_back(m.dir.filename().string());
    }
  }
  for (const auto& m : members) {
    // --force: checked again under the lock (the directory may have changed since), then only
    // the old run's own files go, and the lock file we hold stays (removing it would let a third
    // process lock a new one beside ours)
    require_replaceable_run(m.dir, "--force");
    remove_run_files(m.dir);
    write_file_atomic(RunDir(m.dir).config(), run_document(m.cfg).dump(2) + "\n");
    write_file_atomic(RunDir(m.dir).command(), command_line + "\n");
    if (pack) write_file_atomic(RunDir(m.dir).pack(), pack_json.dump(2) + "\n");
  }
}

// Each run logs into its own log.txt; in a pack through its own logger (Member::log), its seed on
// every line, and the console lines carry the logger's name: s<seed>, or the algorithm for the
// pack's own lines (a default logger of that name over the same sinks while the pack trains).
// `defer`: log.txt is written only from open_files() on (the lines before it kept), so that a
// resume refused while its checkpoint is read leaves it as it was. Undone when it goes out of
// scope.
class RunLoggers {
 public:
  RunLoggers(std::vector<Member>& members, bool pack, bool defer)
      : pack_(pack), previous_(spdlog::default_logger()) {
    console_ = previous_;
    if (pack) {
      console_ = std::make_shared<spdlog::logger>(members.front().cfg.learner.algo, previous_->sinks().begin(),
                                                  previous_->sinks().end());
      console_->set_level(previous_->level());
      spdlog::set_default_logger(console_);
      for (auto& sink : console_->sinks()) sink->set_pattern("[%H:%M:%S] [%^%l%$] [%n] %v");
    }
    for (auto& m : members) {
      files_.push_back(std::make_shared<DeferredFileSink>(RunDir(m.dir).log()));
      if (!defer) files_.back()->open();
      files_.back()->set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%l] %v");
      if (pack) {
        std::vector<spdlog::sink_ptr> sinks = console_->sinks();
        sinks.push_back(files_.back());
        m.log = std::make_shared<spdlog::logger>("s" + std::to_string(m.cfg.train.seed), sinks.begin(), sinks.end());
        m.log->set_level(console_->level());
      }
    }
    if (!pack) console_->sinks().push_back(files_.front());
  }
  ~RunLoggers() {
    if (!pack_) spdlog::default_logger()->sinks().pop_back();
    spdlog::set_default_logger(previous_);
  }
  RunLoggers(const RunLoggers&) = delete;
  RunLoggers& operator=(const RunLoggers&) = delete;

  const std::shared_ptr<spdlog::logger>& console() const { return console_; }
  void open_files() const {
    for (const auto& f : files_) f->open();
  }

 private:
  bool pack_;
  std::shared_ptr<spdlog::logger> previous_, console_;
  std::vector<std::shared_ptr<DeferredFileSink>> files_;
};

// A resume, once its checkpoints are accepted: the temporary files of killed writers removed, and
// where it changed what config.json records (the budget, learner.backend, the threads) config.json
// says what the run is now, command.txt gains the resume's command line and log.txt what changed,
// so that a later plain --resume goes on as this one did and plot's labels read the run's budget.
void record_resume(const std::vector<Member>& members, const std::string& command_line) {
  for (const auto& m : members) {
    const RunDir run(m.dir);
    auto& log = m.log ? *m.log : *spdlog::default_logger();
    // the leftovers of writers killed mid-write (the lock says that none of this run's runs)
    for (const auto& f : remove_stale_temporaries(run)) log.info("removed {}, left by a writer that is gone", f.string());
    const Json was = read_json_file(run.config()), now = run_document(m.cfg);
    const auto changed = json_differences(was, now, "before");
    if (changed.empty()) continue;
    log.info("config.json rewritten for the resume: {}", join(changed, "; "));
    write_file_atomic(run.config(), now.dump(2) + "\n");
    std::string commands;
    if (fs::is_regular_file(run.command())) {
      std::ifstream in(run.command());
      commands.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    write_file_atomic(run.command(), commands + command_line + "\n");
  }
}

// a trainer per member, started fresh (from --init-from's networks where given) or resumed
std::vector<std::unique_ptr<Trainer>> make_trainers(const TrainOptions& opt, const std::vector<Member>& members,
                                                    const std::vector<std::unique_ptr<MultiAgentEnv>>& envs,
                                                    const std::vector<std::unique_ptr<Policy>>& mus,
                                                    const std::shared_ptr<spdlog::logger>& console) {
  const bool resuming = !opt.resume.empty();
  std::vector<std::unique_ptr<Trainer>> trainers;
  for (std::size_t k = 0; k < members.size(); ++k) {
    const Member& m = members[k];
    auto& log = m.log ? m.log : console;
    log->info("{} run directory: {}", resuming ? "resuming" : "training", m.dir.string());
    log->info("learner.backend {}, learner.network {}", backend_name(m.cfg.learner.backend),
              network_kind_name(m.cfg.learner.network));
    if (is_behaviour_cloning(m.cfg.learner))
      log->info("algo bc (behaviour cloning of the prior {}: {} of its episodes, then {} fit iterations), seed {}",
                m.cfg.train.prior, m.cfg.train.bc_episodes, m.cfg.train.bc_iterations, m.cfg.train.seed);
    else if (run_kind(m.cfg.learner) == RunKind::kOnPolicy)
      log->info("algo {} ({}; {} envs x {} steps a rollout, {} epochs x {} minibatches), {} episodes{}, seed {}",
                m.cfg.learner.algo, algorithm_entry(m.cfg.learner.algo).summary, m.cfg.ppo.num_envs,
                m.cfg.ppo.rollout_steps, m.cfg.ppo.epochs, m.cfg.ppo.minibatches, m.cfg.train.episodes,
                m.cfg.train.env_steps > 0 ? " or " + std::to_string(m.cfg.train.env_steps) + " env steps" : std::string(),
                m.cfg.train.seed);
    else
      log->info("algo {} (critic target {}, actor loss {}), {} episodes, seed {}, prior {}", m.cfg.learner.algo,
                critic_target_name(m.cfg.learner.critic_target), actor_loss_name(m.cfg.learner.actor_loss),
                m.cfg.train.episodes, m.cfg.train.seed, m.cfg.train.prior);
    trainers.push_back(std::make_unique<Trainer>(m.cfg.learner, m.cfg.train, *envs[k], *mus[k], m.dir, m.cfg.ppo));
    if (m.log) trainers.back()->set_logger(m.log);
    if (!resuming && !opt.init_from.empty())
      trainers.back()->init_from(init_from_checkpoint(init_from_for(opt.init_from, m.cfg.train.seed)));
    if (resuming) {
      // a run killed before its first checkpoint has nothing to continue from: it starts over
      if (fs::exists(latest_checkpoint(m.dir)))
        trainers.back()->resume(m.dir);
      else
        log->warn("{} has no checkpoint yet; starting the run over from episode 0", m.dir.string());
    }
  }
  return trainers;
}

// one run, or a pack in lock-step, with the progress line
std::vector<TrainResult> train_members(const std::vector<std::unique_ptr<Trainer>>& trainers,
                                       ProgressReporter& progress, bool pack, const std::atomic<bool>* stop) {
  if (!pack) return {trainers.front()->run([&progress](const TrainProgress& p) { progress(p); }, stop)};
  PackProgress combined(trainers.size());
  std::vector<Trainer*> runs;
  for (auto& t : trainers) runs.push_back(t.get());
  return Trainer::run_pack(
      runs,
      [&](std::size_t k, const TrainProgress& p) {
        std::string seeds_line;
        const TrainProgress c = combined.combined(k, p, seeds_line);
        progress(c, "  seeds' success" + seeds_line);
      },
      stop);
}

// each completed run's last evaluation and budget; an interrupted or faulted one throws, naming
// its run directory
void report_results(const std::vector<Member>& members, const std::vector<TrainResult>& results, bool pack,
                    ProgressReporter& progress) {
  std::string faults, interrupted;
  for (std::size_t k = 0; k < members.size(); ++k) {
    const Member& m = members[k];
    const TrainResult& r = results[k];
    if (r.status == TrainStatus::kNumericalFault) faults += "\n  " + m.dir.string() + ": " + r.error;
    if (r.status == TrainStatus::kInterrupted)
      interrupted += (interrupted.empty() ? "" : ", ") + m.dir.string();
    if (r.status != TrainStatus::kCompleted) continue;
    const std::string who = pack ? "seed " + std::to_string(m.cfg.train.seed) + ", " : "";
    if (r.has_eval) std::fputs(format_table(r.last_eval, who + "last periodic evaluation").c_str(), stdout);
    spdlog::info("done in {:.1f} s: {} episodes, {} env steps, {} updates; run directory {}", r.wall_s,
                 r.episodes, r.env_steps, r.updates, m.dir.string());
  }
  if (!interrupted.empty()) {
    progress.end_line();
    throw Interrupted("interrupted; checkpoint written in " + interrupted +
                      "; continue with: " + program_name() + " train --resume " + members.front().dir.string());
  }
  if (!faults.empty())
    throw std::runtime_error("numerical fault; each run's checkpoints/latest.ckpt is its last good state:" + faults);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  spdlog::info("peak resident memory of this process: {:.1f} MiB", static_cast<double>(usage.ru_maxrss) / 1024.0);
  if (!pack) {
    spdlog::info("evaluate it with: {} evaluate --run {}", program_name(), members.front().dir.string());
  } else {
    std::string dirs;
    for (const auto& m : members) dirs += (dirs.empty() ? "" : " ") + shell_quote(m.dir.string());
    spdlog::info("evaluate each with: for r in {}; do {} evaluate --run \"$r\"; done", dirs, program_name());
  }
}

void run_train(const TrainOptions& opt) {
  // first: a Ctrl-C during set-up then stops the run at its first step, with a checkpoint
  const std::atomic<bool>* stop = install_interrupt_handlers();
  // a bad SPA_ISA is a usage error before anything is written (TrainingRun logs the choice)
  cpu_isa();
  const bool resuming = !opt.resume.empty();
  std::vector<Member> members = resuming ? resumed_members(opt) : fresh_members(opt);
  if (resuming && std::all_of(members.begin(), members.end(), [](const Member& m) { return m.completed; })) {
    // nothing left to train: said, and nothing is touched (no re-evaluation, no rewritten file)
    for (const auto& m : members)
      spdlog::info("{} is complete ({} episodes, budget train.episodes = {}); nothing to resume: give --episodes "
                   "above {} (or --env-steps) to train it further",
                   m.dir.string(), m.done_episodes, m.cfg.train.episodes,
                   std::max(m.done_episodes, m.cfg.train.episodes));
    return;
  }
  const bool pack = members.size() > 1 || fs::exists(RunDir(members.front().dir).pack());

  // every env and mu from its member's config; envs are copied by the trainers
  std::vector<std::unique_ptr<MultiAgentEnv>> envs;
  std::vector<std::unique_ptr<Policy>> mus;
  for (const auto& m : members) {
    envs.push_back(make_env(m.cfg));
    mus.push_back(make_policy(m.cfg.train.prior, m.cfg));
  }

  // one process per run directory: a second train or --resume of it exits 2 naming the holder
  std::vector<RunLock> locks;
  for (const auto& m : members) locks.emplace_back(m.dir);
  if (!resuming) write_run_files(members, pack, opt.command_line);

  const RunLoggers loggers(members, pack, /*defer=*/resuming);
  const auto trainers = make_trainers(opt, members, envs, mus, loggers.console());
  loggers.open_files();  // the checkpoints were accepted: from here on log.txt is written
  if (resuming) record_resume(members, opt.command_line);
  if (pack) loggers.console()->info("a pack of {} seeds in lock-step, one process", members.size());
  ProgressReporter progress(success_metric_name(members.front().cfg.entry().episode_spec()));
  const std::vector<TrainResult> results = train_members(trainers, progress, pack, stop);
  report_results(members, results, pack, progress);
}

std::string quote_command(int argc, char** argv) {
  return shell_quote(argv[0]) + join_quoted(std::vector<std::string>(argv + 1, argv + argc));
}

}  // namespace

void setup_train(CLI::App& app, int argc, char** argv) {
  auto opt = std::make_shared<TrainOptions>();
  opt->command_line = quote_command(argc, argv);
  auto* cmd = app.add_subcommand("train", "train MADDPG, SPA-MARL, an ablation or BC into a run directory");
  opt->algo_flag = cmd->add_option("--algo", opt->algo, "algorithm preset: " + join(algorithm_names(), " | "))->capture_default_str();
  cmd->add_option("--prior", opt->prior,
                  "the sub-optimal policy mu of SPA-MARL's targets and BC's data, one of the env's priors: " +
                      [] {
                        std::string h;
                        for (const auto& e : env_entries())
                          h += (h.empty() ? "" : "; ") + std::string("env ") + e.name + ": " +
                               join(e.priors, " | ") + " (default " + ExperimentConfig(e.name).train.prior + ")";
                        return h;
                      }());
  opt->episodes_flag = cmd->add_option("--episodes", opt->episodes,
                                       "training episodes (default: train.episodes, " +
                                           per_env_help([](const ExperimentConfig& c) { return std::to_string(c.train.episodes); }) +
                                           "; with --algo bc, the prior's episodes it collects: "
                                           "train.bc_episodes)");
  opt->env_steps_flag = cmd->add_option(
      "--env-steps", opt->env_steps,
      "a budget in env steps besides --episodes: training ends with the episode that reaches it "
      "(default: train.env_steps = 0, none)");
  auto* seed = cmd->add_option("--seed", opt->seed, "run seed (default: train.seed = 0)")->type_name("UINT");
  cmd->add_option("--seeds", opt->seeds,
                  "comma-separated seeds trained side by side in one process (a pack): one run "
                  "directory <name>-s<seed> each, identical to a --seed run")
      ->delimiter(',')
      ->excludes(seed);
  opt->threads_flag = cmd->add_option("--threads", opt->threads, "torch and evaluation threads (default: train.threads = 1)");
  add_config_flags(*cmd, opt->config);
  opt->name_flag = cmd->add_option("--name", opt->name,
                                   "run name, one path component of letters, digits, '.', '_', '-' (default: "
                                   "<algo>-s<seed>-<date>-<time>; with --seeds, <name>-s<seed>)");
  opt->runs_dir_flag = cmd->add_option("--runs-dir", opt->runs_dir, "where run directories go")->check(path_flag())->capture_default_str();
  cmd->add_option("--resume", opt->resume,
                  "continue the run in this directory from its latest checkpoint (a pack's member: "
                  "the whole pack)")
      ->check(path_flag());
  cmd->add_option("--init-from", opt->init_from,
                  "start a fresh run's networks from another run's (RUN, its checkpoints/latest.ckpt, "
                  "or a .ckpt file; {seed} stands for each run's seed); refused, before anything is "
                  "written, unless every network's shapes match (the set network's do not depend on "
                  "env.num_agents)")
      ->check(path_flag());
  cmd->add_flag("--force", opt->force,
                "replace an existing run directory of the same name, if it holds only a run's files");
  cmd->callback([opt]() { run_train(*opt); });
}

}  // namespace spa::cli
