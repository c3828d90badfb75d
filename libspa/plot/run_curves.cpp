#include "spa/plot/run_curves.hpp"

#include <cstdint>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>

#include "spa/core/config_io.hpp"
#include "spa/core/run_dir.hpp"

namespace spa {

namespace fs = std::filesystem;

namespace {

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

// "runs/spa-marl-s1/" and "." both need a real name for the fallback label
std::string dir_name(const fs::path& dir) {
  fs::path p = fs::absolute(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().string();
}

// A sweep member that has not evaluated yet has no eval.csv, or only its header.
bool has_eval_rows(const fs::path& run_dir) {
  const fs::path csv = RunDir(run_dir).eval_csv();
  return fs::is_regular_file(csv) && !read_csv_table(csv).rows.empty();
}

void read_config(const fs::path& run_dir, RunCurve& run) {
  const fs::path path = RunDir(run_dir).config();
  if (!fs::exists(path)) return;
  const Json j = read_json_file(path);
  if (!j.is_object()) throw std::invalid_argument(quoted(path) + " is not a JSON object");
  if (auto l = j.find("learner"); l != j.end() && l->is_object()) {
    if (auto a = l->find("algo"); a != l->end()) {
      if (!a->is_string() || a->get<std::string>().empty())
        throw std::invalid_argument("invalid learner.algo = " + a->dump() + " in " + quoted(path) +
                                    ": expected a non-empty string");
      run.algo = a->get<std::string>();
    }
  }
  if (auto t = j.find("train"); t != j.end() && t->is_object()) {
    if (auto s = t->find("seed"); s != t->end() && s->is_number_integer())
      run.seed = s->get<std::int64_t>();
  }
}

void read_eval_csv(const fs::path& path, const std::vector<std::string>& metrics, RunCurve& run) {
  if (!fs::is_regular_file(path))
    throw std::invalid_argument("run " + quoted(run.dir) + " has no metrics/eval.csv (" + quoted(path) +
                                " does not exist)");
  const CsvTable table = read_csv_table(path);
  if (table.header.empty()) throw std::invalid_argument(quoted(path) + " is empty: expected a header row");
  if (table.rows.empty())
    throw std::invalid_argument(quoted(path) + " has a header but no evaluation rows");

  const std::vector<std::string>& header = table.header;
  std::vector<std::string> wanted{"episode"};  // training episodes seen at that evaluation
  wanted.insert(wanted.end(), metrics.begin(), metrics.end());
  std::vector<std::size_t> column;
  for (const auto& name : wanted) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end())
      throw std::invalid_argument(quoted(path) + " has no column '" + name + "' (header: " +
                                  table.header_text + ")");
    if (std::find(it + 1, header.end(), name) != header.end())
      throw std::invalid_argument(quoted(path) + " has the column '" + name + "' twice");
    column.push_back(static_cast<std::size_t>(it - header.begin()));
  }

  // rows[r][c]: value of wanted[c]; a later row with the same episodes replaces an earlier one
  std::map<double, std::vector<double>> rows;
  for (const auto& [line_no, fields] : table.rows) {
    std::vector<double> values;
    for (std::size_t c = 0; c < wanted.size(); ++c) {
      const std::string where = quoted(path) + " line " + std::to_string(line_no);
      if (column[c] >= fields.size())
        throw std::invalid_argument(where + " has " + std::to_string(fields.size()) +
                                    " fields, no '" + wanted[c] + "'");
      const std::string& f = fields[column[c]];
      char* end = nullptr;
      const double v = std::strtod(f.c_str(), &end);
      if (f.empty() || *end != '\0' || !std::isfinite(v))
        throw std::invalid_argument(where + ": " + wanted[c] + " = '" + f + "' is not a finite number");
      values.push_back(v);
    }
    rows[values.front()] = values;
  }
  for (const auto& name : metrics) run.metrics[name].reserve(rows.size());
  for (const auto& [episodes, values] : rows) {
    run.episodes.push_back(episodes);
    for (std::size_t m = 0; m < metrics.size(); ++m) run.metrics[metrics[m]].push_back(values[m + 1]);
  }
}

}  // namespace

