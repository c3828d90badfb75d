// How the cost grows with the number of agents n (issue 13, docs/scaling.md): for n = 3, 6, 9, 12
// on one thread, the flocking env's step and reset (all n agents, random actions), the APF
// controller's action for all n agents, and one update of all n agents for MADDPG, SPA-MARL,
// MATD3 and SPA-MATD3 (default networks, batch 32; the critic's input n (obs + act) grows with
// n, and so does the number of critics), and of the set network (learner.network = set over
// env.neighbours = 4: one shared actor and critic whose inputs do not grow with n). Each figure
// is a median; the last lines fit cost = c n^k by least squares on log cost against log n and
// print k.
//
//   scaling_benchmark [--updates 400] [--steps 200000]

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "spa/apf/apf_policy.hpp"
#include "spa/flocking/flocking_env.hpp"
#include "spa/learn/learner.hpp"
#include "swarm_support.hpp"
#include "timing.hpp"

namespace {

using spa::bench::Clock;
using spa::bench::median;
using spa::bench::median_us;
using spa::bench::fill_played;
using spa::bench::fitted_exponent;

void fill_random(spa::ReplayBuffer& b, int n, int obs, int act, std::int64_t count, spa::Rng& rng) {
  spa::AgentArray o(n, obs), o2(n, obs), a(n, act), mu(n, act), mu2(n, act);
  Eigen::ArrayXd r(n);
  auto randomise = [&rng](spa::AgentArray& m) {
    for (Eigen::Index k = 0; k < m.size(); ++k) m.data()[k] = rng.uniform(-1, 1);
  };
  for (std::int64_t t = 0; t < count; ++t) {
    for (auto* m : {&o, &o2, &a, &mu, &mu2}) randomise(*m);
    for (int i = 0; i < n; ++i) r[i] = rng.uniform(-1, 1);
    b.add(o, a, r, o2, mu, mu2, rng.uniform() < 0.05, false);
  }
}

}  // namespace

int main(int argc, char** argv) {
  int updates = 400;
  long steps = 200000;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--updates" && k + 1 < argc) updates = std::stoi(argv[++k]);
    else if (a == "--steps" && k + 1 < argc) steps = std::stol(argv[++k]);
  }
  torch::set_num_threads(1);
  const std::vector<int> ns = {3, 6, 9, 12};
  const std::vector<std::string> algos = {"maddpg", "spa-marl", "matd3", "spa-matd3"};
  std::map<std::string, std::vector<double>> cost;  // column -> one figure per n

  std::printf("cost against the number of agents n, one thread; median figures\n\n");
  std::printf("%3s %5s %10s %10s %10s", "n", "obs", "step us", "reset us", "apf us");
  for (const auto& a : algos) std::printf(" %12s", (a + " us").c_str());
  std::printf(" %14s %14s", "maddpg set us", "spa-marl set");
  std::printf("\n");
  for (const int n : ns) {
    spa::FlockingConfig ec;
    ec.num_agents = n;
    spa::FlockingEnv env(ec);
    spa::ApfPolicy apf(spa::ApfConfig{}, ec);
    const int obs = env.observation_spec().dim(), act = env.action_spec().dim();

    const spa::bench::StepResetCost sr = spa::bench::step_and_reset_us(env, 1024, steps, 5, 2000);
    const spa::AgentArray observations = env.reset(0);
    spa::AgentArray actions;
    const double apf_us = median_us(20000, [&] { apf.act(observations, actions); });
    cost["step"].push_back(sr.step_us);
    cost["reset"].push_back(sr.reset_us);
    cost["apf"].push_back(apf_us);
    std::printf("%3d %5d %10.3f %10.3f %10.3f", n, obs, sr.step_us, sr.reset_us, apf_us);

    spa::ReplayBuffer buffer(5000, n, obs, act);
    spa::Rng fill(11);
    fill_random(buffer, n, obs, act, 5000, fill);
    for (const auto& algo : algos) {
      spa::LearnerConfig cfg;
      spa::apply_algo_preset(algo, cfg);
      spa::Rng init(2), sample(3);
      spa::Learner learner(cfg, n, obs, act, init);
      const double us = median_us(updates, [&] { learner.update(buffer, sample); });
      cost[algo].push_back(us);
      std::printf(" %12.1f", us);
    }
    // the set network: each agent's 4 nearest others, one shared actor and critic
    spa::FlockingConfig sc = ec;
    sc.neighbours = 4;
    spa::FlockingEnv set_env(sc);
    const int set_obs = set_env.observation_spec().dim();
    spa::ReplayBuffer set_buffer(5000, n, set_obs, act, 4);
    spa::Rng play(13);
    fill_played(set_buffer, set_env, 5000, play);
    for (const char* algo : {"maddpg", "spa-marl"}) {
      spa::LearnerConfig cfg;
      spa::apply_algo_preset(algo, cfg);
      cfg.network = spa::NetworkKind::kSet;
      spa::Rng init(2), sample(3);
      spa::Learner learner(cfg, n, set_obs, act, init, set_env.observation_spec().set_slice());
      const double us = median_us(updates, [&] { learner.update(set_buffer, sample); });
      cost[std::string(algo) + " set"].push_back(us);
      std::printf(" %14.1f", us);
    }
    std::printf("\n");
    std::fflush(stdout);
  }

  const std::vector<double> x(ns.begin(), ns.end());
  std::printf("\nfitted exponent k of cost = c n^k over n = 3..12:\n");
  for (const char* col : {"step", "reset", "apf", "maddpg", "spa-marl", "matd3", "spa-matd3",
                          "maddpg set", "spa-marl set"})
    std::printf("  %-10s k = %.2f   (n = 12 / n = 3: %.1fx)\n", col, fitted_exponent(x, cost[col]),
                cost[col].back() / cost[col].front());
  std::printf("\nper agent at n = 12 vs n = 3, updates: maddpg %.1fx, matd3 %.1fx "
              "(each critic's input grows with n)\n",
              cost["maddpg"].back() / 12 / (cost["maddpg"].front() / 3),
              cost["matd3"].back() / 12 / (cost["matd3"].front() / 3));
  std::printf("per agent at n = 12 vs n = 3, the set network: maddpg %.2fx, spa-marl %.2fx "
              "(target 1.5x or less)\n",
              cost["maddpg set"].back() / 12 / (cost["maddpg set"].front() / 3),
              cost["spa-marl set"].back() / 12 / (cost["spa-marl set"].front() / 3));
  return 0;
}
