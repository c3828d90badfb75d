#pragma once
// The evaluator of SPEC section 8: runs a Policy deterministically over N seeded episodes, in
// parallel, and reduces them to the paper's seven metrics. Episodes are reduced in seed order,
// so results are identical for any thread count.

#include <cstdint>
#include <string>
#include <vector>

#include "core/config_io.hpp"
#include "core/multi_agent_env.hpp"
#include "core/policy.hpp"

namespace spa {

struct EvalConfig {
  int episodes = 2500;                        ///< N, episodes per evaluation
  std::uint64_t seed_base = 1'000'000'000ULL;  ///< episode k uses seed seed_base + k
  int threads = 0;                            ///< worker threads; 0 = all hardware threads

  void validate() const;
};

/// JSON round trip; from_json rejects unknown keys (section name "eval").
void to_json(Json& j, const EvalConfig& c);
void from_json(const Json& j, EvalConfig& c);

/// One episode's record (one CSV row).
struct EpisodeRecord {
  std::uint64_t seed = 0;
  Outcome outcome = Outcome::kRunning;
  int length = 0;              ///< steps
  double ret = 0.0;            ///< mean over agents of the undiscounted return
  double flock_distance = 0.0; ///< mean over steps and agents of d_f, units
  double force = 0.0;          ///< sum over agents and steps of F, units/step^2
};

struct Metric {
  double mean = 0.0;
  double stderr_ = 0.0;  ///< standard error of the mean (sample std / sqrt(count))
};

/// The paper's seven metrics.
struct EvalMetrics {
  int episodes = 0;
  Metric success_rate, collision_rate, crossing_rate, reward, flock_distance, time_steps, force;
};

struct EvalResult {
  std::vector<EpisodeRecord> episodes;  ///< in seed order
  EvalMetrics metrics;
};

/// Plays one episode with deterministic actions.
EpisodeRecord run_episode(MultiAgentEnv& env, Policy& policy, std::uint64_t seed);

/// Evaluates copies of `policy` on copies of `env` over cfg.episodes seeds.
EvalResult evaluate(const MultiAgentEnv& env, const Policy& policy, const EvalConfig& cfg);

/// Reduces episode records to the seven metrics.
EvalMetrics summarize(const std::vector<EpisodeRecord>& episodes);

/// Pools per-seed metrics: mean over seeds, standard error over seeds.
EvalMetrics pool_over_seeds(const std::vector<EvalMetrics>& per_seed);

/// Metric names in table order ("success_rate", ...), and access by index.
const std::vector<std::string>& metric_names();
const Metric& metric_at(const EvalMetrics& m, std::size_t index);

Json to_json(const EvalMetrics& m);
EvalMetrics metrics_from_json(const Json& j);
/// A fixed-width text table, one metric a row: name, mean, standard error.
std::string format_table(const EvalMetrics& m, const std::string& title);
/// CSV with a header: seed,outcome,length,return,flock_distance,force.
std::string episodes_csv(const std::vector<EpisodeRecord>& episodes);

}  // namespace spa
