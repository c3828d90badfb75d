// The PPO family's speed (issue 45, point 4), on one core:
//   1. one MAPPO update (E epochs x M minibatches over one rollout of T steps of B envs) of the
//      native learner, the torch backend and the plain LibTorch statement of it
//      (tests/reference_ppo_update.cpp), against the same update written in Python PyTorch
//      (benchmarks/python/ppo_update.py through /usr/bin/python3) on the same rollout, in
//      alternating rounds; the ratios are medians over rounds, with their range;
//   2. a whole MAPPO training loop (rollouts and updates) on flocking and mpe-spread at B = 128:
//      env steps per second, and the update's share of the time.
// Usage: ppo_benchmark [--rounds 5] [--updates 5] [--minibatches 1,8,64] [--loop-steps 320000]
//                      [--skip-python] [--skip-loop]
// (--minibatches: each M in turn; MAPPO's simple_spread configuration is M = 1, one minibatch of
// every env step, where the products are large and PyTorch's per-operation cost is spread thin)
// Prints what it measured; the CPU is the one it runs on (spa-cli --version names the kernels'
// ISA; SPA_ISA forces one).

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "spa/experiment/experiment.hpp"
#include "spa/learn/ppo_learner.hpp"
#include "spa/learn/trainer.hpp"
#include "spa/learn_torch/torch_backend.hpp"
#include "spa/nn/cpu_isa.hpp"
#include "reference_ppo_update.hpp"
#include "timing.hpp"

namespace fs = std::filesystem;
using spa::bench::Clock;
using spa::bench::median;

namespace {

struct Shape {
  const char* name;
  int n, obs, act;
};

spa::LearnerConfig learner(spa::Backend backend) {
  spa::LearnerConfig lc;
  spa::apply_algo_preset("mappo", lc);
  lc.backend = backend;
  return lc;
}

// a rollout of the shape, acted by `L` on random observations (so the ratios start at 1)
spa::PpoRollout rollout(spa::PpoLearner& L, const spa::PpoConfig& p, const Shape& s, spa::Rng& rng) {
  spa::PpoRollout r;
  r.resize(p.rollout_steps, p.num_envs, s.n, s.obs, s.act, 0);
  std::vector<double> actions(static_cast<std::size_t>(p.num_envs * s.n * s.act));
  for (std::int64_t t = 0; t <= r.steps; ++t) {
    for (std::int64_t e = r.at(t, 0, 0) * s.obs; e < r.at(t + 1, 0, 0) * s.obs; ++e)
      r.obs[static_cast<std::size_t>(e)] = static_cast<float>(rng.uniform(-1, 1));
    if (t == r.steps) break;
    L.act(r, t, rng, actions.data());
    for (std::int64_t e = r.at(t, 0, 0); e < r.at(t + 1, 0, 0); ++e)
      r.reward[static_cast<std::size_t>(e)] = static_cast<float>(rng.uniform(-1, 0));
  }
  L.bootstrap_values(r, r.steps);
  return r;
}

// the rollout after GAE and the normalisations, as the Python reference reads it
void write_rollout(const fs::path& path, const spa::PpoRollout& prepared, const spa::PpoConfig& p, const Shape& s,
                   std::int64_t value_dim) {
  std::ofstream out(path, std::ios::binary);
  const std::int64_t head[12] = {prepared.steps, prepared.envs, s.n, s.obs, s.act, p.actor_hidden.front(),
                                 static_cast<std::int64_t>(p.actor_hidden.size()), p.epochs, p.minibatches,
                                 value_dim, p.critic_hidden.front(), static_cast<std::int64_t>(p.critic_hidden.size())};
  out.write(reinterpret_cast<const char*>(head), sizeof head);
  const auto put = [&](const std::vector<float>& v, std::size_t count) {
    out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(count * sizeof(float)));
  };
  const std::size_t per = static_cast<std::size_t>(prepared.steps * prepared.envs * s.n);
  put(prepared.obs, per * s.obs);
  put(prepared.pre, per * s.act);
  put(prepared.eps, per * s.act);
  put(prepared.logp, per);
  put(prepared.advantage, per);
  put(prepared.ret, per);
  put(prepared.value_raw, per);
}

