#pragma once
// Convergence curves from training runs (SPEC section 8: every eval_every episodes a run appends
// the metrics on a fixed evaluation set to RUN/metrics/eval.csv). Runs are grouped by algorithm
// and pooled over seeds: a mean line and a spread band per algorithm, as in the paper's Fig. 6.

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "spa/plot/svg_chart.hpp"

namespace spa {

/// The evaluation curve of one training run.
struct RunCurve {
  std::filesystem::path dir;
  std::string algo;                                    ///< config.json learner.algo, else dir name
  std::optional<std::int64_t> seed;                    ///< config.json train.seed, if present
  std::vector<double> episodes;                        ///< [n] training episodes seen, ascending
  std::map<std::string, std::vector<double>> metrics;  ///< metric column -> [n] values
};

/// Reads RUN/config.json (optional) and RUN/metrics/eval.csv. Columns are found by header name;
/// `episodes` and every name in `metrics` are required, other columns are ignored. Rows are
/// sorted by episodes; of two rows with the same episodes the later wins (a resumed run
/// re-evaluates its last point). Throws std::invalid_argument naming the path and the problem:
/// no eval.csv, no data rows, a missing column, a short row, a value that is not a finite number.
RunCurve read_run(const std::filesystem::path& run_dir,
                  const std::vector<std::string>& metrics = {"success_rate", "reward"});

/// A run directory has config.json or metrics/eval.csv; a sweep directory has runs/.
bool is_run_dir(const std::filesystem::path& dir);
bool is_sweep_dir(const std::filesystem::path& dir);

/// What read_runs() found.
struct RunSelection {
  std::vector<RunCurve> runs;                    ///< in argument order; a sweep's by directory name
  std::vector<std::filesystem::path> not_started;  ///< sweep members with no evaluation row yet
};

/// Reads every run named by `paths`, each a run directory or a sweep directory (its runs/*/).
/// A run named twice (directly and through its sweep) is read once. Explicitly named runs must be
/// complete; a sweep member without metrics/eval.csv or without data rows has not evaluated yet
/// and is listed in not_started instead (any other problem in it is an error). Throws
/// std::invalid_argument for a path that is neither kind, or when no run at all is found.
RunSelection read_runs(const std::vector<std::filesystem::path>& paths,
                       const std::vector<std::string>& metrics = {"success_rate", "reward"});

/// How the band around the mean is drawn.
enum class Spread {
  kMinMax,         ///< from the lowest to the highest run at each point
  kStandardError,  ///< mean ± the standard error over runs (sample std / sqrt(n)); 0 for n = 1
};

/// "min to max over seeds" or "mean ± standard error over seeds", for subtitles and docs.
std::string spread_description(Spread spread);

/// One metric of one algorithm: the mean over runs and the band, at each evaluation point.
struct MetricBand {
  std::vector<double> mean;   ///< [n points]
  std::vector<double> lower;  ///< [n points]
  std::vector<double> upper;  ///< [n points]
};

/// One algorithm's runs pooled.
struct AlgoCurves {
  std::string algo;
  std::vector<std::filesystem::path> runs;   ///< the run directories pooled
  std::vector<double> episodes;              ///< [n points], those common to every run
  std::map<std::string, MetricBand> metrics;
  int dropped_points = 0;  ///< rows summed over runs that not every run has (a run cut short)
};

/// Groups runs by algorithm (in order of first appearance) and pools each group over its runs at
/// the evaluation points every run of the group has: a curve never mixes a different number of
/// seeds at different points, and it ends where the shortest run ends. Throws
/// std::invalid_argument when the runs of a group share no evaluation point, or a run lacks one of
/// `metrics`.
std::vector<AlgoCurves> group_curves(const std::vector<RunCurve>& runs,
                                     const std::vector<std::string>& metrics,
                                     Spread spread = Spread::kMinMax);

/// "algorithm,episodes,metric,mean,lower,upper": one row per algorithm, point and metric.
std::string curves_csv(const std::vector<AlgoCurves>& curves);

/// The colour of an algorithm on every figure (plot's and report's alike): the palette's k-th for
/// the k-th of `known` (the caller's list of algorithms: spa-cli passes `train --algo`'s), a
/// stable hash of the name for another; a grouped label "spa-marl [...]" takes its algorithm's.
std::string algorithm_colour(const std::string& algo, const std::vector<std::string>& known);

/// A chart of one metric against training episodes: a series per algorithm, labelled
/// "<algo> (n = <runs>)", with its band.
/// Each series' colour is algorithm_colour(algo, known_algos).
LineChart curve_chart(const std::vector<AlgoCurves>& curves, const std::string& metric,
                      const std::string& title, const std::string& y_label, AxisTransform y_axis,
                      const std::vector<std::string>& known_algos = {});

}  // namespace spa
