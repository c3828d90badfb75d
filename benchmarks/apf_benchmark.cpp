// APF actions per second on one thread: ApfPolicy::act_one over a pool of synthetic observations
// (SPEC 3 layout, default FlockingConfig), and ApfPolicy::act on [n_agents, obs_dim] arrays as
// the evaluator calls it. The observations put about a quarter of the readings and some of the
// other agents inside the safe distances, so every force branch runs.
//
// usage: apf_benchmark [seconds per measurement, default 1]

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "spa/apf/apf_policy.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv) {
  const double budget_s = argc > 1 ? std::atof(argv[1]) : 1.0;
  const spa::FlockingConfig env;
  const spa::ApfConfig apf_config;
  spa::ApfPolicy policy(apf_config, env);
  const int dim = env.observation_dim();
  const int num_agents = env.num_agents;

  // synthetic observations: fixed seed so that runs compare
  constexpr int kPool = 4096;
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> reading(0.0, 1.0);
  std::vector<double> pool(static_cast<std::size_t>(kPool) * dim);
  for (int s = 0; s < kPool; ++s) {
    double* o = pool.data() + static_cast<std::size_t>(s) * dim;
    o[0] = unit(rng);
    o[1] = unit(rng);
    for (int j = 0; j < num_agents - 1; ++j) {  // others within +-1.8 units
      o[2 + 2 * j] = 0.05 * unit(rng);
      o[3 + 2 * j] = 0.05 * unit(rng);
    }
    for (int k = 0; k < env.num_rays; ++k) o[2 + 2 * (num_agents - 1) + k] = reading(rng);
    o[dim - 2] = 0.7 * unit(rng);
    o[dim - 1] = 0.7 * unit(rng);
  }

  // act_one: one agent action per call
  double checksum = 0.0;
  double action[2];
  long long calls = 0;
  const auto start = Clock::now();
  double elapsed = 0.0;
  do {
    for (int s = 0; s < kPool; ++s) {
      policy.act_one(pool.data() + static_cast<std::size_t>(s) * dim, action);
      checksum += action[0] + action[1];
    }
    calls += kPool;
    elapsed = seconds_since(start);
  } while (elapsed < budget_s);
  const double per_s = calls / elapsed;

  // act: one env step's worth of agents per call, through the Policy interface
  const int batches = kPool / num_agents;
  std::vector<spa::AgentArray> steps(batches, spa::AgentArray(num_agents, dim));
  for (int b = 0; b < batches; ++b)
    for (int i = 0; i < num_agents; ++i)
      for (int k = 0; k < dim; ++k)
        steps[b](i, k) = pool[static_cast<std::size_t>(b * num_agents + i) * dim + k];
  spa::AgentArray actions(num_agents, 2);
  long long agent_actions = 0;
  const auto start_act = Clock::now();
  double elapsed_act = 0.0;
  do {
    for (int b = 0; b < batches; ++b) {
      policy.act(steps[b], actions);
      checksum += actions(0, 0);
    }
    agent_actions += static_cast<long long>(batches) * num_agents;
    elapsed_act = seconds_since(start_act);
  } while (elapsed_act < budget_s);
  const double act_per_s = agent_actions / elapsed_act;

  std::printf("apf_benchmark: n = %d agents, obs dim %d, single thread\n", num_agents, dim);
  std::printf("act_one: %.3e APF actions/s, %.4f us per agent action (%lld calls)\n", per_s,
              1e6 / per_s, calls);
  std::printf("act [%d x %d]: %.3e APF actions/s, %.4f us per agent action\n", num_agents, dim,
              act_per_s, 1e6 / act_per_s);
  std::printf("checksum %.6f\n", checksum);
  return 0;
}
