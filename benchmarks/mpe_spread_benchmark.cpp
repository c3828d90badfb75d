// MPE's simple_spread on one thread: spa::MpeSpreadEnv's step against MPE2's Python step
// (simple_spread_v3.parallel_env, continuous actions) for the same N, timed in the same run, and
// the vector env's env-steps/s over B MpeSpreadEnv clones stepped from one action array.
//
// Our step: uniform random actions in [-1, 1]^5 per agent drawn before timing (a table of 256
// joint actions used in turn; MPE2 gets the same rule's a = (u + 1) / 2 in [0, 1]); observations,
// rewards, reward terms and info included; an episode is truncated after 25 steps and the reset
// that follows is timed apart and left out of the step figure (both sides), and reported on its
// own. MPE2's step is timed by scripts/mpe2_step_bench.py in a child process (/usr/bin/python3,
// or SPA_PYTHON) with PYTHONPATH = SPA_MPE2_DIR:SPA_PETTINGZOO_DIR:SPA_GYMNASIUM_DIR (each
// defaulting to /work/ref/mpe2, /work/ref/pettingzoo, /work/ref/gymnasium); without them the MPE2
// columns are skipped with the reason. The ratios are taken in rounds: each round times our step,
// runs the Python child, and times our step again, and a round's ratio divides MPE2's figure by
// the mean of the two of ours around it; the table prints the median round's ratio and the range.
//
// The vector env: spa::VecEnv (libspa/core/vec_env.hpp) of B = 64 and 256 MpeSpreadEnv clones on
// one thread, same-step autoreset, stepped from one [B, N, 5] action array (64 such arrays drawn
// before timing, used in turn) with float32 observations, rewards, final_obs and end flags:
// resets are included in this figure, about one per 25 env-steps. Beside it, on the same
// episodes, the same clones stepped in a plain loop (MultiAgentEnv::step through the base class)
// writing the same outputs: the ratio is what the vector env costs or saves, and the two are
// checked to write the same floats.
//
//   mpe_spread_benchmark [--steps 300000: our steps per repeat at N = 3, scaled by 3 / N]
//                        [--repeats 5] [--rounds 3] [--python-steps 1000: MPE2's at N = 3]
//                        [--skip-python] [--agents 3,6,12]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "spa/core/config_io.hpp"
#include "spa/core/rng.hpp"
#include "spa/core/vec_env.hpp"
#include "spa/mpe_spread/mpe_spread_env.hpp"
#include "timing.hpp"

