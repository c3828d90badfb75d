// spa-cli report: one self-contained index.html of a sweep (inline SVG and CSS, no script, no
// network): the paper's Table 1 layout over seeds, every seed's row, budgets and wall time,
// convergence curves with the APF controller drawn, trajectories, each algorithm's configuration
// against the defaults, and the commands that made it. It reads what the sweep wrote (sweep.json,
// results.json, and runs/ and logs/ where they are), so it also works on a sweep's committed
// summary (docs/results/<name>/) without its run directories.

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "spa/core/config_io.hpp"
#include "spa/core/evaluator.hpp"
#include "spa/core/run_dir.hpp"
#include "spa/core/xml.hpp"
#include "spa/flocking/episode_render.hpp"
#include "spa/flocking/flocking_env.hpp"
#include "spa/experiment/flocking_entry.hpp"
#include "spa/flocking/flocking_spec.hpp"
#include "sweep_plan.hpp"
#include "spa/plot/run_curves.hpp"
#include "spa/plot/svg_chart.hpp"
#include "sweep.hpp"

namespace spa::cli {

namespace {

namespace fs = std::filesystem;

struct ReportOptions {
  std::string sweep;
  std::string env;  ///< --env: the env the sweep must be of (empty: whichever it is)
  std::string out;
  bool force = false;
  std::uint64_t trajectory_seed = 3;
  std::string command_line;
};

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string esc(const std::string& s) { return xml_escape(s); }

/// How many decimals a metric's column shows: rates to 3, reward to 3, lengths to 2, steps and
/// force to 1 (the paper's Table 1 precision).
int decimals(const std::string& metric) {
  if (metric == "time_steps" || metric == "force") return 1;
  if (metric == "flock_distance") return 2;
  return 3;
}

std::string cell(const EvalMetrics& m, const std::string& name) {
  const auto& v = m.at(name);
  const int d = decimals(name);
  if (!std::isfinite(v.mean)) return "&ndash;";
  return fmt::format("{:.{}f}<span class=\"se\"> &plusmn; {:.{}f}</span>", v.mean, d, v.stderr_, d);
}

/// One algorithm's row of results.json, read back.
struct AlgoResult {
  std::string algo;
  std::optional<EvalMetrics> pooled;
  std::vector<std::string> runs;
  std::string stderr_over;
};

/// One run: its final evaluation, its curve, what the trainer and the logs recorded.
struct RunResult {
  std::string name, algo;
  std::uint64_t seed = 0;
  EvalMetrics metrics;
  RunCurve curve;
  double env_steps = kNaN, updates = kNaN, episodes = kNaN;
  std::string command;  ///< runs/<name>/command.txt, when the run directory is there
};

RunCurve curve_from_json(const std::string& name, const std::string& algo, std::uint64_t seed, const Json& c) {
  RunCurve r;
  r.dir = fs::path("runs") / name;
  r.algo = algo;
  r.seed = static_cast<std::int64_t>(seed);
  if (!c.is_object() || !c.contains("episodes")) return r;
  const auto column = [&](const Json& col) {
    std::vector<double> v;
    for (const auto& x : col) v.push_back(x.is_number() ? x.get<double>() : kNaN);
    return v;
  };
  r.episodes = column(c.at("episodes"));
  for (const auto& [k, v] : c.items())
    if (k != "episodes") r.metrics[k] = column(v);
  return r;
}

double last_finite(const RunCurve& c, const std::string& column) {
  const auto it = c.metrics.find(column);
  if (it == c.metrics.end()) return kNaN;
  for (auto v = it->second.rbegin(); v != it->second.rend(); ++v)
    if (std::isfinite(*v)) return *v;
  return kNaN;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

/// Wall seconds of each child the sweep finished, by label (logs/sweep.log: "finished train
/// <label> in S s"); a restarted sweep's later line wins.
std::map<std::string, double> child_wall_times(const fs::path& dir, const std::string& kind) {
  std::map<std::string, double> out;
  std::ifstream in(dir / "logs" / "sweep.log");
  const std::string key = "finished " + kind + " ";
  for (std::string line; std::getline(in, line);) {
    const auto at = line.find(key);
    const auto in_pos = line.rfind(" in ");
    if (at == std::string::npos || in_pos == std::string::npos || in_pos < at) continue;
    const std::string label = line.substr(at + key.size(), in_pos - at - key.size());
    try {
      out[label] = std::stod(line.substr(in_pos + 4));
    } catch (const std::exception&) {
    }
  }
  return out;
}

std::string format_seconds(double s) {
  if (!std::isfinite(s)) return "&ndash;";
  if (s >= 3600) return fmt::format("{:.1f} h", s / 3600.0);
  if (s >= 60) return fmt::format("{:.1f} min", s / 60.0);
  return fmt::format("{:.0f} s", s);
}

std::string format_count(double v) {
  if (!std::isfinite(v)) return "&ndash;";
  return fmt::format("{:.0f}", v);
}

/// The sweep command that makes this sweep again (its manifest's flags, --env included), named by
/// the binary that ran it (spa-cli, or a program of one's own such as rendezvous-cli).
std::string sweep_command(const SweepManifest& m, const fs::path& dir) {
  std::vector<std::string> args{"sweep", "--algos"};
  std::string algos, seeds;
  for (const auto& a : m.algos) algos += (algos.empty() ? "" : ",") + a;
  for (auto s : m.seeds) seeds += (seeds.empty() ? "" : ",") + std::to_string(s);
  args.insert(args.end(), {algos, "--seeds", seeds});
  if (m.episodes > 0) args.insert(args.end(), {"--episodes", std::to_string(m.episodes)});
  args.insert(args.end(), {"--eval-episodes", std::to_string(m.eval_episodes)});
  // the sweep's default packs every seed together; any other size is spelled out
  if (m.pack != static_cast<int>(m.seeds.size())) args.insert(args.end(), {"--pack", std::to_string(m.pack)});
  append_config_flags(m.config, args);
  if (!m.init_from.empty()) args.insert(args.end(), {"--init-from", m.init_from});
  args.insert(args.end(), {"--out", dir.filename().string()});
  const std::string made_by = fs::path(m.spa_cli).filename().string();
  return (made_by.empty() ? program_name() : made_by) + join_quoted(args);
}

/// What an algorithm's runs change against the defaults of its preset: the sweep's --preset,
/// --config and --set flags as they resolve (the budget and seed are shown in their own tables).
std::vector<std::string> config_differences(const SweepManifest& m, const std::string& algo) {
  const SweepMember member{algo, m.seeds.empty() ? 0 : m.seeds.front(), algo};
  const ExperimentConfig used_config = member_config(m, member, 1);
  // against the defaults of the sweep's own env (its entry's patch included), not flocking's
  ConfigFlags plain;
  plain.env = used_config.env_name();
  plain.overrides.push_back("learner.algo=" + algo);
  Json base = to_json(load_experiment(plain)), used = to_json(used_config);
  for (Json* j : {&base, &used}) {
    (*j)["train"].erase("seed");
    (*j)["train"].erase("episodes");
    (*j)["train"].erase("threads");
    (*j)["eval"].erase("threads");
  }
  return json_differences(base, used, "by default");
}

/// The first evaluation seed of the sweep's runs (eval.seed_base of their resolved config).
std::string eval_seed_base(const SweepManifest& m) {
  if (m.algos.empty() || m.seeds.empty()) return "eval.seed_base";
  try {
    return std::to_string(member_config(m, {m.algos.front(), m.seeds.front(), m.algos.front()}, 1).eval.seed_base);
  } catch (const std::exception&) {
    return "eval.seed_base";
  }
}

/// What the page reads of the sweep's env: its success and return metrics, its reference policy.
struct ReportEnv {
  std::string success;    ///< flocking: success_rate
  std::string ret;        ///< flocking: reward
  std::string reference;  ///< the sweep's reference policy (flocking: apf)
  std::string label;      ///< its name on the page (flocking: APF controller)
  bool flocking = true;   ///< the trajectory figure draws flocking only
  std::string goal;       ///< what a success is, in the summary (flocking: reaches the target)
};

ReportEnv report_env(const SweepManifest& m) {
  const EnvEntry& entry = load_experiment(m.config).entry();
  return {success_metric_name(entry.episode_spec()), return_metric_name(entry.episode_spec()), reference_policy(m),
          reference_label(entry), entry.name == default_env_name(),
          entry.name == default_env_name()
              ? std::string("reaches the target")
              : "ends " + entry.episode_spec().outcome_name(entry.episode_spec().success_outcome)};
}

/// The convergence figure: success and reward against episodes, the reference policy dashed.
std::string convergence_svg(const std::vector<AlgoCurves>& curves, const std::optional<EvalMetrics>& apf,
                            bool linear_success, const ReportEnv& e) {
  const std::string sl = metric_label(e.success);
  LineChart success = curve_chart(curves, e.success, linear_success ? sl : sl + " (fifth-root scale)",
                                  lowercase(sl),
                                  AxisTransform{linear_success ? AxisScale::kLinear : AxisScale::kFifthRoot, 1.0},
                                  algorithm_names());
  success.y_min = 0.0;
  success.y_max = 1.0;
  LineChart reward = curve_chart(curves, e.ret, metric_label(e.ret) + " (symlog scale)", lowercase(metric_label(e.ret)),
                                 AxisTransform{AxisScale::kSymlog, 1.0}, algorithm_names());
  if (apf) {
    success.references.push_back({e.label, apf->at(e.success).mean, ""});
    reward.references.push_back({e.label, apf->at(e.ret).mean, ""});
  }
  Figure f;
  f.title = linear_success ? "Convergence (linear success axis)" : "Convergence curves";
  f.subtitle = "periodic evaluations during training; line: mean over seeds, band: lowest to highest seed" +
               std::string(apf ? "; dashed: the " + e.label + " (final evaluation)" : "");
  f.panels = {success, reward};
  return render_svg(f);
}

/// APF beside the best algorithm's first run on one seed (the paper's Fig. 4), when the run's
/// trained actors can be loaded here; else why not.
std::string trajectory_section(const fs::path& dir, const std::vector<RunResult>& runs, const std::string& best,
                               std::uint64_t seed) {
  const auto it = std::find_if(runs.begin(), runs.end(), [&](const RunResult& r) { return r.algo == best; });
  if (it == runs.end()) return "<p>No trained run to draw.</p>\n";
  const fs::path run = dir / "runs" / it->name;
  if (!fs::exists(RunDir(run).latest_checkpoint()))
    return "<p>Not drawn: <code>" + esc(run.string()) +
           "</code> has no checkpoint here (a committed summary keeps no run directories).</p>\n";
  try {
    PolicySource trained;
    trained.run_dir = run.string();
    LoadedPolicy learner = load_policy(trained, ConfigFlags{});
    // the APF controller of the run's own config, so both panels play the same scenario
    const auto apf = make_policy("apf", learner.config);
    FlockingEnv env(flocking(learner.config).env);
    const EpisodeTrace left = record_episode(env, *apf, seed);
    const EpisodeTrace right = record_episode(env, *learner.policy, seed);
    RenderOptions ro;
    ro.title = "Trajectories, seed " + std::to_string(seed);
    const auto title = [](const char* tag, const std::string& who, const EpisodeTrace& t) {
      return std::string(tag) + " " + who + ": " + outcome_name(t.outcome) + ", " + std::to_string(t.length()) +
             " steps";
    };
    return "<figure>" + render_svg_side_by_side(left, right, ro, title("(a)", "APF controller", left),
                                                title("(b)", it->name, right)) +
           "<figcaption>One evaluation episode (seed " + std::to_string(seed) + ") played by the APF controller "
           "and by <code>" + esc(it->name) + "</code>.</figcaption></figure>\n";
  } catch (const std::exception& e) {
    return "<p>Not drawn: " + esc(e.what()) + "</p>\n";
  }
}

const char* kStyle = R"(body{font-family:Helvetica,Arial,sans-serif;margin:2em auto;max-width:1200px;color:#222;padding:0 1em}
h1{font-size:1.6em}h2{font-size:1.25em;margin-top:1.8em;border-bottom:1px solid #ddd}
table{border-collapse:collapse;margin:.6em 0;font-size:.92em}th,td{border:1px solid #ccc;padding:.25em .55em;text-align:right}
th{background:#f3f3f3}td:first-child,th:first-child{text-align:left}tr.apf td{background:#fafafa;font-style:italic}
.se{color:#777;font-size:.9em}.best{font-weight:bold}code,pre{background:#f6f6f6;font-size:.9em}
pre{padding:.6em;overflow-x:auto;white-space:pre-wrap}figure{margin:1em 0}figure svg{max-width:100%;height:auto}
.summary{background:#eef6ee;border-left:4px solid #4a4;padding:.6em 1em}.note{color:#555})";

struct Report {
  std::string html;
  std::string table;    ///< Table 1 as text, printed on stdout
  std::string summary;  ///< the one sentence printed under it
};

/// Table 1 for a terminal: a row per method, mean (standard error) per metric.
std::string text_table(const std::vector<AlgoResult>& algos, const std::optional<EvalMetrics>& apf,
                       const std::vector<std::string>& names, const ReportEnv& e) {
  // the first column as wide as its longest label: an env's reference label ("nearest-landmark
  // policy") may be longer than any algorithm's name
  std::size_t w = 18;
  for (const auto& a : algos) w = std::max(w, a.algo.size());
  w = std::max(w, e.label.size());
  std::string t = fmt::format("{:<{}} {:>5}", "method", w, "seeds");
  for (const auto& n : names) t += fmt::format(" {:>18}", n);
  t += "\n";
  const auto row = [&](const std::string& label, const std::string& seeds, const std::optional<EvalMetrics>& m) {
    t += fmt::format("{:<{}} {:>5}", label, w, seeds);
    for (const auto& n : names) {
      const int d = decimals(n);
      t += m ? fmt::format(" {:>18}", fmt::format("{:.{}f} ({:.{}f})", m->at(n).mean, d, m->at(n).stderr_, d))
             : fmt::format(" {:>18}", "-");
    }
    t += "\n";
  };
  for (const auto& a : algos) row(a.algo, std::to_string(a.runs.size()), a.pooled);
  row(e.label, "-", apf);
  return t;
}

/// What the page is made of: the sweep read back from its manifest and results.json.
struct SweepReadback {
  fs::path dir;
  fs::path manifest_file;
  SweepManifest m;
  ReportEnv e;
  std::vector<std::string> names;  ///< the env's metrics, in its table's order
  std::vector<AlgoResult> algos;   ///< the learners, in the sweep's order
  std::optional<EvalMetrics> apf;  ///< the reference policy
  std::vector<RunResult> runs;
  std::string best;                ///< the learner of the highest success; empty: none evaluated
  double best_success = -1.0;
};

SweepReadback read_sweep(const fs::path& dir, const ReportOptions& opt) {
  const fs::path manifest_file = dir / "sweep.json", results_file = dir / "results.json";
  if (!fs::is_regular_file(manifest_file)) {
    if (fs::is_regular_file(RunDir(dir).config()))
      throw std::invalid_argument("report: '" + dir.string() +
                                  "' is a training run, not a sweep; report reads a sweep directory (" + program_name() + " sweep "
                                  "... --out DIR). For one run: " + program_name() + " evaluate --run " + dir.string() +
                                  " (the metrics) and " + program_name() + " plot " + dir.string() + " --out FIGS (its curves)");
    throw std::invalid_argument("report: '" + dir.string() + "' is not a sweep directory (no sweep.json)");
  }
  if (!fs::is_regular_file(results_file))
    throw std::invalid_argument("report: '" + results_file.string() +
                                "' is missing; aggregate the sweep first (" + program_name() + " sweep --out " + dir.string() +
                                " --aggregate-only)");
  SweepReadback d;
  d.dir = dir;
  d.manifest_file = manifest_file;
  d.m = read_manifest(manifest_file);
  const SweepManifest& m = d.m;
  const Json results = read_json_file(results_file);
  d.e = report_env(m);
  const ReportEnv& e = d.e;
  const std::string sweep_env = load_experiment(m.config).env_name();
  if (!opt.env.empty() && opt.env != sweep_env) {
    env_entry(opt.env);  // an unknown name first, naming the envs
    throw std::invalid_argument("report --env " + opt.env + ": '" + dir.string() + "' is a sweep of env " + sweep_env);
  }
  d.names = load_experiment(m.config).entry().episode_spec().metric_names();
  const std::vector<std::string>& names = d.names;

  std::vector<AlgoResult>& algos = d.algos;
  std::optional<EvalMetrics>& apf = d.apf;
  for (const auto& [algo, a] : results.at("algorithms").items()) {
    AlgoResult r;
    r.algo = algo;
    if (a.contains("metrics") && a.at("metrics").is_object()) r.pooled = metrics_from_json(a.at("metrics"), names);
    r.runs = a.value("runs", std::vector<std::string>{});
    r.stderr_over = a.value("stderr_over", "");
    if (algo == e.reference) apf = r.pooled;
    else algos.push_back(std::move(r));
  }
  // the sweep's own order, not the JSON object's
  std::vector<AlgoResult> ordered;
  for (const auto& name : m.algos)
    for (auto& a : algos)
      if (a.algo == name) ordered.push_back(a);
  algos = ordered;

  std::vector<RunResult>& runs = d.runs;
  for (const auto& a : algos)
    for (const auto& name : a.runs) {
      const Json& j = results.at("runs").at(name);
      RunResult r;
      r.name = name;
      r.algo = a.algo;
      r.seed = j.value("seed", std::uint64_t{0});
      r.metrics = metrics_from_json(j.at("metrics"), names);
      r.curve = curve_from_json(name, a.algo, r.seed, j.value("curve", Json()));
      r.env_steps = last_finite(r.curve, "env_steps");
      r.updates = last_finite(r.curve, "updates");
      r.episodes = r.curve.episodes.empty() ? kNaN : r.curve.episodes.back();
      const fs::path run = dir / "runs" / name;
      if (fs::is_regular_file(RunDir(run).results())) {
        const Json t = read_json_file(RunDir(run).results());
        r.env_steps = t.value("env_steps", r.env_steps);
        r.updates = t.value("updates", r.updates);
        r.episodes = t.value("episodes", r.episodes);
      }
      if (fs::is_regular_file(RunDir(run).command())) r.command = read_text(RunDir(run).command());
      runs.push_back(std::move(r));
    }

  for (const auto& a : algos)
    if (a.pooled && a.pooled->at(e.success).mean > d.best_success) {
      d.best_success = a.pooled->at(e.success).mean;
      d.best = a.algo;
    }
  return d;
}

/// The one sentence under the table: the best learner's success, and how its seeds compare with
/// the reference policy.
std::string summary_sentence(const SweepReadback& d) {
  const auto& m = d.m;
  const auto& e = d.e;
  const auto& algos = d.algos;
  const auto& apf = d.apf;
  const auto& runs = d.runs;
  const auto& best = d.best;
  const auto& best_success = d.best_success;
  std::string summary;
  if (!best.empty()) {
    int above = 0, seeds = 0;
    for (const auto& r : runs)
      if (r.algo == best) {
        ++seeds;
        if (apf && r.metrics.at(e.success).mean > apf->at(e.success).mean) ++above;
      }
    const auto& b = algos[static_cast<std::size_t>(std::find_if(algos.begin(), algos.end(), [&](const AlgoResult& a) {
                                                      return a.algo == best;
                                                    }) - algos.begin())];
    summary = fmt::format("{} {} in {:.1f} % of {} evaluation episodes (mean over {} seed{}, "
                          "± {:.1f} percentage points, the standard error over seeds)",
                          best, e.goal, 100.0 * best_success, m.eval_episodes, seeds, seeds == 1 ? "" : "s",
                          100.0 * b.pooled->at(e.success).stderr_);
    if (apf) {
      std::string verdict;
      if (seeds == 1)
        verdict = above == 1 ? "its one seed beats it" : "its one seed does not beat it";
      else if (above == 0)
        verdict = fmt::format("none of its {} seeds beats it", seeds);
      else if (above == seeds)
        verdict = fmt::format("{} of its {} seeds beat it", above, seeds);
      else
        verdict = fmt::format("{} of its {} seeds beat{} it, the other{} not", above, seeds,
                              above == 1 ? "s" : "", seeds - above == 1 ? " does" : "s do");
      summary += fmt::format(" against {:.1f} % for the {} it learns from; {}", 100.0 * apf->at(e.success).mean,
                             e.label, verdict);
    }
    summary += ".";
  } else {
    summary = "No run of this sweep has a final evaluation yet.";
  }

  return summary;
}

/// Table 1: a row per learner and the reference policy, the best per column in bold.
std::string table1_section(const SweepReadback& d) {
  const auto& m = d.m;
  const auto& e = d.e;
  const auto& names = d.names;
  const auto& algos = d.algos;
  const auto& apf = d.apf;
  std::string h;
  h += "<h2 id=\"table1\">Results (the paper's Table 1 layout)</h2>\n";
  h += fmt::format("<p class=\"note\">Each learner: mean &plusmn; standard error over its seeds of the per-seed "
                   "means, each over {} evaluation episodes (seeds {}..). The {} is deterministic and "
                   "evaluated once: its &plusmn; is over episodes. Bold: the best learner in the column, where more (success, return) or less (failures, distances) is better; a length or a force has none.</p>\n",
                   m.eval_episodes, eval_seed_base(m), esc(e.label));
  h += "<table id=\"table1-data\">\n<tr><th>method</th><th>seeds</th>";
  for (const auto& n : names) h += "<th>" + esc(n) + "</th>";
  h += "</tr>\n";
  // the best learner per column, where the spec says which way is better (not for a length or a
  // force, where fewer is no merit)
  std::map<std::string, std::string> best_in;
  for (const auto& spec_metric : load_experiment(m.config).entry().episode_spec().metrics) {
    const std::string& n = spec_metric.name;
    if (spec_metric.better == MetricSpec::Better::kNeither) continue;
    const bool high = spec_metric.better == MetricSpec::Better::kHigher;
    double v = high ? -1e300 : 1e300;
    for (const auto& a : algos)
      if (a.pooled && (high ? a.pooled->at(n).mean > v : a.pooled->at(n).mean < v)) {
        v = a.pooled->at(n).mean;
        best_in[n] = a.algo;
      }
  }
  for (const auto& a : algos) {
    h += "<tr><td>" + esc(a.algo) + "</td><td>" + std::to_string(a.runs.size()) + "</td>";
    for (const auto& n : names)
      h += std::string("<td") + (best_in[n] == a.algo ? " class=\"best\"" : "") + ">" +
           (a.pooled ? cell(*a.pooled, n) : "&ndash;") + "</td>";
    h += "</tr>\n";
  }
  h += "<tr class=\"apf\"><td>" + esc(e.label) + "</td><td>&ndash;</td>";
  for (const auto& n : names) h += "<td>" + (apf ? cell(*apf, n) : std::string("&ndash;")) + "</td>";
  h += "</tr>\n</table>\n";

  return h;
}

/// Every run's final evaluation.
std::string seeds_section(const SweepReadback& d) {
  const auto& names = d.names;
  const auto& runs = d.runs;
  std::string h;
  h += "<h2 id=\"seeds\">Every seed</h2>\n<table id=\"seeds-data\">\n<tr><th>run</th><th>seed</th>";
  for (const auto& n : names) h += "<th>" + esc(n) + "</th>";
  h += "</tr>\n";
  for (const auto& r : runs) {
    h += "<tr><td>" + esc(r.name) + "</td><td>" + std::to_string(r.seed) + "</td>";
    for (const auto& n : names) h += "<td>" + cell(r.metrics, n) + "</td>";
    h += "</tr>\n";
  }
  h += "</table>\n<p class=\"note\">Here &plusmn; is the standard error over that run's evaluation episodes.</p>\n";

  return h;
}

/// Episodes, env steps, updates and wall times per run.
std::string budgets_section(const SweepReadback& d) {
  const auto& dir = d.dir;
  const auto& m = d.m;
  const auto& runs = d.runs;
  std::string h;
  const auto train_wall = child_wall_times(dir, "train");
  const auto eval_wall = child_wall_times(dir, "evaluate");
  const std::vector<SweepMember> members = sweep_members(m);
  const std::vector<SweepPack> packs = sweep_packs(m);
  h += "<h2 id=\"budgets\">Budgets and wall time</h2>\n<table id=\"budgets-data\">\n"
       "<tr><th>run</th><th>episodes</th><th>env steps</th><th>updates</th><th>training wall time</th>"
       "<th>evaluation wall time</th></tr>\n";
  for (const auto& r : runs) {
    // a pack's training is one child for all its seeds: its time is listed on each
    std::string train = "&ndash;";
    for (const auto& pk : packs)
      for (int i : pk.members)
        if (members[static_cast<std::size_t>(i)].name == r.name && train_wall.count(pk.label))
          train = format_seconds(train_wall.at(pk.label)) + (pk.members.size() > 1 ? " (pack " + esc(pk.label) + ")" : "");
    h += "<tr><td>" + esc(r.name) + "</td><td>" + format_count(r.episodes) + "</td><td>" + format_count(r.env_steps) +
         "</td><td>" + format_count(r.updates) + "</td><td>" + train + "</td><td>" +
         (eval_wall.count(r.name) ? format_seconds(eval_wall.at(r.name)) : "&ndash;") + "</td></tr>\n";
  }
  h += "</table>\n";
  if (train_wall.empty())
    h += "<p class=\"note\">No wall times: this directory has no logs/sweep.log.</p>\n";

  return h;
}

/// The convergence figures, fifth-root and linear success axes.
std::string curves_section(const SweepReadback& d) {
  const auto& e = d.e;
  const auto& apf = d.apf;
  const auto& runs = d.runs;
  std::string h;
  h += "<h2 id=\"curves\">Convergence</h2>\n";
  std::vector<RunCurve> curves_in;
  for (const auto& r : runs)
    if (!r.curve.episodes.empty()) curves_in.push_back(r.curve);
  if (curves_in.empty()) {
    h += "<p>No evaluation curves in results.json.</p>\n";
  } else {
    const auto curves = group_curves(curves_in, {e.success, e.ret}, Spread::kMinMax);
    h += "<figure id=\"convergence\">" + convergence_svg(curves, apf, false, e) + "</figure>\n";
    h += "<figure id=\"convergence-linear\">" + convergence_svg(curves, apf, true, e) + "</figure>\n";
  }

  return h;
}

/// What each algorithm's runs change against its preset's defaults.
std::string config_section(const SweepReadback& d) {
  const auto& m = d.m;
  const auto& algos = d.algos;
  std::string h;
  const std::string env = load_experiment(m.config).env_name();
  h += "<h2 id=\"config\">Configuration against the defaults</h2>\n<p class=\"note\">What each algorithm's "
       "runs change against the defaults of its preset on env " + esc(env) + " (<code>" + esc(program_name()) +
       " config" + (env == default_env_name() ? std::string() : " --env " + esc(env)) +
       " --set learner.algo=ALGO</code>); "
       "budget and seeds are above.</p>\n<table id=\"config-data\">\n<tr><th>algorithm</th><th>differences</th></tr>\n";
  for (const auto& a : algos) {
    std::string diffs;
    try {
      for (const auto& d : config_differences(m, a.algo)) diffs += "<code>" + esc(d) + "</code><br>";
    } catch (const std::exception& e) {
      diffs = "not resolvable here: " + esc(e.what());
    }
    h += "<tr><td>" + esc(a.algo) + "</td><td style=\"text-align:left\">" + (diffs.empty() ? "none" : diffs) +
         "</td></tr>\n";
  }
  h += "</table>\n";

  return h;
}

/// The sweep's command, this page's, and each run's training command.
std::string commands_section(const SweepReadback& d, const ReportOptions& opt) {
  const auto& dir = d.dir;
  const auto& manifest_file = d.manifest_file;
  const auto& m = d.m;
  const auto& runs = d.runs;
  std::string h;
  h += "<h2 id=\"commands\">How it was made</h2>\n<p>The sweep (its manifest, sweep.json, written " +
       esc(read_json_file(manifest_file).value("written", std::string("at an unrecorded time"))) + " by <code>" +
       esc(m.spa_cli) + "</code>):</p>\n<pre>" + esc(sweep_command(m, dir)) + "</pre>\n<p>This page:</p>\n<pre>" +
       esc(opt.command_line) + "</pre>\n";
  std::string run_commands;
  for (const auto& r : runs)
    if (!r.command.empty()) run_commands += esc(r.name) + ": " + esc(r.command) + "\n";
  if (!run_commands.empty())
    h += "<details><summary>Each run's training command</summary><pre>" + run_commands + "</pre></details>\n";
  return h;
}

Report build_report(const fs::path& dir, const ReportOptions& opt) {
  const SweepReadback d = read_sweep(dir, opt);
  const std::string summary = summary_sentence(d);
  const auto& m = d.m;
  const auto& e = d.e;
  std::string h;
  h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  h += "<title>Sweep report: " + esc(dir.filename().string()) + "</title>\n";
  h += "<style>" + std::string(kStyle) + "</style>\n</head>\n<body>\n";
  h += "<h1>Sweep report: " + esc(dir.filename().string()) + " (" + esc(join(m.algos, ", ")) + ", env " +
       esc(load_experiment(m.config).env_name()) + ")</h1>\n";
  h += "<p class=\"summary\" id=\"summary\">" + esc(summary) + "</p>\n";

  h += table1_section(d);
  h += seeds_section(d);
  h += budgets_section(d);
  h += curves_section(d);
  // trajectories
  h += "<h2 id=\"trajectories\">Trajectories</h2>\n";
  h += d.best.empty()   ? "<p>No trained run to draw.</p>\n"
       : !e.flocking ? "<p>Not drawn: the trajectory figure draws the flocking env, and this sweep's env is " +
                           esc(load_experiment(m.config).env_name()) + ".</p>\n"
                     : trajectory_section(dir, d.runs, d.best, opt.trajectory_seed);

  h += config_section(d);
  h += commands_section(d, opt);
  h += "</body>\n</html>\n";
  return {h, text_table(d.algos, d.apf, d.names, e), summary};
}

void run_report(const ReportOptions& opt) {
  const fs::path dir = fs::path(opt.sweep).lexically_normal();
  const fs::path out(opt.out.empty() ? (dir / "report").string() : opt.out);
  // everything is read and rendered before anything is written
  const Report report = build_report(dir.filename().empty() ? dir.parent_path() : dir, opt);
  prepare_output_dir(out, {"index.html"}, opt.force);
  write_file_atomic(out / "index.html", report.html);
  std::fputs((report.table + "\n" + report.summary + "\n").c_str(), stdout);
  spdlog::info("wrote {}", (out / "index.html").string());
}

}  // namespace

void setup_report(CLI::App& app, int argc, char** argv) {
  auto opt = std::make_shared<ReportOptions>();
  opt->command_line = program_name() + join_quoted(std::vector<std::string>(argv + 1, argv + argc));
  auto* cmd = app.add_subcommand("report", "one self-contained index.html of a sweep: tables, curves, "
                                           "trajectories, configuration and commands");
  cmd->add_option("sweep", opt->sweep, "the sweep directory (sweep.json, results.json)")->required()->check(path_flag());
  cmd->add_option("--out", opt->out, "output directory for index.html (default: SWEEP/report)")->check(path_flag());
  cmd->add_option("--env", opt->env, "refuse a sweep of another env than this one (" + join(env_names(), " | ") +
                                         "; default: the sweep's own, from its sweep.json)");
  cmd->add_flag("--force", opt->force, "overwrite index.html in --out");
  cmd->add_option("--trajectory-seed", opt->trajectory_seed, "the evaluation episode drawn in the trajectory figure")
      ->capture_default_str();
  cmd->callback([opt]() { run_report(*opt); });
}

}  // namespace spa::cli
