// spa-cli evaluate: the metrics of a policy over N seeded episodes, as the env's episode spec lists
// them (flocking: SPEC section 8's seven).

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "spa/core/run_paths.hpp"

namespace spa::cli {

namespace fs = std::filesystem;

namespace {

struct EvaluateOptions {
  PolicySource source;
  ConfigFlags config;
  int episodes = 0;            ///< unless given: eval.episodes of the config (2 500)
  std::string seed_base;       ///< empty: eval.seed_base of the config
  int threads = 0;             ///< unless given: eval.threads of the config (0 = all cores)
  CLI::Option* episodes_flag = nullptr;
  CLI::Option* threads_flag = nullptr;
  std::string out;             ///< empty: runs/eval-<policy> or RUN/eval
  bool force = false;
};

void run_evaluate(const EvaluateOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  ConfigFlags flags = opt.config;
  if (opt.episodes_flag->count() > 0) {
    require(opt.episodes > 0, "--episodes", opt.episodes, ">= 1");
    flags.overrides.push_back("eval.episodes=" + std::to_string(opt.episodes));
  }
  if (!opt.seed_base.empty()) {
    // checked as the flag the user typed, not as the --set it becomes
    const bool digits = opt.seed_base.find_first_not_of("0123456789") == std::string::npos;
    require(digits && opt.seed_base.size() <= 19, "--seed-base", opt.seed_base, "a non-negative integer below 10^19");
    flags.overrides.push_back("eval.seed_base=" + opt.seed_base);
  }
  if (opt.threads_flag->count() > 0) {
    require(opt.threads >= 0, "--threads", opt.threads, ">= 0 (0 = all cores)");
    flags.overrides.push_back("eval.threads=" + std::to_string(opt.threads));
  }
  LoadedPolicy loaded = load_policy(opt.source, flags);
  const auto out = std::filesystem::path(
      !opt.out.empty() ? opt.out
                       : !opt.source.run_dir.empty() ? opt.source.run_dir + "/eval"
                                                     : "runs/eval-" + loaded.label);
  const std::vector<std::string> files = {"metrics.json", "episodes.csv"};
  // --force replaces an earlier evaluation's two files, not files of the same name from elsewhere
  if (opt.force && fs::is_directory(out)) require_replaceable_evaluation(out, files);
  prepare_output_dir(out, files, opt.force);

  const auto env = make_env(loaded.config);
  spdlog::info("evaluating {} over {} episodes (seeds {}..), {} thread(s)", loaded.label,
               loaded.config.eval.episodes, loaded.config.eval.seed_base,
               loaded.config.eval.threads == 0 ? std::string("all")
                                               : std::to_string(loaded.config.eval.threads));
  const EvalResult result = evaluate(*env, *loaded.policy, loaded.config.eval);

  Json doc;
  doc["policy"] = loaded.label;
  doc["metrics"] = to_json(result.metrics);
  doc["config"] = to_json(loaded.config);
  write_file_atomic(out / "episodes.csv", episodes_csv(result.episodes, env->episode_spec()));
  write_file_atomic(out / "metrics.json", doc.dump(2) + "\n");

  std::fputs(format_table(result.metrics, "policy " + loaded.label).c_str(), stdout);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info("wrote {}/metrics.json and episodes.csv ({:.2f} s)", out.string(), wall);
}

}  // namespace

void setup_evaluate(CLI::App& app) {
  auto opt = std::make_shared<EvaluateOptions>();
  std::string counts;
  for (const auto& e : env_entries())
    counts += (counts.empty() ? "" : ", ") + e.name + "'s " + std::to_string(e.episode_spec().metrics.size());
  auto* cmd = app.add_subcommand("evaluate", "evaluate a policy over N seeded episodes (the env's metrics: " + counts + ")");
  add_policy_flags(*cmd, opt->source);
  add_config_flags(*cmd, opt->config);
  opt->episodes_flag = cmd->add_option("--episodes", opt->episodes, "number of episodes (default: eval.episodes = 2500)");
  cmd->add_option("--seed-base", opt->seed_base, "episode k uses seed S + k (default: eval.seed_base)")->type_name("UINT");
  opt->threads_flag = cmd->add_option("--threads", opt->threads, "worker threads, 0 = all cores (default: eval.threads)");
  cmd->add_option("--out", opt->out, "output directory (default: runs/eval-<policy>, or RUN/eval)")->check(path_flag());
  cmd->add_flag("--force", opt->force, "overwrite metrics.json / episodes.csv in --out");
  cmd->callback([opt]() { run_evaluate(*opt); });
}

}  // namespace spa::cli
