// spa-cli train: one training run (MADDPG, SPA-MARL, its ablations or BC) into runs/<name>/.

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <unistd.h>

#include "apf/apf_policy.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "flocking/flocking_env.hpp"
#include "interrupt.hpp"
#include "learn/trainer.hpp"

namespace spa::cli {

namespace fs = std::filesystem;

namespace {

struct TrainOptions {
  std::string algo = "spa-marl";
  std::int64_t episodes = 0;  ///< unless given: train.episodes of the config
  std::string seed;           ///< empty: train.seed of the config
  int threads = 0;            ///< unless given: train.threads of the config
  CLI::Option* episodes_flag = nullptr;
  CLI::Option* threads_flag = nullptr;
  ConfigFlags config;
  std::string name;           ///< empty: <algo>-s<seed>-<timestamp>
  std::string runs_dir = "runs";
  std::string resume;         ///< a run directory to continue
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
  ProgressReporter() : bar_(::isatty(STDERR_FILENO) && std::getenv("CI") == nullptr) {}

  void operator()(const TrainProgress& p) {
    const auto now = std::chrono::steady_clock::now();
    const bool fit = p.phase == "fit";
    const double done = fit ? double(p.iteration) : double(p.episode);
    const double total = fit ? double(p.iterations_total) : double(p.episodes_total);
    const double rate = fit ? p.iterations_per_s : p.episodes_per_s;
    const bool finished = done >= total;
    const double since = std::chrono::duration<double>(now - last_).count();
    if (bar_ ? since < 0.2 && !finished : since < 10.0 && !finished) return;
    last_ = now;
    const double frac = total > 0 ? std::min(1.0, done / total) : 0.0;
    const std::string eta = format_duration(rate > 0 ? (total - done) / rate : NAN);
    char stats[256];
    if (fit)
      std::snprintf(stats, sizeof stats, "%s %lld/%lld it  %.0f it/s  ETA %s  loss %.4g",
                    p.phase.c_str(), static_cast<long long>(p.iteration),
                    static_cast<long long>(p.iterations_total), rate, eta.c_str(), p.actor_loss);
    else
      std::snprintf(stats, sizeof stats,
                    "%s %lld/%lld ep  %.1f ep/s  ETA %s  success %.2f  reward %.2f%s",
                    p.phase.c_str(), static_cast<long long>(p.episode),
                    static_cast<long long>(p.episodes_total), rate, eta.c_str(),
                    p.recent_success_rate, p.recent_mean_reward,
                    p.has_eval ? ("  eval success " + fmt::format("{:.2f}", p.last_eval.success_rate.mean)).c_str() : "");
    if (bar_) {
      const int width = 24, filled = static_cast<int>(frac * width);
      std::fprintf(stderr, "\r[%s%s] %3.0f%% %s\033[K", std::string(filled, '#').c_str(),
                   std::string(width - filled, '.').c_str(), frac * 100, stats);
      if (finished) std::fputc('\n', stderr);
      std::fflush(stderr);
    } else {
      spdlog::info("{}", stats);
    }
  }

  void end_line() const {
    if (bar_) std::fputc('\n', stderr);
  }

 private:
  bool bar_;
  std::chrono::steady_clock::time_point last_{};
};

std::string default_run_name(const ExperimentConfig& cfg) {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  return cfg.learner.algo + "-s" + std::to_string(cfg.train.seed) + "-" + stamp;
}

void run_train(const TrainOptions& opt) {
  // first: a Ctrl-C during set-up then stops the run at its first step, with a checkpoint
  const std::atomic<bool>* stop = install_interrupt_handlers();
  const bool resuming = !opt.resume.empty();
  ExperimentConfig cfg;
  fs::path run_dir;
  if (resuming) {
    run_dir = opt.resume;
    if (!fs::exists(run_dir / "config.json"))
      throw std::invalid_argument("--resume " + opt.resume + ": not a run directory (no config.json)");
    if (!opt.config.config_file.empty() || !opt.config.overrides.empty() || !opt.seed.empty())
      throw std::invalid_argument("--resume continues a run with its own config.json; "
                                  "only --episodes and --threads may change");
    cfg = experiment_from_json(read_json_file(run_dir / "config.json"));
    if (opt.episodes_flag->count() > 0) cfg.train.episodes = opt.episodes;
    if (opt.threads_flag->count() > 0) cfg.train.threads = opt.threads;
    cfg.train.validate();
  } else {
    ConfigFlags flags = opt.config;
    // the preset goes first, so that --set can still change the flags it implies
    flags.overrides.insert(flags.overrides.begin(), "learner.algo=" + opt.algo);
    if (opt.episodes_flag->count() > 0) {
      require(opt.episodes > 0, "--episodes", opt.episodes, ">= 1");
      flags.overrides.push_back("train.episodes=" + std::to_string(opt.episodes));
    }
    if (!opt.seed.empty()) flags.overrides.push_back("train.seed=" + opt.seed);
    if (opt.threads_flag->count() > 0) {
      require(opt.threads > 0, "--threads", opt.threads, ">= 1");
      flags.overrides.push_back("train.threads=" + std::to_string(opt.threads));
    }
    cfg = load_experiment(flags);
    run_dir = fs::path(opt.runs_dir) / (opt.name.empty() ? default_run_name(cfg) : opt.name);
    if (fs::exists(run_dir) && !opt.force)
      throw std::invalid_argument("run directory '" + run_dir.string() +
                                  "' already exists; choose another --name, --resume it, or pass --force to replace it");
  }

  FlockingEnv env(cfg.env);
  ApfPolicy mu(cfg.apf, cfg.env);

  if (!resuming) {
    if (fs::exists(run_dir)) fs::remove_all(run_dir);  // --force
    fs::create_directories(run_dir);
    write_file_atomic(run_dir / "config.json", to_json(cfg).dump(2) + "\n");
    write_file_atomic(run_dir / "command.txt", opt.command_line + "\n");
  }
  auto file_sink = std::make_shared<spdlog::sinks::basic_file_sink_mt>((run_dir / "log.txt").string());
  file_sink->set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%l] %v");
  spdlog::default_logger()->sinks().push_back(file_sink);
  struct SinkGuard {
    ~SinkGuard() { spdlog::default_logger()->sinks().pop_back(); }
  } guard;