namespace {

using spa::bench::Clock;
using spa::bench::env_step_us;
using spa::bench::median;
constexpr int kAct = spa::MpeSpreadConfig::kActionDim;
constexpr int kTable = 256;  // joint actions used in turn, as the Python script's table

std::vector<spa::AgentArray> action_table(int n, std::uint64_t seed) {
  spa::Rng rng(seed);
  std::vector<spa::AgentArray> table(kTable, spa::AgentArray(n, kAct));
  for (auto& a : table)
    for (Eigen::Index k = 0; k < a.size(); ++k) a.data()[k] = rng.uniform(-1.0, 1.0);
  return table;
}

spa::MpeSpreadConfig config_for(int n) {
  spa::MpeSpreadConfig c;  // simple_spread_v3's defaults: local_ratio 0.5, max_cycles 25
  c.num_agents = n;
  return c;
}

// --- our step ----------------------------------------------------------------------------

struct Ours {
  int n;
  spa::MpeSpreadEnv env;
  std::vector<spa::AgentArray> table;
  long steps;
  std::uint64_t seed = 0;
};

// median over `repeats` of our us/step (resets left out)
double our_step_us(Ours& o, int repeats, double& checksum) {
  std::vector<double> us;
  for (int rep = 0; rep < repeats; ++rep)
    us.push_back(env_step_us(o.env, o.table, o.steps, o.seed,
                             [&](const spa::StepResult& r) { checksum += r.rewards[0]; }));
  return median(us);
}

double our_reset_us(Ours& o, int repeats, double& checksum) {
  constexpr int kResets = 20000;
  std::vector<double> us;
  for (int rep = 0; rep < repeats; ++rep) {
    const auto t0 = Clock::now();
    for (int k = 0; k < kResets; ++k) checksum += o.env.reset(o.seed++)(0, 0);
    us.push_back(std::chrono::duration<double>(Clock::now() - t0).count() / kResets * 1e6);
  }
  return median(us);
}

// --- MPE2 through the Python child -------------------------------------------------------

struct Mpe2Row {
  double step_us = 0, step_us_min = 0, step_us_max = 0, reset_us = 0;
  long steps = 0;
};

std::string dir_from(const char* var, const char* fallback) {
  const char* v = std::getenv(var);
  return v && *v ? v : fallback;
}

// the PYTHONPATH of MPE2 and the two packages it imports, or "" with `why` set
std::string mpe2_pythonpath(const std::string& python, std::string& why) {
  const std::string mpe2 = dir_from("SPA_MPE2_DIR", "/work/ref/mpe2"),
                    pz = dir_from("SPA_PETTINGZOO_DIR", "/work/ref/pettingzoo"),
                    gym = dir_from("SPA_GYMNASIUM_DIR", "/work/ref/gymnasium");
  namespace fs = std::filesystem;
  const std::pair<std::string, std::string> needed[] = {
      {"SPA_MPE2_DIR", mpe2 + "/mpe2/simple_spread_v3.py"},
      {"SPA_PETTINGZOO_DIR", pz + "/pettingzoo/__init__.py"},
      {"SPA_GYMNASIUM_DIR", gym + "/gymnasium/__init__.py"}};
  for (const auto& [var, file] : needed)
    if (!fs::exists(file)) {
      why = "no " + file + " (set " + var + ")";
      return "";
    }
  if (!fs::exists(python)) {
    why = "no " + python + " (set SPA_PYTHON)";
    return "";
  }
  return mpe2 + ":" + pz + ":" + gym;
}

// runs the script once for every N; rows by N, or empty with `why` set
std::map<int, Mpe2Row> run_mpe2(const std::string& python, const std::vector<int>& agents,
                                int py_steps, int repeats, std::string& why) {
  std::map<int, Mpe2Row> rows;
  std::ostringstream cmd;
  cmd << python << " " << SPA_SOURCE_DIR << "/scripts/mpe2_step_bench.py --steps " << py_steps
      << " --repeats " << repeats << " --agents";
  for (int n : agents) cmd << " " << n;
  cmd << " 2>&1";
  std::FILE* p = popen(cmd.str().c_str(), "r");
  if (!p) {
    why = "could not start " + python;
    return rows;
  }
  std::string json_line, other;
  char buf[4096];
  std::string line;
  while (std::fgets(buf, sizeof buf, p)) {
    line += buf;
    if (line.back() != '\n') continue;
    if (line[0] == '{') json_line = line;
    else other += "  python: " + line;
    line.clear();
  }
  const int status = pclose(p);
  if (json_line.empty() || status != 0) {
    why = "the MPE2 script failed (status " + std::to_string(status) + ")\n" + other;
    return rows;
  }
  if (!other.empty()) std::printf("%s", other.c_str());
  const spa::Json j = spa::Json::parse(json_line);
  for (const auto& r : j.at("rows")) {
    Mpe2Row row;
    row.step_us = r.at("step_us").get<double>();
    row.step_us_min = r.at("step_us_min").get<double>();
    row.step_us_max = r.at("step_us_max").get<double>();
    row.reset_us = r.at("reset_us").is_null() ? 0.0 : r.at("reset_us").get<double>();
    row.steps = r.at("steps").get<long>();
    rows[r.at("agents").get<int>()] = row;
  }
  return rows;
}

// --- the vector env, and the same clones in a plain loop ------------------------------

struct VecFigure {
  double vec_us = 0, loop_us = 0;  // per env-step
  double ended_per_env_step = 0;
  bool same_outputs = true;        // the two wrote the same floats on every repeat
};

// spa::VecEnv (threads 1, same-step autoreset, float32 obs, rewards, final_obs and end flags) and
// B clones of the same env stepped in a plain loop with the same outputs, on the same episodes
// (same actions, same seeds), alternately in each repeat
VecFigure time_vec(int n, int B, long env_steps, int repeats, double& checksum) {
  const spa::MpeSpreadEnv proto(config_for(n));
  const int obs_dim = proto.observation_spec().dim();
  spa::VecEnv vec(proto, B, 1, spa::AutoresetMode::kSameStep);
  std::vector<std::unique_ptr<spa::MultiAgentEnv>> loop;
  for (int i = 0; i < B; ++i) loop.push_back(proto.clone());
  constexpr int kBlocks = 64;  // distinct [B, n, 5] action arrays, used in turn
  const std::size_t per_env = static_cast<std::size_t>(n) * kAct,
                    block = static_cast<std::size_t>(B) * per_env;
  std::vector<double> flat(kBlocks * block);
  spa::Rng rng(99 + static_cast<std::uint64_t>(n * 1000 + B));
  for (auto& x : flat) x = rng.uniform(-1.0, 1.0);

  // one set of outputs per side
  const std::size_t obs_per_env = static_cast<std::size_t>(n) * obs_dim;
  struct Outputs {
    std::vector<float> obs, final_obs, rewards;
    std::unique_ptr<bool[]> terminated, truncated;
    spa::VecEnvOutputs<float> view;
  };
  auto make_outputs = [&] {
    Outputs o;
    o.obs.resize(B * obs_per_env);
    o.final_obs.resize(o.obs.size());
    o.rewards.resize(static_cast<std::size_t>(B) * n);
    o.terminated.reset(new bool[B]);
    o.truncated.reset(new bool[B]);
    o.view.obs = o.obs.data();
    o.view.final_obs = o.final_obs.data();
    o.view.rewards = o.rewards.data();
    o.view.terminated = o.terminated.get();
    o.view.truncated = o.truncated.get();
    return o;
  };
  Outputs vo = make_outputs(), lo = make_outputs();
  auto write_obs = [&](float* dst, const spa::AgentArray& o) {
    for (std::size_t k = 0; k < obs_per_env; ++k) dst[k] = static_cast<float>(o.data()[k]);
  };

  spa::AgentArray act(n, kAct);
  const long steps = std::max(1L, env_steps / B);
  VecFigure f;
  std::vector<double> vec_us, loop_us;
  long ended = 0;
  for (int rep = 0; rep < repeats; ++rep) {
    const std::uint64_t base = 1'000'000ULL * static_cast<std::uint64_t>(rep);
    // the vector env: env i starts from base + i, later episodes take base + B, ... in env order
    vec.reset(base, vo.view);
    auto t0 = Clock::now();
    for (long k = 0; k < steps; ++k) {
      vec.step(flat.data() + static_cast<std::size_t>(k % kBlocks) * block, vo.view);
      checksum += vo.rewards[0];
    }
    vec_us.push_back(std::chrono::duration<double>(Clock::now() - t0).count() /
                     static_cast<double>(steps * B) * 1e6);

    // the loop, the same seeds in the same order
    std::uint64_t next = base + static_cast<std::uint64_t>(B);
    for (int i = 0; i < B; ++i) write_obs(lo.obs.data() + i * obs_per_env, loop[i]->reset(base + i));
    t0 = Clock::now();
    for (long k = 0; k < steps; ++k) {
      const double* a = flat.data() + static_cast<std::size_t>(k % kBlocks) * block;
      for (int i = 0; i < B; ++i) {
        std::copy(a + i * per_env, a + (i + 1) * per_env, act.data());
        const spa::StepResult& r = loop[i]->step(act);
        float* o = lo.obs.data() + i * obs_per_env;
        float* fin = lo.final_obs.data() + i * obs_per_env;
        for (int q = 0; q < n; ++q) lo.rewards[static_cast<std::size_t>(i) * n + q] = static_cast<float>(r.rewards[q]);
        lo.terminated[i] = r.terminated;
        lo.truncated[i] = r.truncated;
        if (r.terminated || r.truncated) {  // same-step autoreset: the last observations aside
          write_obs(fin, r.observations);
          write_obs(o, loop[i]->reset(next++));
          ++ended;
        } else {
          std::fill(fin, fin + obs_per_env, 0.0f);
          write_obs(o, r.observations);
        }
      }
      checksum += lo.rewards[0];
    }
    loop_us.push_back(std::chrono::duration<double>(Clock::now() - t0).count() /
                      static_cast<double>(steps * B) * 1e6);
    f.same_outputs = f.same_outputs && vo.obs == lo.obs && vo.final_obs == lo.final_obs &&
                     vo.rewards == lo.rewards &&
                     std::equal(vo.truncated.get(), vo.truncated.get() + B, lo.truncated.get());
  }
  f.vec_us = median(vec_us);
  f.loop_us = median(loop_us);
  f.ended_per_env_step = static_cast<double>(ended) / static_cast<double>(repeats * steps * B);
  return f;
}

std::vector<int> parse_list(const std::string& s) {
  std::vector<int> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(std::stoi(item));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  long steps = 300000;
  int repeats = 5, rounds = 3, py_steps = 1000;
  bool skip_python = false;
  std::vector<int> agents = {3, 6, 12};
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--steps" && k + 1 < argc) steps = std::stol(argv[++k]);
    else if (a == "--repeats" && k + 1 < argc) repeats = std::max(1, std::stoi(argv[++k]));
    else if (a == "--rounds" && k + 1 < argc) rounds = std::max(1, std::stoi(argv[++k]));
    else if (a == "--python-steps" && k + 1 < argc) py_steps = std::stoi(argv[++k]);
    else if (a == "--skip-python") skip_python = true;
    else if (a == "--agents" && k + 1 < argc) agents = parse_list(argv[++k]);
    else {
      std::fprintf(stderr, "unknown argument %s; see the comment at the top of %s\n", a.c_str(), __FILE__);
      return 2;
    }
  }