RunCurve read_run(const fs::path& run_dir, const std::vector<std::string>& metrics) {
  if (!fs::is_directory(run_dir))
    throw std::invalid_argument(quoted(run_dir) + " is not a directory");
  RunCurve run;
  run.dir = run_dir;
  run.algo = dir_name(run_dir);
  read_config(run_dir, run);
  read_eval_csv(RunDir(run_dir).eval_csv(), metrics, run);
  return run;
}

bool is_run_dir(const fs::path& dir) {
  return fs::is_directory(dir) &&
         (fs::is_regular_file(RunDir(dir).config()) || fs::is_regular_file(RunDir(dir).eval_csv()));
}

bool is_sweep_dir(const fs::path& dir) { return fs::is_directory(dir / "runs"); }

RunSelection read_runs(const std::vector<fs::path>& paths, const std::vector<std::string>& metrics) {
  if (paths.empty()) throw std::invalid_argument("no run or sweep directory given");
  RunSelection sel;
  std::set<fs::path> seen;
  const auto add = [&](const fs::path& dir, bool sweep_member) {
    if (!seen.insert(fs::weakly_canonical(dir)).second) return;
    if (sweep_member && !has_eval_rows(dir)) {
      sel.not_started.push_back(dir);
      return;
    }
    sel.runs.push_back(read_run(dir, metrics));
  };
  for (const auto& p : paths) {
    if (!fs::exists(p)) throw std::invalid_argument(quoted(p) + " does not exist");
    if (is_run_dir(p)) {
      add(p, false);
    } else if (is_sweep_dir(p)) {
      std::vector<fs::path> members;
      for (const auto& entry : fs::directory_iterator(p / "runs"))
        if (entry.is_directory()) members.push_back(entry.path());
      if (members.empty())
        throw std::invalid_argument("sweep " + quoted(p) + " has no run directories under runs/");
      std::sort(members.begin(), members.end());
      for (const auto& m : members) add(m, true);
    } else {
      throw std::invalid_argument(quoted(p) +
                                  " is neither a run directory (config.json or metrics/eval.csv) "
                                  "nor a sweep directory (runs/)");
    }
  }
  if (sel.runs.empty())
    throw std::invalid_argument("no run has an evaluation yet (" + std::to_string(sel.not_started.size()) +
                                " sweep member(s) without rows in metrics/eval.csv)");
  return sel;
}

std::string spread_description(Spread spread) {
  return spread == Spread::kMinMax ? "min to max over seeds" : "mean \u00b1 standard error over seeds";
}

