// Wall time of a full APF evaluation (2 500 episodes by default) on 1 and on all threads, and
// the metrics it produced (the SPEC 5 discrepancy: APF mean return vs the paper's -0.364).
// Usage: eval_benchmark [episodes]

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "spa/apf/apf_policy.hpp"
#include "spa/core/evaluator.hpp"
#include "spa/flocking/flocking_env.hpp"

int main(int argc, char** argv) {
  const int episodes = argc > 1 ? std::atoi(argv[1]) : 2500;
  spa::FlockingConfig env_cfg;
  spa::FlockingEnv env(env_cfg);
  spa::ApfPolicy apf(spa::ApfConfig{}, env_cfg);
  const int hw = static_cast<int>(std::thread::hardware_concurrency());
  std::printf("APF evaluation, %d episodes, %d hardware threads\n", episodes, hw);
  std::printf("%-10s %12s %14s %16s\n", "threads", "wall (s)", "episodes/s", "env steps/s");
  spa::EvalResult last;
  for (int threads : {1, hw}) {
    spa::EvalConfig cfg;
    cfg.episodes = episodes;
    cfg.threads = threads;
    double best = 1e30;
    for (int rep = 0; rep < 3; ++rep) {
      const auto t0 = std::chrono::steady_clock::now();
      last = spa::evaluate(env, apf, cfg);
      best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    const double steps = last.metrics.at("time_steps").mean * episodes;
    std::printf("%-10d %12.3f %14.0f %16.0f\n", threads, best, episodes / best, steps / best);
    if (hw == 1) break;
  }
  std::printf("\n%s", spa::format_table(last.metrics, "APF controller").c_str());
  return 0;
}