  double checksum = 0.0;
  std::map<int, std::unique_ptr<Ours>> ours;
  for (int n : agents) {
    auto o = std::unique_ptr<Ours>(new Ours{n, spa::MpeSpreadEnv(config_for(n)),
                                            action_table(n, 12345 + static_cast<std::uint64_t>(n)),
                                            std::max(20000L, steps * 3 / n)});
    our_step_us(*o, 1, checksum);  // warm-up
    ours[n] = std::move(o);
  }

  const std::string python = dir_from("SPA_PYTHON", "/usr/bin/python3");
  std::string why;
  std::string pythonpath = skip_python ? "" : mpe2_pythonpath(python, why);
  if (skip_python) why = "--skip-python";
  if (!pythonpath.empty()) setenv("PYTHONPATH", pythonpath.c_str(), 1);

  // per N and round: our step before and after the Python child, MPE2's step
  struct Round {
    double before = 0, after = 0, mpe2 = 0;
  };
  std::map<int, std::vector<Round>> rounds_of;
  std::map<int, Mpe2Row> last_mpe2;
  for (int r = 0; r < rounds; ++r) {
    std::map<int, Round> now;
    for (int n : agents) now[n].before = our_step_us(*ours[n], repeats, checksum);
    if (!pythonpath.empty()) {
      const auto rows = run_mpe2(python, agents, py_steps, repeats, why);
      if (rows.empty()) pythonpath.clear();  // the reason is in `why`; no further rounds of it
      for (const auto& [n, row] : rows) {
        now[n].mpe2 = row.step_us;
        last_mpe2[n] = row;
      }
      for (int n : agents) now[n].after = our_step_us(*ours[n], repeats, checksum);
    }
    for (int n : agents) rounds_of[n].push_back(now[n]);
  }