double python_ms(const fs::path& rollout_file, int updates) {
  const std::string cmd = "/usr/bin/python3 " + std::string(SPA_SOURCE_DIR) + "/benchmarks/python/ppo_update.py " +
                          rollout_file.string() + " " + std::to_string(updates) + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return -1;
  char line[512];
  double ms = -1;
  while (std::fgets(line, sizeof line, pipe))
    if (std::sscanf(line, "ppo_update_ms %lf", &ms) != 1) std::printf("  python: %s", line);
  pclose(pipe);
  return ms;
}

template <class F>
double time_ms(int updates, F&& f) {
  std::vector<double> t;
  for (int k = 0; k < updates; ++k) {
    const auto t0 = Clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  return median(t);
}

void update_figures(int rounds, int updates, bool skip_python, int minibatches) {
  spa::register_torch_backend();
  const bool python = !skip_python && std::system("/usr/bin/python3 -c 'import torch' >/dev/null 2>&1") == 0;
  if (!skip_python && !python) std::printf("python reference skipped: /usr/bin/python3 has no torch\n");
  // MAPPO's simple_spread configuration: B 128, T 25, E 10, M 1 (or --minibatches), 64 x 2
  spa::PpoConfig p;
  p.minibatches = minibatches;
  std::printf("one MAPPO update: E %d epochs x M %d minibatches over T %d x B %d env steps, hidden %d x %zu, "
              "kernels %s\n", p.epochs, p.minibatches, p.rollout_steps, p.num_envs, p.actor_hidden.front(),
              p.actor_hidden.size(), spa::cpu_isa_summary().c_str());
  const fs::path file = fs::temp_directory_path() / ("ppo_benchmark_" + std::to_string(::getpid()) + ".bin");
  for (const Shape& s : {Shape{"flocking (n 3, obs 15, act 3)", 3, 15, 3}, Shape{"mpe-spread (n 3, obs 18, act 5)", 3, 18, 5}}) {
    spa::Rng init(1), data(2), order(3);
    spa::PpoLearner native(p, learner(spa::Backend::kNative), spa::ValueInput::kJoint, s.n, s.obs, s.act, init);
    spa::Rng init2(1);
    spa::PpoLearner torch_(p, learner(spa::Backend::kTorch), spa::ValueInput::kJoint, s.n, s.obs, s.act, init2);
    spa::ReferencePpo reference(native, p, spa::ValueInput::kJoint, s.n);
    const spa::PpoRollout base = rollout(native, p, s, data);
    {
      spa::PpoRollout prepared = base;
      // GAE and the normalisations, for the file the Python update reads (its targets as they are)
      spa::compute_gae(prepared, p.gamma, p.gae_lambda);
      spa::normalise_advantages(prepared);
      write_rollout(file, prepared, p, s, native.value_dim());
    }
    std::vector<double> nat, tor, ref, py, r_py, r_ref, r_tor;
    for (int round = 0; round < rounds; ++round) {
      nat.push_back(time_ms(updates, [&] {
        auto r = base;
        native.update(r, order);
      }));
      tor.push_back(time_ms(updates, [&] {
        auto r = base;
        torch_.update(r, order);
      }));
      const std::int64_t total = base.samples(), R = total / p.minibatches;
      std::vector<std::vector<std::vector<std::int64_t>>> mb(static_cast<std::size_t>(p.epochs));
      for (auto& e : mb)
        for (int m = 0; m < p.minibatches; ++m) {
          e.emplace_back();
          for (std::int64_t k = m * R; k < (m + 1) * R; ++k) e.back().push_back(k);
        }
      ref.push_back(time_ms(updates, [&] { reference.update(base, mb); }));
      if (python) {
        py.push_back(python_ms(file, updates));
        r_py.push_back(py.back() / nat.back());
      }
      r_ref.push_back(ref.back() / nat.back());
      r_tor.push_back(tor.back() / nat.back());
    }
    const auto range = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      char b[64];
      std::snprintf(b, sizeof b, "%.2f (%.2f-%.2f)", median(v), v.front(), v.back());
      return std::string(b);
    };
    std::printf("%s, %d rounds of %d updates:\n", s.name, rounds, updates);
    std::printf("  native  %8.2f ms\n", median(nat));
    std::printf("  torch backend %8.2f ms   %s x the native\n", median(tor), range(r_tor).c_str());
    std::printf("  LibTorch per-group reference %8.2f ms   %s x the native\n", median(ref), range(r_ref).c_str());
    if (python) std::printf("  Python PyTorch %8.2f ms   %s x the native\n", median(py), range(r_py).c_str());
  }
  fs::remove(file);
}

