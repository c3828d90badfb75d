// What a sweep's evaluations add up to: each run's final evaluation and eval.csv curve read once,
// then pooled over seeds into aggregate.csv and results.json, and laid out for marl-eval
// (marl_eval.json).

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <cstdlib>
#include <optional>

#include "spa/core/run_dir.hpp"
#include "spa/experiment/flocking_entry.hpp"
#include "spa/learn/learn_config.hpp"
#include "sweep_plan.hpp"

namespace spa::cli {

namespace fs = std::filesystem;

namespace {

// --- what the runs hold --------------------------------------------------------------------

/// RUN/metrics/eval.csv column by column, keyed by header name (the episode column as
/// "episodes", whichever spelling the header uses); null when there is no such file.
Json read_eval_curve(const fs::path& csv) {
  if (!fs::is_regular_file(csv)) return nullptr;
  CsvTable table;
  try {
    table = read_csv_table(csv);
  } catch (const std::invalid_argument&) {
    return nullptr;
  }
  if (table.header.empty()) return nullptr;
  std::vector<std::string> header = table.header;
  for (auto& h : header)
    if (h == "episode") h = "episodes";
  std::vector<Json> columns(header.size(), Json::array());
  for (const auto& row : table.rows)
    for (std::size_t c = 0; c < header.size(); ++c) {
      char* end = nullptr;
      const std::string f = c < row.fields.size() ? row.fields[c] : "";
      const double v = std::strtod(f.c_str(), &end);
      if (f.empty() || *end != '\0' || !std::isfinite(v)) columns[c].push_back(nullptr);
      else columns[c].push_back(v);
    }
  Json curve = Json::object();
  for (std::size_t c = 0; c < header.size(); ++c) curve[header[c]] = std::move(columns[c]);
  return curve;
}

/// What the aggregate and the marl-eval export read of one run: its final evaluation (when its
/// training completed and the evaluation covers the sweep's episodes) and its eval.csv curve.
struct RunResults {
  SweepMember member;
  fs::path dir;
  std::optional<EvalMetrics> eval;
  Json curve;  ///< read_eval_curve; null without eval.csv
};

/// Every member's results, each run's files read once.
std::vector<RunResults> read_run_results(const SweepManifest& m, const fs::path& dir) {
  std::vector<RunResults> out;
  for (const auto& mb : sweep_members(m)) {
    RunResults r{mb, dir / "runs" / mb.name, std::nullopt, nullptr};
    r.eval = training_completed(r.dir) ? read_evaluation(r.dir / "eval", m.eval_episodes) : std::nullopt;
    if (r.eval) r.curve = read_eval_curve(RunDir(r.dir).eval_csv());
    out.push_back(std::move(r));
  }
  return out;
}

// --- aggregate.csv and results.json --------------------------------------------------------

/// aggregate.csv: a header, then a row per algorithm and apf, each metric's mean and standard
/// error (both empty where nothing was evaluated).
class AggregateCsv {
 public:
  explicit AggregateCsv(std::vector<std::string> metric_names) : names_(std::move(metric_names)) {
    text_ = "algo,runs,se_over";
    for (const auto& name : names_) text_ += "," + name + "," + name + "_se";
    text_ += "\n";
  }
  void row(const std::string& algo, std::size_t n, const char* over, const EvalMetrics* e) {
    text_ += algo + "," + std::to_string(n) + "," + over;
    for (const auto& name : names_)
      text_ += e ? "," + format_exact(e->at(name).mean) + "," + format_exact(e->at(name).stderr_) : ",,";
    text_ += "\n";
  }
  const std::string& text() const { return text_; }