  std::printf("MPE's simple_spread, continuous actions, local_ratio 0.5, max_cycles 25, one thread\n");
  std::printf("our step: median of %d repeats of", repeats);
  for (int n : agents) std::printf(" %ld (N = %d)", ours[n]->steps, n);
  std::printf(" steps; resets left out (timed apart)\n");
  if (last_mpe2.empty())
    std::printf("MPE2 skipped: %s\n", why.c_str());
  else
    std::printf("MPE2's step: %s, PYTHONPATH=%s, scripts/mpe2_step_bench.py --steps %d --repeats %d "
                "(median of the repeats; resets left out); ratios in %d rounds, each MPE2's figure "
                "over the mean of ours just before and after it\n",
                python.c_str(), std::getenv("PYTHONPATH"), py_steps, repeats, rounds);
  std::printf("\n%4s %12s %12s %14s %22s %12s %14s %12s\n", "N", "ours us/step", "MPE2 us/step",
              "ratio", "(range over rounds)", ">= 100x", "ours us/reset", "MPE2 us/reset");
  for (int n : agents) {
    std::vector<double> our_all, ratio;
    for (const Round& rd : rounds_of[n]) {
      our_all.push_back(rd.before);
      if (rd.after > 0) our_all.push_back(rd.after);
      if (rd.mpe2 > 0) ratio.push_back(rd.mpe2 / (0.5 * (rd.before + rd.after)));
    }
    const double reset = our_reset_us(*ours[n], repeats, checksum);
    std::printf("%4d %12.3f", n, median(our_all));
    if (ratio.empty()) {
      std::printf(" %12s %14s %22s %12s %14.3f %12s\n", "-", "-", "-", "-", reset, "-");
      continue;
    }
    std::vector<double> mpe2;
    for (const Round& rd : rounds_of[n])
      if (rd.mpe2 > 0) mpe2.push_back(rd.mpe2);
    const auto [lo, hi] = std::minmax_element(ratio.begin(), ratio.end());
    const double m = median(ratio);
    char range[64];
    std::snprintf(range, sizeof range, "(%.0fx-%.0fx)", *lo, *hi);
    std::printf(" %12.1f %13.0fx %22s %12s %14.3f %12.1f\n", median(mpe2), m, range,
                *lo >= 100.0 ? "yes" : (m >= 100.0 ? "median only" : "no"), reset,
                last_mpe2[n].reset_us);
  }