void loop_figures(std::int64_t steps) {
  std::printf("\nthe whole MAPPO training loop (rollouts of T 25 x B 128 and their updates), one core:\n");
  for (const char* env_name : {"flocking", "mpe-spread"}) {
    spa::ExperimentConfig cfg(env_name);
    spa::apply_algo_preset("mappo", cfg.learner);
    cfg.train.episodes = 1'000'000'000;
    cfg.train.env_steps = steps;
    cfg.train.eval_every = 0;
    cfg.train.save_every = 0;
    const auto env = spa::make_env(spa::resolved(cfg));
    const auto mu = spa::make_policy(cfg.train.prior, cfg);
    const fs::path dir = fs::temp_directory_path() / ("ppo_benchmark_run_" + std::string(env_name) + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    spa::Trainer trainer(cfg.learner, cfg.train, *env, *mu, dir, cfg.ppo);
    const auto t0 = Clock::now();
    const auto r = trainer.run();
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    // the update alone, on a rollout of the env's shape
    const Shape shape{env_name, env->num_agents(), env->observation_spec().dim(), env->action_spec().dim()};
    spa::Rng init(1), data(2), order(3);
    spa::PpoLearner L(cfg.ppo, cfg.learner, spa::ValueInput::kJoint, shape.n, shape.obs, shape.act, init);
    const auto base = rollout(L, cfg.ppo, shape, data);
    const double update_ms = time_ms(5, [&] {
      auto rr = base;
      L.update(rr, order);
    });
    const double updates_s = static_cast<double>(r.updates) * update_ms * 1e-3;
    std::printf("  %-10s %9.0f env steps/s (%lld steps, %lld episodes, %lld updates in %.1f s); the updates %.0f %% "
                "of it (%.1f ms each)\n",
                env_name, static_cast<double>(r.env_steps) / s, static_cast<long long>(r.env_steps),
                static_cast<long long>(r.episodes), static_cast<long long>(r.updates), s, 100.0 * updates_s / s, update_ms);
    fs::remove_all(dir);
  }
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 5, updates = 5;
  std::vector<int> minibatches = {1};
  std::int64_t loop_steps = 320000;
  bool skip_python = false, skip_loop = false;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--rounds" && k + 1 < argc) rounds = std::atoi(argv[++k]);
    else if (a == "--updates" && k + 1 < argc) updates = std::atoi(argv[++k]);
    else if (a == "--loop-steps" && k + 1 < argc) loop_steps = std::atoll(argv[++k]);
    else if (a == "--skip-python") skip_python = true;
    else if (a == "--skip-loop") skip_loop = true;
    else if (a == "--minibatches" && k + 1 < argc) {
      minibatches.clear();
      for (const char* t = std::strtok(argv[++k], ","); t; t = std::strtok(nullptr, ",")) minibatches.push_back(std::atoi(t));
    }
    else {
      std::fprintf(stderr, "usage: ppo_benchmark [--rounds 5] [--updates 5] [--minibatches 1,8,64] [--loop-steps 320000] "
                           "[--skip-python] [--skip-loop]\n");
      return 2;
    }
  }
  spdlog::set_level(spdlog::level::warn);
  torch::set_num_threads(1);
  for (int m : minibatches) update_figures(rounds, updates, skip_python, m);
  if (!skip_loop) loop_figures(loop_steps);
  return 0;
}