std::vector<AlgoCurves> group_curves(const std::vector<RunCurve>& runs,
                                     const std::vector<std::string>& metrics, Spread spread) {
  std::vector<std::string> order;
  std::map<std::string, std::vector<const RunCurve*>> groups;
  for (const auto& r : runs) {
    if (groups.find(r.algo) == groups.end()) order.push_back(r.algo);
    groups[r.algo].push_back(&r);
  }

  std::vector<AlgoCurves> out;
  for (const auto& algo : order) {
    const auto& members = groups[algo];
    AlgoCurves c;
    c.algo = algo;
    // episodes are sorted and unique (read_run), so a set intersection is exact
    c.episodes = members.front()->episodes;
    for (const RunCurve* r : members) {
      c.runs.push_back(r->dir);
      std::vector<double> common;
      std::set_intersection(c.episodes.begin(), c.episodes.end(), r->episodes.begin(), r->episodes.end(),
                            std::back_inserter(common));
      c.episodes = std::move(common);
    }
    if (c.episodes.empty()) {
      std::string list;
      for (const RunCurve* r : members) list += (list.empty() ? "" : ", ") + quoted(r->dir);
      throw std::invalid_argument("the runs of " + algo + " share no evaluation point (episodes): " + list);
    }
    for (const RunCurve* r : members)
      c.dropped_points += static_cast<int>(r->episodes.size() - c.episodes.size());

    for (const auto& metric : metrics) {
      MetricBand band;
      std::vector<const std::vector<double>*> columns;
      for (const RunCurve* r : members) {
        const auto it = r->metrics.find(metric);
        if (it == r->metrics.end() || it->second.size() != r->episodes.size())
          throw std::invalid_argument("run " + quoted(r->dir) + " has no metric '" + metric + "'");
        columns.push_back(&it->second);
      }
      for (double e : c.episodes) {
        std::vector<double> v;
        for (std::size_t k = 0; k < members.size(); ++k) {
          const auto& eps = members[k]->episodes;
          const auto i = static_cast<std::size_t>(std::lower_bound(eps.begin(), eps.end(), e) - eps.begin());
          v.push_back((*columns[k])[i]);
        }
        const double n = static_cast<double>(v.size());
        const double mean = std::accumulate(v.begin(), v.end(), 0.0) / n;
        band.mean.push_back(mean);
        if (spread == Spread::kMinMax) {
          band.lower.push_back(*std::min_element(v.begin(), v.end()));
          band.upper.push_back(*std::max_element(v.begin(), v.end()));
        } else {
          double ss = 0.0;
          for (double x : v) ss += (x - mean) * (x - mean);
          const double se = v.size() > 1 ? std::sqrt(ss / (n - 1.0) / n) : 0.0;
          band.lower.push_back(mean - se);
          band.upper.push_back(mean + se);
        }
      }
      c.metrics[metric] = std::move(band);
    }
    out.push_back(std::move(c));
  }
  return out;
}

std::string curves_csv(const std::vector<AlgoCurves>& curves) {
  const auto csv_field = [](const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
    return q + "\"";
  };
  const auto number = [](double v) { return format_number(v, 10); };
  std::string out = "algorithm,episodes,metric,mean,lower,upper\n";
  for (const auto& c : curves)
    for (const auto& [metric, band] : c.metrics)
      for (std::size_t i = 0; i < c.episodes.size(); ++i)
        out += csv_field(c.algo) + ',' + number(c.episodes[i]) + ',' + csv_field(metric) + ',' +
               number(band.mean[i]) + ',' + number(band.lower[i]) + ',' + number(band.upper[i]) + '\n';
  return out;
}

std::string algorithm_colour(const std::string& algo, const std::vector<std::string>& known) {
  // a name outside `known` (a grouped label's base is looked up first) hashes to a palette
  // entry, the same on every figure
  const auto& palette = chart_palette();
  const std::string base = algo.substr(0, algo.find(' '));
  for (std::size_t k = 0; k < known.size(); ++k)
    if (base == known[k]) return palette[k % palette.size()];
  std::uint32_t h = 2166136261u;  // FNV-1a
  for (unsigned char ch : base) h = (h ^ ch) * 16777619u;
  return palette[h % palette.size()];
}

LineChart curve_chart(const std::vector<AlgoCurves>& curves, const std::string& metric,
                      const std::string& title, const std::string& y_label, AxisTransform y_axis,
                      const std::vector<std::string>& known_algos) {
  LineChart chart;
  chart.title = title;
  chart.x_label = "training episodes";
  chart.y_label = y_label;
  chart.y_axis = y_axis;
  for (const auto& c : curves) {
    const auto it = c.metrics.find(metric);
    if (it == c.metrics.end()) continue;
    Series s;
    s.label = c.algo + " (n = " + std::to_string(c.runs.size()) + ")";
    s.colour = algorithm_colour(c.algo, known_algos);  // the same on plot's figures and report's page
    s.x = c.episodes;
    s.y = it->second.mean;
    s.lower = it->second.lower;
    s.upper = it->second.upper;
    chart.series.push_back(std::move(s));
  }
  return chart;
}

}  // namespace spa
