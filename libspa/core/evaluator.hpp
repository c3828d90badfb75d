#pragma once
// The evaluator of SPEC section 8: runs a Policy deterministically over N seeded episodes, in
// parallel, and reduces them to the metrics the env's EpisodeSpec lists. Episodes are reduced in
// seed order, so results are identical for any thread count.

#include <cstdint>
#include <string>
#include <vector>

#include "spa/core/config_fields.hpp"
#include "spa/core/config_io.hpp"
#include "spa/core/multi_agent_env.hpp"
#include "spa/core/policy.hpp"

namespace spa {

struct EvalConfig {
  int episodes = 2500;                        ///< N, episodes per evaluation
  std::uint64_t seed_base = 1'000'000'000ULL;  ///< episode k uses seed seed_base + k
  int threads = 0;                            ///< worker threads; 0 = all hardware threads

  void validate() const;
  /// The reference table's rows of section "eval" (declared in evaluator.cpp).
  std::vector<FieldRow> fields() const;
};

/// JSON round trip; from_json rejects unknown keys (section name "eval").
void to_json(Json& j, const EvalConfig& c);
void from_json(const Json& j, EvalConfig& c);

/// One episode's record (one CSV row).
struct EpisodeRecord {
  std::uint64_t seed = 0;
  int outcome = 0;             ///< the env's outcome code
  int length = 0;              ///< steps
  double ret = 0.0;            ///< mean over agents of the undiscounted return
  std::vector<double> info;    ///< per info column of the spec, reduced as it says
};

struct Metric {
  double mean = 0.0;
  double stderr_ = 0.0;  ///< standard error of the mean (sample std / sqrt(count))
};

/// An evaluation table: values[k] is the metric called names[k], in the env's order.
struct EvalMetrics {
  int episodes = 0;
  std::vector<std::string> names;
  std::vector<Metric> values;

  /// The metric called `name`; std::out_of_range naming it and the table's names otherwise.
  const Metric& at(const std::string& name) const;
};

struct EvalResult {
  std::vector<EpisodeRecord> episodes;  ///< in seed order
  EvalMetrics metrics;
};

/// Plays one episode with deterministic actions.
EpisodeRecord run_episode(MultiAgentEnv& env, Policy& policy, std::uint64_t seed);

/// Evaluates copies of `policy` on copies of `env` over cfg.episodes seeds.
EvalResult evaluate(const MultiAgentEnv& env, const Policy& policy, const EvalConfig& cfg);

/// Reduces episode records to the spec's metrics.
EvalMetrics summarize(const std::vector<EpisodeRecord>& episodes, const EpisodeSpec& spec);

/// Pools per-seed metrics: mean over seeds, standard error over seeds. Every table must have
/// the same names (std::invalid_argument otherwise).
EvalMetrics pool_over_seeds(const std::vector<EvalMetrics>& per_seed);

Json to_json(const EvalMetrics& m);
/// Reads the metrics called `names` (in that order) from to_json's form; std::invalid_argument
/// naming what is missing or malformed.
EvalMetrics metrics_from_json(const Json& j, const std::vector<std::string>& names);
/// A fixed-width text table, one metric a row: name, mean, standard error.
std::string format_table(const EvalMetrics& m, const std::string& title);
/// CSV with a header: seed,outcome,length,return, then the spec's info columns.
std::string episodes_csv(const std::vector<EpisodeRecord>& episodes, const EpisodeSpec& spec);

}  // namespace spa
