// spa-cli plot: convergence curves of training runs (the paper's Fig. 6 and 7): success rate on a
// fifth-root axis and reward on a symmetric-log axis against training episodes, one colour per
// algorithm, the mean over seeds as a line and their spread as a band.

#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "spa/core/config_io.hpp"
#include "spa/core/evaluator.hpp"
#include "spa/core/run_dir.hpp"
#include "spa/flocking/episode_render.hpp"
#include "spa/flocking/flocking_env.hpp"
#include "spa/experiment/flocking_entry.hpp"
#include "spa/plot/run_curves.hpp"
#include "spa/plot/svg_chart.hpp"

namespace spa::cli {

namespace {

namespace fs = std::filesystem;

struct PlotOptions {
  std::vector<std::string> inputs;  ///< run directories and sweep directories, in any mix
  std::string env;                  ///< --env: the env every run must be of (empty: the first run's)
  std::string out;                  ///< output directory
  bool force = false;
  std::string spread = "minmax";    ///< minmax | se
  double reward_linthresh = 1.0;    ///< reward units: where the symlog axis turns logarithmic
  std::string trajectory_seed;      ///< empty: no trajectory figure
  std::vector<std::string> trajectory_policies;  ///< two of: apf, a run directory
  std::string success_axis = "fifth-root";       ///< fifth-root (the paper's Fig. 6) | linear
  std::string reference_line = "auto";           ///< auto: a sweep's reference evaluation, else evaluated | none
};

// --- the APF controller as a reference line ---

/// The run directories among the inputs (each a run, or a sweep's runs/*/) that have a config.json,
/// in order (a sweep's runs by name).
std::vector<fs::path> run_dirs_of(const std::vector<fs::path>& inputs) {
  std::vector<fs::path> runs;
  for (const auto& in : inputs) {
    std::vector<fs::path> dirs{in};
    if (is_sweep_dir(in) && fs::is_directory(in / "runs")) {
      std::vector<fs::path> inside;
      for (const auto& d : fs::directory_iterator(in / "runs")) inside.push_back(d.path());
      std::sort(inside.begin(), inside.end());
      dirs.insert(dirs.end(), inside.begin(), inside.end());
    }
    for (const auto& d : dirs)
      if (fs::is_regular_file(RunDir(d).config())) runs.push_back(d);
  }
  return runs;
}

/// The env of the first run among the inputs: its config.json's env_name (flocking for
/// documents older than the registry, and when no run has a config.json).
std::string env_of_inputs(const std::vector<fs::path>& inputs) {
  const auto runs = run_dirs_of(inputs);
  return runs.empty() ? default_env_name() : env_name_of(read_json_file(RunDir(runs.front()).config()));
}

/// The reference policy's (the env's first prior's: the APF controller for flocking) metrics,
/// from a sweep's <policy>/metrics.json when an input is a sweep that has one, else evaluated
/// here on the first run's env (its config.json, eval section included: 2 500 seeds by default),
/// as `spa-cli evaluate --policy <policy>` would.
std::optional<EvalMetrics> reference_metrics(const std::vector<fs::path>& inputs, const std::vector<RunCurve>& runs,
                                             const EnvEntry& entry) {
  const std::vector<std::string> names = entry.episode_spec().metric_names();
  const std::string& reference = entry.priors.front();
  for (const auto& in : inputs) {
    const fs::path file = in / reference / "metrics.json";
    if (!is_sweep_dir(in) || !fs::is_regular_file(file)) continue;
    const Json doc = read_json_file(file);
    if (doc.contains("metrics")) return metrics_from_json(doc.at("metrics"), names);
  }
  if (runs.empty() || !fs::is_regular_file(RunDir(runs.front().dir).config())) return std::nullopt;
  const ExperimentConfig cfg = experiment_from_file(RunDir(runs.front().dir).config());
  const auto env = make_env(cfg);
  const auto policy = make_policy(reference, cfg);
  spdlog::info("evaluating the {} policy for the reference line ({} episodes, the env of {})", reference,
               cfg.eval.episodes, runs.front().dir.string());
  return evaluate(*env, *policy, cfg.eval).metrics;
}

/// Every key of a JSON document as "a.b" -> its value's text (arrays as one value).
void flatten(const Json& j, const std::string& prefix, std::map<std::string, std::string>& out) {
  if (j.is_object()) {
    for (const auto& item : j.items()) flatten(item.value(), prefix.empty() ? item.key() : prefix + "." + item.key(), out);
    return;
  }
  out[prefix] = j.is_string() ? j.get<std::string>() : j.dump();
}

/// Runs of one algorithm whose configs differ are different curves: each such run's label becomes
/// "algo [key=value; ...]" over the keys that differ among that algorithm's runs (the seed, the
/// thread counts and the checkpoint interval are no difference), so that a 200 000-episode run is
/// not pooled with short ones, nor 3 agents with 12.
void label_by_config(std::vector<RunCurve>& runs) {
  std::map<std::string, std::vector<std::size_t>> by_algo;
  std::vector<std::map<std::string, std::string>> configs(runs.size());
  for (std::size_t k = 0; k < runs.size(); ++k) {
    by_algo[runs[k].algo].push_back(k);
    if (!fs::is_regular_file(RunDir(runs[k].dir).config())) continue;
    // the fields that follow n compared as their rule ("auto"), so that only n itself differs
    Json doc = to_json(run_config_from_file(RunDir(runs[k].dir).config()));
    for (const char* key : {"seed", "threads", "save_every", "bc_save_every"}) doc["train"].erase(key);
    doc["eval"].erase("threads");
    flatten(doc, "", configs[k]);
  }
  for (const auto& [algo, members] : by_algo) {
    std::set<std::string> differing;
    for (std::size_t i : members)
      for (std::size_t j : members)
        for (const auto& [key, value] : configs[i]) {
          const auto it = configs[j].find(key);
          if (it == configs[j].end() || it->second != value) differing.insert(key);
        }
    if (differing.empty()) continue;
    for (std::size_t i : members) {
      std::string what;
      for (const auto& key : differing) {
        const auto it = configs[i].find(key);
        what += (what.empty() ? "" : "; ") + key + "=" + (it == configs[i].end() ? "-" : it->second);
      }
      runs[i].algo = algo + " [" + what + "]";
    }
  }
}

// --- trajectory figure (the paper's Fig. 4): two policies side by side on one seed ---

/// "apf" or a run directory; by default the first run of the first two algorithms given, or the
/// APF controller beside the only algorithm.
std::vector<std::string> trajectory_policies(const PlotOptions& opt, const std::vector<RunCurve>& runs) {
  if (!opt.trajectory_policies.empty()) {
    if (opt.trajectory_policies.size() != 2)
      throw std::invalid_argument("--trajectory-policies needs exactly two entries (apf or a run directory), got " +
                                  std::to_string(opt.trajectory_policies.size()));
    return opt.trajectory_policies;
  }
  std::vector<std::string> picked;
  std::vector<std::string> algos;
  for (const auto& r : runs) {
    if (std::find(algos.begin(), algos.end(), r.algo) != algos.end()) continue;
    algos.push_back(r.algo);
    picked.push_back(r.dir.string());
    if (picked.size() == 2) break;
  }
  if (picked.size() == 1) picked.insert(picked.begin(), "apf");
  return picked;
}

void add_trajectory_figure(const PlotOptions& opt, const std::vector<RunCurve>& runs, const std::string& env_name,
                           std::vector<std::pair<std::string, std::string>>& files) {
  if (opt.trajectory_seed.empty()) return;
  std::uint64_t seed = 0;
  try {
    std::size_t used = 0;
    seed = std::stoull(opt.trajectory_seed, &used);
    if (used != opt.trajectory_seed.size()) throw std::invalid_argument("trailing characters");
  } catch (const std::exception&) {
    throw std::invalid_argument("invalid --trajectory-seed = " + opt.trajectory_seed +
                                ": expected a non-negative integer");
  }
  const auto names = trajectory_policies(opt, runs);
  if (env_name != default_env_name())
    throw std::invalid_argument("--trajectory-seed: the trajectory figure draws env flocking, and these runs are env " +
                                env_name + "'s");
  std::vector<LoadedPolicy> loaded;
  for (const auto& name : names) {
    PolicySource source;
    if (name == "apf") source.name = "apf";
    else source.run_dir = name;
    loaded.push_back(load_policy(source, ConfigFlags{}));
  }
  // both panels play the left policy's env, so that they show the same scenario, where the right
  // one can fly it (a shared actor flies any n); else each plays its own (actors for 3 agents
  // cannot fly 6)
  const Json left_env = flocking(loaded[0].config).env, right_env = flocking(loaded[1].config).env;
  FlockingEnv env(flocking(loaded[0].config).env);
  const EpisodeTrace left = record_episode(env, *loaded[0].policy, seed);
  EpisodeTrace right;
  if (left_env == right_env) {
    right = record_episode(env, *loaded[1].policy, seed);
  } else {
    std::string difference;
    for (const auto& [key, value] : left_env.items())
      if (!right_env.contains(key) || right_env.at(key) != value)
        difference += (difference.empty() ? "" : ", ") + ("env." + key + " " + value.dump() + " and " +
                                                          (right_env.contains(key) ? right_env.at(key).dump() : "-"));
    try {
      right = record_episode(env, *loaded[1].policy, seed);
      spdlog::warn("the two policies were trained on different env configs ({}): both panels play (a) {}'s", difference,
                   loaded[0].label);
    } catch (const std::invalid_argument& e) {
      spdlog::warn("the two policies were trained on different env configs ({}), and (b) {} cannot fly (a) {}'s ({}): "
                   "each panel plays its own policy's env",
                   difference, loaded[1].label, loaded[0].label, e.what());
      FlockingEnv own(flocking(loaded[1].config).env);
      right = record_episode(own, *loaded[1].policy, seed);
    }
  }
  RenderOptions ro;
  ro.title = "Trajectories, seed " + std::to_string(seed);
  auto panel_title = [](const char* tag, const LoadedPolicy& p, const EpisodeTrace& t) {
    return std::string(tag) + " " + p.label + ": " + outcome_name(t.outcome) + ", " +
           std::to_string(t.length()) + " steps";
  };
  files.emplace_back("trajectory.svg",
                     render_svg_side_by_side(left, right, ro, panel_title("(a)", loaded[0], left),
                                             panel_title("(b)", loaded[1], right)));
}

void run_plot(const PlotOptions& opt) {
  const std::vector<fs::path> inputs(opt.inputs.begin(), opt.inputs.end());
  const std::string env_name = opt.env.empty() ? env_of_inputs(inputs) : env_entry(opt.env).name;
  const EnvEntry& entry = env_entry(env_name);
  const std::string success_metric = success_metric_name(entry.episode_spec());
  const std::string return_metric = return_metric_name(entry.episode_spec());
  const std::vector<std::string> metrics{success_metric, return_metric};
  require(opt.reward_linthresh > 0.0, "--reward-linthresh", opt.reward_linthresh, "> 0");
  const Spread spread = opt.spread == "se" ? Spread::kStandardError : Spread::kMinMax;

  // read and validate everything, and render every file, before anything is written
  for (const auto& dir : run_dirs_of(inputs)) {
    const std::string e = env_name_of(read_json_file(RunDir(dir).config()));
    if (e != env_name)
      throw std::invalid_argument("plot: " + dir.string() + " is a run of env " + e + ", and " +
                                  (opt.env.empty() ? "the first run's env is " : "--env is ") + env_name +
                                  "; plot the runs of one env together");
  }
  RunSelection selection = read_runs(inputs, metrics);
  label_by_config(selection.runs);

  for (const auto& dir : selection.not_started)
    spdlog::warn("{}: no evaluation in metrics/eval.csv yet, left out", dir.string());
  const std::vector<AlgoCurves> curves = group_curves(selection.runs, metrics, spread);
  for (const auto& c : curves) {
    spdlog::info("{}: {} run(s), {} evaluation point(s), episodes {}..{}", c.algo, c.runs.size(),
                 c.episodes.size(), c.episodes.front(), c.episodes.back());
    if (c.dropped_points > 0)
      spdlog::warn("{}: {} evaluation row(s) left out because not every run has them (a run cut short?)",
                   c.algo, c.dropped_points);
  }

  const bool linear = opt.success_axis == "linear";
  const std::string success_label = metric_label(success_metric);
  LineChart success = curve_chart(curves, success_metric,
                                  linear ? success_label : success_label + " (fifth-root scale)",
                                  lowercase(success_label),
                                  AxisTransform{linear ? AxisScale::kLinear : AxisScale::kFifthRoot, 1.0},
                                  algorithm_names());
  success.y_min = 0.0;  // a rate: the whole [0, 1], so that figures of different runs compare
  success.y_max = 1.0;
  LineChart reward = curve_chart(curves, return_metric, metric_label(return_metric) + " (symlog scale)",
                                 lowercase(metric_label(return_metric)),
                                 AxisTransform{AxisScale::kSymlog, opt.reward_linthresh}, algorithm_names());
  std::string subtitle = "line: mean over seeds; band: " + spread_description(spread);
  if (opt.reference_line == "auto") {
    if (const auto ref = reference_metrics(inputs, selection.runs, entry)) {
      const std::string label = reference_label(entry);
      success.references.push_back({label, ref->at(success_metric).mean, ""});
      reward.references.push_back({label, ref->at(return_metric).mean, ""});
      subtitle += "; dashed: the " + label;
    }
  }

  const auto single = [&](LineChart chart) {
    Figure fig;
    fig.title = chart.title;
    fig.subtitle = subtitle;
    chart.title.clear();
    fig.panels.push_back(std::move(chart));
    return render_svg(fig);
  };
  Figure convergence;
  convergence.title = "Convergence curves";
  convergence.subtitle = subtitle;
  convergence.panels = {success, reward};

  std::vector<std::pair<std::string, std::string>> files{
      {"convergence.svg", render_svg(convergence)},
      {"success_rate.svg", single(success)},
      {"reward.svg", single(reward)},
      {"curves.csv", curves_csv(curves)},
  };
  add_trajectory_figure(opt, selection.runs, env_name, files);

  const fs::path out(opt.out);
  std::vector<std::string> names;
  std::string listed;
  for (const auto& [name, content] : files) {
    names.push_back(name);
    listed += (listed.empty() ? "" : ", ") + name;
  }
  prepare_output_dir(out, names, opt.force);
  for (const auto& [name, content] : files) write_file_atomic(out / name, content);
  spdlog::info("wrote {} to {}", listed, out.string());
}

}  // namespace

void setup_plot(CLI::App& app) {
  auto opt = std::make_shared<PlotOptions>();
  auto* cmd = app.add_subcommand(
      "plot", "convergence curves (success rate, reward) of training runs, grouped by algorithm");
  cmd->add_option("dirs", opt->inputs, "run directories (RUN/metrics/eval.csv) and sweep directories (SWEEP/runs/*/)")
      ->required();
  cmd->add_option("--env", opt->env, "refuse runs of another env than this one (" + join(env_names(), " | ") +
                                         "; default: the first run's env)");
  cmd->add_option("--out", opt->out, "output directory for convergence.svg, success_rate.svg, reward.svg, curves.csv (and trajectory.svg)")
      ->required()
      ->check(path_flag());
  cmd->add_flag("--force", opt->force, "overwrite those files in --out");
  cmd->add_option("--spread", opt->spread,
                  "band around the mean: minmax = lowest to highest seed, se = mean ± standard error over seeds")
      ->check(CLI::IsMember({"minmax", "se"}))
      ->capture_default_str();
  cmd->add_option("--reward-linthresh", opt->reward_linthresh,
                  "reward units where the symlog reward axis turns from linear to logarithmic")
      ->capture_default_str();
  cmd->add_option("--trajectory-seed", opt->trajectory_seed,
                  "also draw trajectory.svg: this seed's episode played by two policies side by side")
      ->type_name("UINT");
  cmd->add_option("--trajectory-policies", opt->trajectory_policies,
                  "the two policies of trajectory.svg, each apf or a run directory (default: the first "
                  "run of the first two algorithms, or apf beside the only one)")
      ->delimiter(',');
  cmd->add_option("--success-axis", opt->success_axis,
                  "the success rate's y axis: fifth-root (the paper's Fig. 6, spreads out rates near 0) or linear")
      ->check(CLI::IsMember({"fifth-root", "linear"}))
      ->capture_default_str();
  // --apf-line: its name from when flocking was the only env, kept for scripts that give it
  cmd->add_option("--reference-line,--apf-line", opt->reference_line,
                  "auto: draw the env's reference policy's success and reward as dashed lines (the APF "
                  "controller for flocking; a sweep's evaluation of it, else evaluated on the runs' env); "
                  "none: leave them out")
      ->check(CLI::IsMember({"auto", "none"}))
      ->capture_default_str();
  cmd->callback([opt]() { run_plot(*opt); });
}

}  // namespace spa::cli
