#include "spa/experiment/best_checkpoint.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "spa/core/config_io.hpp"
#include "spa/core/run_dir.hpp"
#include "spa/experiment/env_registry.hpp"
#include "spa/experiment/experiment.hpp"

namespace spa {

namespace fs = std::filesystem;

BestCheckpoint best_checkpoint(const fs::path& run) {
  const RunDir dir(run);
  const std::string refused = "invalid --checkpoint = best: ";
  if (!fs::exists(dir.eval_csv()))
    throw std::invalid_argument(refused + "the run has no periodic evaluations (" + dir.eval_csv().string() +
                                " is missing)");
  const CsvTable table = read_csv_table(dir.eval_csv());
  if (table.rows.empty())
    throw std::invalid_argument(refused + "the run has no periodic evaluations (" + dir.eval_csv().string() +
                                " has no rows: train.eval_every = 0?)");
  // the run's env's metric names: its entry's spec, no env built
  const EpisodeSpec& spec = run_config_from_file(dir.config()).entry().episode_spec();
  BestCheckpoint best;
  best.success_metric = success_metric_name(spec);
  best.return_metric = return_metric_name(spec);
  const auto column = [&](const std::string& name) {
    const auto it = std::find(table.header.begin(), table.header.end(), name);
    if (it == table.header.end())
      throw std::invalid_argument(refused + dir.eval_csv().string() + " has no column " + name);
    return static_cast<std::size_t>(it - table.header.begin());
  };
  const std::size_t success = column(best.success_metric), ret = column(best.return_metric);
  const std::size_t episode = column("episode"), iteration = column("iteration");
  // a completed run's last row evaluated its final parameters, which latest.ckpt holds
  std::string final_episode, final_iteration;
  if (fs::exists(dir.results())) {
    const Json r = read_json_file(dir.results());
    if (r.value("status", std::string()) == "completed") {
      final_episode = std::to_string(r.value("episodes", std::int64_t{-1}));
      final_iteration = std::to_string(r.value("bc_iterations", std::int64_t{-1}));
    }
  }
  bool found = false;
  for (const auto& row : table.rows) {
    if (row.fields.size() != table.header.size()) continue;
    const std::string& ep = row.fields[episode];
    const std::string& it = row.fields[iteration];
    // the snapshot of the parameters this row evaluated: BC's count iterations
    char name[48];
    if (it != "0") std::snprintf(name, sizeof name, "iteration_%09lld.ckpt", std::stoll(it));
    else std::snprintf(name, sizeof name, "episode_%09lld.ckpt", std::stoll(ep));
    fs::path file = dir.checkpoint(name);
    if (!fs::exists(file) && ep == final_episode && it == final_iteration) file = dir.latest_checkpoint();
    if (!fs::exists(file)) continue;
    const double s = std::stod(row.fields[success]), r = std::stod(row.fields[ret]);
    ++best.compared;
    if (!found || s > best.success || (s == best.success && r >= best.ret)) {
      best.file = file;
      best.success = s;
      best.ret = r;
      found = true;
    }
  }
  if (!found)
    throw std::invalid_argument(refused + "no checkpoint of " + run.string() +
                                " holds the parameters of a periodic evaluation (train.save_every a multiple of "
                                "train.eval_every gives some)");
  return best;
}

}  // namespace spa
