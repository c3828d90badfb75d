#include "spa/core/evaluator.hpp"

#include "spa/core/config_fields.hpp"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <mutex>
#include <sstream>
#include <thread>

namespace spa {

// every field once: its key, unit, help and own check (config_fields.hpp)
template <>
struct FieldList<EvalConfig> {
  template <class C, class Visit>
  static void visit(C& c, Visit&& visit) {
    visit(Field{"episodes", "episodes", "N, episodes per evaluation", {[](double x) { return x >= 1; }, ">= 1"}},
          c.episodes);
    visit(Field{"seed_base", "", "episode k uses seed seed_base + k", kAnyValue}, c.seed_base);
    visit(Field{"threads", "", "worker threads; 0 = all hardware threads",
                {[](double x) { return x >= 0; }, ">= 0 (0 = all hardware threads)"}},
          c.threads);
  }
};

void EvalConfig::validate() const {
  check_fields(*this, "eval");
  // training episodes use seeds with bit 62 set; evaluation seeds stay below it
  require(seed_base + static_cast<std::uint64_t>(episodes) < (1ULL << 62), "eval.seed_base",
          seed_base, "seed_base + episodes < 2^62 (higher seeds are reserved for training)");
}

std::vector<FieldRow> EvalConfig::fields() const { return field_rows(*this, "eval"); }

void to_json(Json& j, const EvalConfig& c) { write_fields(c, j); }

void from_json(const Json& j, EvalConfig& c) { read_fields(j, c, "eval"); }

namespace {

/// An env's block of `cols` columns per agent (none: may be empty) has the shape its spec says.
void check_shape(const AgentArray& a, int n, Eigen::Index cols, const char* what) {
  if (a.cols() == cols && (cols == 0 || a.rows() == n)) return;
  throw std::logic_error("the env's step result has " + std::string(what) + " of shape [" +
                         std::to_string(a.rows()) + ", " + std::to_string(a.cols()) +
                         "], its episode spec says [" + std::to_string(n) + ", " +
                         std::to_string(cols) + "]");
}

}  // namespace

EpisodeRecord run_episode(MultiAgentEnv& env, Policy& policy, std::uint64_t seed) {
  const EpisodeSpec& spec = env.episode_spec();
  const auto n_info = static_cast<Eigen::Index>(spec.info.size());
  EpisodeRecord rec;
  rec.seed = seed;
  AgentArray actions;
  const AgentArray* obs = &env.reset(seed);
  const int n = env.num_agents();
  double return_sum = 0.0;
  std::vector<double> info_sum(spec.info.size(), 0.0);
  // each column is copied out before summing: Eigen sums a contiguous array in SIMD pairs and a
  // strided column strictly in order, and for four or more agents the last bits differ; results
  // have always been the contiguous sum
  Eigen::ArrayXd column(n);
  for (;;) {
    policy.act(*obs, actions);
    const StepResult& r = env.step(actions);
    check_shape(r.info, n, n_info, "info");
    check_shape(r.reward_terms, n, static_cast<Eigen::Index>(spec.reward_terms.size()), "reward_terms");
    return_sum += r.rewards.sum();
    for (Eigen::Index c = 0; c < n_info; ++c) {
      column = r.info.col(c);
      info_sum[static_cast<std::size_t>(c)] += column.sum();
    }
    obs = &r.observations;
    if (r.terminated || r.truncated) {
      rec.outcome = r.outcome;
      rec.length = r.t;
      break;
    }
  }
  rec.ret = return_sum / n;
  rec.info.resize(spec.info.size());
  for (std::size_t c = 0; c < spec.info.size(); ++c)
    rec.info[c] = spec.info[c].reduce == InfoSpec::Reduce::kSumOverAgentSteps
                      ? info_sum[c]
                      : info_sum[c] / (static_cast<double>(n) * rec.length);
  return rec;
}

EvalResult evaluate(const MultiAgentEnv& env, const Policy& policy, const EvalConfig& cfg) {
  cfg.validate();
  env.episode_spec().validate();
  EvalResult result;
  result.episodes.resize(static_cast<std::size_t>(cfg.episodes));
  int threads = cfg.threads > 0 ? cfg.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::max(1, std::min(threads, cfg.episodes));

  // episodes are claimed dynamically but stored by index, so the reduction below sees them in
  // seed order whatever thread ran them
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&]() {
    try {
      auto my_env = env.clone();
      auto my_policy = policy.clone();
      for (int k = next++; k < cfg.episodes; k = next++)
        result.episodes[static_cast<std::size_t>(k)] =
            run_episode(*my_env, *my_policy, cfg.seed_base + static_cast<std::uint64_t>(k));
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      next = cfg.episodes;
    }
  };
  if (threads == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int i = 0; i < threads; ++i) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  if (error) std::rethrow_exception(error);
  result.metrics = summarize(result.episodes, env.episode_spec());
  return result;
}

