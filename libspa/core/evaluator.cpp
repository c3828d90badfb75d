#include "core/evaluator.hpp"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <mutex>
#include <sstream>
#include <thread>

namespace spa {

void EvalConfig::validate() const {
  require(episodes >= 1, "eval.episodes", episodes, ">= 1");
  require(threads >= 0, "eval.threads", threads, ">= 0 (0 = all hardware threads)");
  // training episodes use seeds with bit 62 set; evaluation seeds stay below it
  require(seed_base + static_cast<std::uint64_t>(episodes) < (1ULL << 62), "eval.seed_base",
          seed_base, "seed_base + episodes < 2^62 (higher seeds are reserved for training)");
}

void to_json(Json& j, const EvalConfig& c) {
  j = Json{{"episodes", c.episodes}, {"seed_base", c.seed_base}, {"threads", c.threads}};
}

void from_json(const Json& j, EvalConfig& c) {
  ConfigReader r(j, "eval");
  r.field("episodes", c.episodes).field("seed_base", c.seed_base).field("threads", c.threads);
  r.finish();
}

EpisodeRecord run_episode(MultiAgentEnv& env, Policy& policy, std::uint64_t seed) {
  EpisodeRecord rec;
  rec.seed = seed;
  AgentArray actions;
  const AgentArray* obs = &env.reset(seed);
  const int n = env.num_agents();
  double return_sum = 0.0, flock_sum = 0.0, force_sum = 0.0;
  for (;;) {
    policy.act(*obs, actions);
    const StepResult& r = env.step(actions);
    return_sum += r.rewards.sum();
    flock_sum += r.flock_distance.sum();
    force_sum += r.force.sum();
    obs = &r.observations;
    if (r.terminated || r.truncated) {
      rec.outcome = r.outcome;
      rec.length = r.t;
      break;
    }
  }
  rec.ret = return_sum / n;
  rec.flock_distance = flock_sum / (static_cast<double>(n) * rec.length);
  rec.force = force_sum;
  return rec;
}

EvalResult evaluate(const MultiAgentEnv& env, const Policy& policy, const EvalConfig& cfg) {
  cfg.validate();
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
  result.metrics = summarize(result.episodes);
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

Metric* metric_ptr(EvalMetrics& m, std::size_t index) {
  Metric* all[] = {&m.success_rate, &m.collision_rate, &m.crossing_rate, &m.reward,
                   &m.flock_distance, &m.time_steps, &m.force};
  return all[index];
}

}  // namespace

EvalMetrics summarize(const std::vector<EpisodeRecord>& eps) {
  EvalMetrics m;
  m.episodes = static_cast<int>(eps.size());
  const std::size_t n = eps.size();
  auto rate = [&](Outcome o) {
    return mean_and_stderr(n, [&](std::size_t i) { return eps[i].outcome == o ? 1.0 : 0.0; });
  };
  m.success_rate = rate(Outcome::kSuccess);
  m.collision_rate = rate(Outcome::kCollision);
  m.crossing_rate = rate(Outcome::kCrossing);
  m.reward = mean_and_stderr(n, [&](std::size_t i) { return eps[i].ret; });
  m.flock_distance = mean_and_stderr(n, [&](std::size_t i) { return eps[i].flock_distance; });
  m.time_steps = mean_and_stderr(n, [&](std::size_t i) { return double(eps[i].length); });
  m.force = mean_and_stderr(n, [&](std::size_t i) { return eps[i].force; });
  return m;
}

EvalMetrics pool_over_seeds(const std::vector<EvalMetrics>& per_seed) {
  EvalMetrics pooled;
  for (const auto& s : per_seed) pooled.episodes += s.episodes;
  for (std::size_t k = 0; k < metric_names().size(); ++k)
    *metric_ptr(pooled, k) = mean_and_stderr(
        per_seed.size(), [&](std::size_t i) { return metric_at(per_seed[i], k).mean; });
  return pooled;
}

const std::vector<std::string>& metric_names() {
  static const std::vector<std::string> names = {"success_rate",   "collision_rate", "crossing_rate",
                                                 "reward",         "flock_distance", "time_steps",
                                                 "force"};
  return names;
}

const Metric& metric_at(const EvalMetrics& m, std::size_t index) {
  return *metric_ptr(const_cast<EvalMetrics&>(m), index);
}

Json to_json(const EvalMetrics& m) {
  Json j;
  j["episodes"] = m.episodes;
  for (std::size_t k = 0; k < metric_names().size(); ++k) {
    const Metric& x = metric_at(m, k);
    j[metric_names()[k]] = {{"mean", x.mean}, {"stderr", x.stderr_}};
  }
  return j;
}

EvalMetrics metrics_from_json(const Json& j) {
  EvalMetrics m;
  try {
    m.episodes = j.at("episodes").get<int>();
    for (std::size_t k = 0; k < metric_names().size(); ++k) {
      const Json& x = j.at(metric_names()[k]);
      *metric_ptr(m, k) = {x.at("mean").get<double>(), x.at("stderr").get<double>()};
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
  for (std::size_t k = 0; k < metric_names().size(); ++k) {
    const Metric& x = metric_at(m, k);
    std::snprintf(line, sizeof line, "  %-16s %12.4f %12.4f\n", metric_names()[k].c_str(), x.mean,
                  x.stderr_);
    out << line;
  }
  return out.str();
}

std::string episodes_csv(const std::vector<EpisodeRecord>& eps) {
  std::ostringstream out;
  out << "seed,outcome,length,return,flock_distance,force\n";
  char line[160];
  for (const auto& e : eps) {
    // %.17g keeps every bit, so the CSV is byte-identical whenever the numbers are
    std::snprintf(line, sizeof line, "%llu,%s,%d,%.17g,%.17g,%.17g\n",
                  static_cast<unsigned long long>(e.seed), outcome_name(e.outcome), e.length, e.ret,
                  e.flock_distance, e.force);
    out << line;
  }
  return out.str();
}

}  // namespace spa