 private:
  std::vector<std::string> names_;
  std::string text_;
};

/// One algorithm's entry of results.json, its runs pooled over seeds; each run with a usable
/// evaluation gets its entry in `runs`, each without one its name in `missing`.
Json pool_algorithm(const std::string& algo, const std::vector<RunResults>& results, Json& runs,
                    std::vector<std::string>& missing, AggregateCsv& csv) {
  std::vector<EvalMetrics> per_seed;
  Json names = Json::array(), seeds = Json::array(), absent = Json::array();
  for (const auto& r : results) {
    const SweepMember& mb = r.member;
    if (mb.algo != algo) continue;
    if (!r.eval) {
      missing.push_back(mb.name);
      absent.push_back(mb.name);
      continue;
    }
    per_seed.push_back(*r.eval);
    names.push_back(mb.name);
    seeds.push_back(mb.seed);
    runs[mb.name] = {{"algo", mb.algo},
                     {"seed", mb.seed},
                     {"dir", (fs::path("runs") / mb.name).string()},
                     {"metrics", to_json(*r.eval)},
                     {"curve", r.curve}};
  }
  const EvalMetrics pooled = pool_over_seeds(per_seed);
  csv.row(algo, per_seed.size(), "seeds", per_seed.empty() ? nullptr : &pooled);
  return {{"runs", names},
          {"seeds", seeds},
          {"missing", absent},
          {"stderr_over", "seeds"},
          {"metrics", per_seed.empty() ? Json() : to_json(pooled)}};
}

/// The APF controller's entry of results.json: one deterministic controller, one evaluation, so
/// its spread is over episodes, not seeds.
Json apf_entry(const SweepManifest& m, const fs::path& dir, std::vector<std::string>& missing, AggregateCsv& csv) {
  const std::string ref = reference_policy(m);
  const auto apf = read_evaluation(dir / ref, m.eval_episodes);
  if (!apf) missing.push_back(ref);
  csv.row(ref, apf ? 1 : 0, "episodes", apf ? &*apf : nullptr);
  return {{"runs", Json::array()},
          {"seeds", Json::array()},
          {"missing", apf ? Json::array() : Json::array({ref})},
          {"dir", ref},
          {"stderr_over", "episodes"},
          {"metrics", apf ? to_json(*apf) : Json()}};
}

// --- marl_eval.json ------------------------------------------------------------------------

using Ordered = nlohmann::ordered_json;  // marl-eval reads steps and runs in file order

/// "n<agents>-m<obstacles>" of the env the sweep's runs were trained on: the first run's
/// config.json, else the config the sweep would train now.
std::string marl_eval_task(const SweepManifest& m, const fs::path& dir, const std::vector<SweepMember>& members) {
  for (const auto& mb : members) {
    try {
      const Json doc = read_json_file(RunDir(dir / "runs" / mb.name).config());
      const Json& env = doc.at("env");
      const std::string env_name = env_name_of(doc);
      if (env_name != default_env_name()) return env_name + "-n" + std::to_string(env.at("num_agents").get<int>());
      return "n" + std::to_string(env.at("num_agents").get<int>()) + "-m" +
             std::to_string(env.at("num_obstacles").get<int>());
    } catch (const std::exception&) {
      // no such run yet: try the next
    }
  }
  // no run trained yet, so no run to export either: the name only has to be a name
  try {
    const ExperimentConfig c = member_config(m, members.front(), 1);
    if (c.env_name() != default_env_name()) return c.env_name() + "-n" + std::to_string(c.sections().num_agents());
    const auto& env = flocking(c).env;
    return "n" + std::to_string(env.num_agents) + "-m" + std::to_string(env.num_obstacles);
  } catch (const std::invalid_argument& e) {
    spdlog::warn("marl-eval export: task named 'unknown': no run has a config.json and {}", e.what());
    return "unknown";
  }
}

/// marl-eval's name for each of our metrics; its convention calls the episode return "return".
std::string marl_eval_metric(const std::string& name) { return name == "reward" ? "return" : name; }

/// One run in marl-eval's layout: a step_j per row of its eval.csv, then its absolute_metrics.
Ordered marl_eval_run(const RunResults& r) {
  const EvalMetrics& eval = *r.eval;
  Ordered steps = Ordered::object();
  const Json& curve = r.curve;
  // behaviour cloning evaluates during its fit, after all its env steps: its x axis is the
  // fit's iteration
  LearnerConfig learner;
  learner.algo = r.member.algo;
  const std::string x = is_behaviour_cloning(learner) ? "iteration" : "env_steps";
  if (curve.is_null() || !curve.contains(x)) {
    spdlog::warn("marl-eval export: {} has no periodic evaluations ({}); only its absolute_metrics", r.member.name,
                 RunDir(r.dir).eval_csv().string());
  } else {
    const Json& counts = curve.at(x);
    for (std::size_t j = 0; j < counts.size(); ++j) {
      Ordered step = Ordered::object();
      step["step_count"] = counts[j].is_number() ? static_cast<std::int64_t>(counts[j].get<double>()) : 0;
      for (const auto& name : eval.names) {
        // a value eval.csv does not hold as a number stays null rather than vanishing
        const Json& v = curve.contains(name) ? curve.at(name)[j] : Json();
        step[marl_eval_metric(name)] = Ordered::array({v.is_number() ? Ordered(v.get<double>()) : Ordered()});
      }
      steps["step_" + std::to_string(j)] = std::move(step);
    }
  }
  Ordered absolute = Ordered::object();
  for (std::size_t k = 0; k < eval.names.size(); ++k)
    absolute[marl_eval_metric(eval.names[k])] = Ordered::array({eval.values[k].mean});
  steps["absolute_metrics"] = std::move(absolute);
  return steps;
}

MarlEvalExport marl_eval_from(const SweepManifest& m, const fs::path& dir, const std::vector<RunResults>& results) {
  const auto members = sweep_members(m);
  MarlEvalExport result;
  Ordered algorithms = Ordered::object();
  for (const auto& algo : m.algos) {
    Ordered runs = Ordered::object();
    for (const auto& r : results) {
      if (r.member.algo != algo) continue;
      if (!r.eval) {
        spdlog::warn("marl-eval export: leaving out {}: no usable evaluation in {}", r.member.name, r.dir.string());
        result.skipped.push_back(r.member.name);
        continue;
      }
      runs["run_" + std::to_string(runs.size())] = marl_eval_run(r);
      ++result.runs;
    }
    // marl-eval indexes every algorithm by the first one's runs: an empty one would break it
    if (runs.empty()) spdlog::warn("marl-eval export: leaving out {}: none of its runs is usable", algo);
    else algorithms[algo] = std::move(runs);
  }
  Ordered task = Ordered::object();
  task[marl_eval_task(m, dir, members)] = std::move(algorithms);
  Ordered doc = Ordered::object();
  // the environment's name in marl-eval's layout: spa-flocking, spa-mpe-spread
  doc["spa-" + load_experiment(m.config).env_name()] = std::move(task);
  result.text = doc.dump(2) + "\n";
  return result;
}

}  // namespace

std::vector<std::string> aggregate_sweep(const SweepManifest& m, const fs::path& dir) {
  const auto results_of_runs = read_run_results(m, dir);
  std::vector<std::string> missing;
  // every run trains the sweep's env: its metrics are the table's columns
  AggregateCsv csv(sweep_metric_names(m));
  Json algorithms = Json::object(), runs = Json::object();
  for (const auto& algo : m.algos) algorithms[algo] = pool_algorithm(algo, results_of_runs, runs, missing, csv);
  const std::string ref = reference_policy(m);
  algorithms[ref] = apf_entry(m, dir, missing, csv);

  Json order = m.algos;
  order.push_back(ref);
  const Json results{{"manifest", to_json(m)},   {"eval_episodes", m.eval_episodes}, {"algos", order},
                     {"algorithms", algorithms}, {"runs", runs},                     {"missing", missing}};
  write_file_atomic(dir / "aggregate.csv", csv.text());
  write_file_atomic(dir / "results.json", results.dump(2) + "\n");
  write_file_atomic(dir / "marl_eval.json", marl_eval_from(m, dir, results_of_runs).text);
  return missing;
}

MarlEvalExport marl_eval_export(const SweepManifest& m, const fs::path& dir) {
  return marl_eval_from(m, dir, read_run_results(m, dir));
}

std::string aggregate_table(const fs::path& dir) {
  std::ifstream in(dir / "aggregate.csv");
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::size_t start = 0;
    for (std::size_t end; (end = line.find(',', start)) != std::string::npos; start = end + 1)
      cells.push_back(line.substr(start, end - start));
    cells.push_back(line.substr(start));
    rows.push_back(std::move(cells));
  }
  if (rows.size() < 2 || rows.front().size() < 5) return "";
  // columns: algo, runs, se_over, then each metric and its _se
  const auto& head = rows.front();
  // the first column as wide as its longest name (a registered env's reference policy may be long)
  std::size_t w = 18;
  for (const auto& row : rows) w = std::max(w, row.front().size());
  std::string t = fmt::format("{:<{}} {:>5}", "method", w, "runs");
  for (std::size_t c = 3; c + 1 < head.size(); c += 2) t += fmt::format(" {:>20}", head[c]);
  t += "\n";
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const auto& row = rows[r];
    if (row.size() != head.size()) continue;
    t += fmt::format("{:<{}} {:>5}", row[0], w, row[1]);
    for (std::size_t c = 3; c + 1 < row.size(); c += 2) {
      const double mean = std::strtod(row[c].c_str(), nullptr), se = std::strtod(row[c + 1].c_str(), nullptr);
      t += row[c].empty() ? fmt::format(" {:>20}", "-") : fmt::format(" {:>20}", fmt::format("{:.3f} ({:.3f})", mean, se));
    }
    t += "\n";
  }
  return t + "mean (standard error: over seeds for a learner, over episodes for " + rows.back()[0] + ")\n";
}

}  // namespace spa::cli
