// The cost of a swarm (issue 35, docs/scaling.md "The cost of a swarm"): for n = 12, 48, 96 and
// 192 agents under the swarm setting (env.neighbours = 4, the cell-grid pair search), on one
// thread: the env's step and reset, a whole evaluation (2 500 episodes by default) of a policy
// that flies the whole episode, and one update of the set network (learner.network = set: one
// shared actor and critic) for MADDPG and SPA-MARL, per agent. The policy is a trained run's
// shared actor with --run (an n = 6 set-network run flies any n), else the APF controller
// reading the same 4 nearest. The last lines fit cost = c n^k on log cost against log n.
//
//   swarm_benchmark [--run RUN_DIR] [--eval-episodes 2500] [--steps 20000] [--updates 200]
//                   [--ns 12,48,96,192]
// Goal: an evaluation of 2 500 episodes at n = 192 in under 5 minutes on one core.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "spa/apf/apf_policy.hpp"
#include "spa/core/evaluator.hpp"
#include "spa/flocking/flocking_env.hpp"
#include "spa/learn/learner.hpp"
#include "spa/learn/replay_buffer.hpp"
#include "spa/learn/trained_policy.hpp"
#include "spa/nn/cpu_isa.hpp"
#include "swarm_support.hpp"
#include "timing.hpp"

namespace {

// the most agents the set network trains with: its replay buffer keeps neighbour ids in a byte
constexpr int kMaxSetAgents = spa::ReplayBuffer::kMaxAgentsWithNeighbours;

using spa::bench::Clock;
using spa::bench::median_us;
using spa::bench::fill_played;
using spa::bench::fitted_exponent;

}  // namespace

int main(int argc, char** argv) {
  std::string run;
  int eval_episodes = 2500, updates = 200;
  long steps = 20000;
  std::vector<int> ns = {12, 48, 96, 192};
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--run" && k + 1 < argc) run = argv[++k];
    else if (a == "--eval-episodes" && k + 1 < argc) eval_episodes = std::stoi(argv[++k]);
    else if (a == "--steps" && k + 1 < argc) steps = std::stol(argv[++k]);
    else if (a == "--updates" && k + 1 < argc) updates = std::stoi(argv[++k]);
    else if (a == "--ns" && k + 1 < argc) {
      ns.clear();
      std::stringstream list(argv[++k]);
      for (std::string item; std::getline(list, item, ',');) ns.push_back(std::stoi(item));
    } else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  std::unique_ptr<spa::Policy> actor;
  if (!run.empty()) actor = spa::load_trained_policy(run);
  std::printf("the cost of a swarm: env.neighbours = 4, pair_search = cell_grid, one thread, kernels %s; "
              "policy: %s; %d evaluation episodes\n\n",
              spa::cpu_isa_summary().c_str(),
              run.empty() ? "APF reading the 4 nearest" : ("the shared actor of " + run).c_str(), eval_episodes);
  std::printf("%4s %9s %9s %12s %11s %11s %9s %11s %14s %14s\n", "n", "step us", "reset us", "step/agent us",
              "eval s", "episode ms", "steps/ep", "success", "maddpg set us", "spa-marl set us");
  std::map<std::string, std::vector<double>> cost;
  std::vector<double> update_ns;  // the n with a set-network update figure
  for (const int n : ns) {
    spa::FlockingConfig ec;
    ec.num_agents = n;
    ec.neighbours = 4;
    ec.pair_search = spa::PairSearch::kCellGrid;
    spa::FlockingEnv env(ec);
    const int obs = env.observation_spec().dim(), act = env.action_spec().dim();

    const spa::bench::StepResetCost sr = spa::bench::step_and_reset_us(env, 256, steps, 3, 200);

    // a whole evaluation, as spa-cli evaluate runs it, on one thread
    std::unique_ptr<spa::Policy> policy =
        actor ? actor->clone() : std::unique_ptr<spa::Policy>(std::make_unique<spa::ApfPolicy>(spa::ApfConfig{}, ec));
    spa::EvalConfig eval;
    eval.episodes = eval_episodes;
    eval.threads = 1;
    const auto e0 = Clock::now();
    const spa::EvalResult result = spa::evaluate(env, *policy, eval);
    const double eval_s = std::chrono::duration<double>(Clock::now() - e0).count();
    double env_steps = 0;
    for (const auto& ep : result.episodes) env_steps += ep.length;
    const double success = result.metrics.at("success_rate").mean;

    // one update of the set network, batch 32, for all n agents; the replay buffer keeps the
    // neighbour ids as int8, so the set network trains up to kMaxSetAgents agents (it flies any n)
    double set_us[2] = {0, 0};
    if (n <= kMaxSetAgents) {
      spa::ReplayBuffer buffer(2000, n, obs, act, 4);
      spa::Rng play(13);
      fill_played(buffer, env, 2000, play);
      int k = 0;
      for (const char* algo : {"maddpg", "spa-marl"}) {
        spa::LearnerConfig cfg;
        spa::apply_algo_preset(algo, cfg);
        cfg.network = spa::NetworkKind::kSet;
        spa::Rng init(2), sample(3);
        spa::Learner learner(cfg, n, obs, act, init, env.observation_spec().set_slice());
        set_us[k++] = median_us(updates, [&] { learner.update(buffer, sample); });
      }
      update_ns.push_back(n);
      cost["maddpg set"].push_back(set_us[0]);
      cost["spa-marl set"].push_back(set_us[1]);
    }
    cost["step"].push_back(sr.step_us);
    cost["reset"].push_back(sr.reset_us);
    cost["eval"].push_back(eval_s);
    std::printf("%4d %9.1f %9.1f %12.3f %11.1f %11.2f %9.1f %11.3f", n, sr.step_us, sr.reset_us, sr.step_us / n,
                eval_s, eval_s / eval_episodes * 1e3, env_steps / eval_episodes, success);
    if (n <= kMaxSetAgents) std::printf(" %14.0f %14.0f\n", set_us[0], set_us[1]);
    else std::printf(" %14s %14s\n", "n/a", "n/a");
    std::fflush(stdout);
  }
  const std::vector<double> x(ns.begin(), ns.end());
  std::printf("\nfitted exponent k of cost = c n^k over n = %d..%d:\n", ns.front(), ns.back());
  for (const char* col : {"step", "reset", "eval"})
    std::printf("  %-13s k = %.2f   (n = %d / n = %d: %.1fx)\n", col, fitted_exponent(x, cost[col]), ns.back(),
                ns.front(), cost[col].back() / cost[col].front());
  std::printf("per agent, n = %d against n = %d: step %.2fx\n", ns.back(), ns.front(),
              cost["step"].back() / ns.back() / (cost["step"].front() / ns.front()));
  if (update_ns.size() >= 2) {
    const double lo = update_ns.front(), hi = update_ns.back();
    for (const char* col : {"maddpg set", "spa-marl set"})
      std::printf("  %-13s k = %.2f over n = %.0f..%.0f; per agent at %.0f against %.0f: %.2fx\n", col,
                  fitted_exponent(update_ns, cost[col]), lo, hi, hi, lo,
                  cost[col].back() / hi / (cost[col].front() / lo));
  }
  if (update_ns.size() < ns.size())
    std::printf("no set-network update beyond %d agents: the replay buffer keeps neighbour ids as int8\n",
                kMaxSetAgents);
  std::printf("an evaluation of %d episodes at n = %d: %.1f s (goal: under 300 s for 2 500 episodes)\n", eval_episodes,
              ns.back(), cost["eval"].back());
  return 0;
}