  // the vector env and the plain loop
  const long vec_env_steps = std::max(20000L, steps * 2);
  std::printf("\nspa::VecEnv of B MpeSpreadEnv clones, one thread, same-step autoreset, stepped from one "
              "[B, N, 5] action array, float32 obs, rewards, final_obs and end flags, resets "
              "included; beside it the same B clones stepped in a plain loop with the same outputs, "
              "on the same episodes; median of %d repeats of %ld env-steps\n",
              repeats, vec_env_steps);
  std::printf("%4s %5s %14s %16s %18s %16s %10s %12s %6s\n", "N", "B", "us/env-step", "env-steps/s",
              "agent-steps/s", "loop us/env-step", "loop/vec", "resets/step", "same");
  for (int n : {3, 6})
    for (int B : {64, 256}) {
      const VecFigure f = time_vec(n, B, vec_env_steps, repeats, checksum);
      std::printf("%4d %5d %14.3f %16.0f %18.0f %16.3f %9.2fx %12.4f %6s\n", n, B, f.vec_us,
                  1e6 / f.vec_us, n * 1e6 / f.vec_us, f.loop_us, f.loop_us / f.vec_us,
                  f.ended_per_env_step, f.same_outputs ? "yes" : "NO");
    }
  std::printf("checksum %.6f\n", checksum);
  return 0;
}