  spdlog::info("{} run directory: {}", resuming ? "resuming" : "training", run_dir.string());
  spdlog::info("algo {} (critic target {}, actor loss {}), {} episodes, seed {}", cfg.learner.algo,
               critic_target_name(cfg.learner.critic_target), actor_loss_name(cfg.learner.actor_loss),
               is_behaviour_cloning(cfg.learner) ? cfg.train.bc_episodes : cfg.train.episodes,
               cfg.train.seed);

  Trainer trainer(cfg.learner, cfg.train, env, mu, run_dir);
  if (resuming) {
    // a run killed before its first checkpoint has nothing to continue from: it starts over
    if (fs::exists(latest_checkpoint(run_dir)))
      trainer.resume(run_dir);
    else
      spdlog::warn("{} has no checkpoint yet; starting the run over from episode 0",
                   run_dir.string());
  }
  ProgressReporter progress;
  const TrainResult result =
      trainer.run([&progress](const TrainProgress& p) { progress(p); }, stop);

  if (result.status == TrainStatus::kInterrupted) {
    progress.end_line();
    throw Interrupted("interrupted after " + std::to_string(result.episodes) +
                      " episodes; checkpoint " + result.checkpoint.string() +
                      "; continue with: spa-cli train --resume " + run_dir.string());
  }
  if (result.has_eval)
    std::fputs(format_table(result.last_eval, "last periodic evaluation").c_str(), stdout);
  spdlog::info("done in {:.1f} s: {} episodes, {} env steps, {} updates; run directory {}",
               result.wall_s, result.episodes, result.env_steps, result.updates, run_dir.string());
  spdlog::info("evaluate it with: spa-cli evaluate --run {}", run_dir.string());
}

std::string quote_command(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    const bool plain = a.find_first_of(" \t\"'\\$`*?;&|<>()") == std::string::npos && !a.empty();
    if (!s.empty()) s += ' ';
    if (plain) {
      s += a;
    } else {
      s += '\'';
      for (char ch : a) s += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
      s += '\'';
    }
  }
  return s;
}

}  // namespace

void setup_train(CLI::App& app, int argc, char** argv) {
  auto opt = std::make_shared<TrainOptions>();
  opt->command_line = quote_command(argc, argv);
  auto* cmd = app.add_subcommand("train", "train MADDPG, SPA-MARL, an ablation or BC into a run directory");
  std::string algos;
  for (const auto& a : algo_names()) algos += (algos.empty() ? "" : " | ") + a;
  cmd->add_option("--algo", opt->algo, "algorithm preset: " + algos)->capture_default_str();
  opt->episodes_flag = cmd->add_option("--episodes", opt->episodes, "training episodes (default: train.episodes = 200000)");
  cmd->add_option("--seed", opt->seed, "run seed (default: train.seed = 0)");
  opt->threads_flag = cmd->add_option("--threads", opt->threads, "torch and evaluation threads (default: train.threads = 1)");
  add_config_flags(*cmd, opt->config);
  cmd->add_option("--name", opt->name, "run name (default: <algo>-s<seed>-<date>-<time>)");
  cmd->add_option("--runs-dir", opt->runs_dir, "where run directories go")->capture_default_str();
  cmd->add_option("--resume", opt->resume, "continue the run in this directory from its latest checkpoint");
  cmd->add_flag("--force", opt->force, "replace an existing run directory of the same name");
  cmd->callback([opt]() { run_train(*opt); });
}

}  // namespace spa::cli