namespace {

/// Mean and standard error of the mean of x(0) .. x(count-1), summed in index order.
template <class F>
Metric mean_and_stderr(std::size_t count, F&& x) {
  Metric m;
  if (count == 0) return m;
  double sum = 0.0;
  for (std::size_t i = 0; i < count; ++i) sum += x(i);
  m.mean = sum / static_cast<double>(count);
  if (count < 2) return m;
  double sq = 0.0;
  for (std::size_t i = 0; i < count; ++i) sq += (x(i) - m.mean) * (x(i) - m.mean);
  m.stderr_ = std::sqrt(sq / static_cast<double>(count - 1) / static_cast<double>(count));
  return m;
}

}  // namespace

const Metric& EvalMetrics::at(const std::string& name) const {
  for (std::size_t k = 0; k < names.size(); ++k)
    if (names[k] == name) return values[k];
  std::string known;
  for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
  throw std::out_of_range("no metric \"" + name + "\" in this evaluation (it has " + known + ")");
}

EvalMetrics summarize(const std::vector<EpisodeRecord>& eps, const EpisodeSpec& spec) {
  EvalMetrics m;
  m.episodes = static_cast<int>(eps.size());
  const std::size_t n = eps.size();
  for (const auto& e : eps)
    if (e.info.size() != spec.info.size())
      throw std::invalid_argument("summarize: episode " + std::to_string(e.seed) + " has " +
                                  std::to_string(e.info.size()) + " info values, the spec " +
                                  std::to_string(spec.info.size()) + " columns");
  for (const MetricSpec& s : spec.metrics) {
    const auto k = static_cast<std::size_t>(s.index);
    Metric value;
    switch (s.of) {
      case MetricSpec::Of::kOutcomeRate:
        value = mean_and_stderr(n, [&](std::size_t i) { return eps[i].outcome == s.index ? 1.0 : 0.0; });
        break;
      case MetricSpec::Of::kReturn:
        value = mean_and_stderr(n, [&](std::size_t i) { return eps[i].ret; });
        break;
      case MetricSpec::Of::kLength:
        value = mean_and_stderr(n, [&](std::size_t i) { return double(eps[i].length); });
        break;
      case MetricSpec::Of::kInfo:
        value = mean_and_stderr(n, [&](std::size_t i) { return eps[i].info[k]; });
        break;
    }
    m.names.push_back(s.name);
    m.values.push_back(value);
  }
  return m;
}

EvalMetrics pool_over_seeds(const std::vector<EvalMetrics>& per_seed) {
  EvalMetrics pooled;
  if (per_seed.empty()) return pooled;
  pooled.names = per_seed.front().names;
  for (const auto& s : per_seed) {
    if (s.names != pooled.names)
      throw std::invalid_argument("pool_over_seeds: the seeds' evaluations list different metrics");
    pooled.episodes += s.episodes;
  }
  for (std::size_t k = 0; k < pooled.names.size(); ++k)
    pooled.values.push_back(mean_and_stderr(
        per_seed.size(), [&](std::size_t i) { return per_seed[i].values[k].mean; }));
  return pooled;
}

Json to_json(const EvalMetrics& m) {
  Json j;
  j["episodes"] = m.episodes;
  for (std::size_t k = 0; k < m.names.size(); ++k)
    j[m.names[k]] = {{"mean", m.values[k].mean}, {"stderr", m.values[k].stderr_}};
  return j;
}

EvalMetrics metrics_from_json(const Json& j, const std::vector<std::string>& names) {
  EvalMetrics m;
  try {
    m.episodes = j.at("episodes").get<int>();
    for (const auto& name : names) {
      if (!j.contains(name)) throw std::invalid_argument("malformed metrics JSON: no metric \"" + name + "\"");
      const Json& x = j.at(name);
      m.names.push_back(name);
      m.values.push_back({x.at("mean").get<double>(), x.at("stderr").get<double>()});
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("malformed metrics JSON: ") + e.what());
  }
  return m;
}

std::string format_table(const EvalMetrics& m, const std::string& title) {
  std::ostringstream out;
  char line[128];
  out << title << " (" << m.episodes << " episodes)\n";
  std::snprintf(line, sizeof line, "  %-16s %12s %12s\n", "metric", "mean", "std. err.");
  out << line;
  for (std::size_t k = 0; k < m.names.size(); ++k) {
    const Metric& x = m.values[k];
    std::snprintf(line, sizeof line, "  %-16s %12.4f %12.4f\n", m.names[k].c_str(), x.mean,
                  x.stderr_);
    out << line;
  }
  return out.str();
}

std::string episodes_csv(const std::vector<EpisodeRecord>& eps, const EpisodeSpec& spec) {
  std::string out = "seed,outcome,length,return";
  for (const auto& c : spec.info) out += "," + c.name;
  out += "\n";
  char number[32];
  for (const auto& e : eps) {
    out += std::to_string(e.seed) + "," + spec.outcome_name(e.outcome) + "," + std::to_string(e.length);
    // %.17g keeps every bit, so the CSV is byte-identical whenever the numbers are
    std::snprintf(number, sizeof number, ",%.17g", e.ret);
    out += number;
    for (double x : e.info) {
      std::snprintf(number, sizeof number, ",%.17g", x);
      out += number;
    }
    out += "\n";
  }
  return out;
}

}  // namespace spa
