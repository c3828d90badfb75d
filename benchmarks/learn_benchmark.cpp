// Performance of spa::learn: microseconds per update of all agents (MADDPG, SPA-MARL, MATD3,
// SPA-MATD3, and for the first two the per-agent LibTorch baseline: the library's plain statement
// of the update, tests/reference_update.cpp, with autograd and one module per agent),
// the same per seed when K = 3 or 6 seeds are updated in turn in one process as a pack does, actor latency at batch 1, end-to-end
// training speed on the real flocking env with the APF controller as mu (one run, three runs one
// after another, and the same three as a pack), and peak resident memory with full replay
// buffers (one seed, then a pack of three). The Python PyTorch reference is timed in the same run
// (benchmarks/python/reference_update.py through /usr/bin/python3) when it is installed.
// Then the kernels on every instruction set this CPU runs (cpu_isa.hpp): the FMA peak of one
// core, small_gemm at an update's own product shapes, and the update itself (in a child process
// of this program with SPA_ISA forced), each in GFLOP/s and as a fraction of that peak; and the
// portable small_gemm compiled with FMA, what a compiler makes of it where FMA is a base
// instruction (AArch64).
//
//   learn_benchmark [--episodes 2000] [--updates 3000] [--skip-python] [--skip-training]
//                   [--skip-isas] [--rounds 3: of the ratios, below]
//                   [--update-only: the update lines alone, for the ISA children]

#include <torch/torch.h>

#include <immintrin.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "spa/apf/apf_policy.hpp"
#include "spa/flocking/flocking_env.hpp"
#include "spa/nn/cpu_isa.hpp"
#include "spa/learn/learner.hpp"
#include "spa/learn_torch/torch_backend.hpp"
#include "portable_gemm.hpp"
#include "reference_update.hpp"
#include "spa/nn/small_gemm.hpp"
#include "spa/learn/trainer.hpp"
#include "timing.hpp"

namespace {

using spa::bench::Clock;
using spa::bench::median;
using spa::bench::median_us;
constexpr int kN = 3, kObs = 15, kAct = 2;

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

// random transitions shaped like training's: within an episode o' of a step is the next
// step's o; episodes end with probability 0.05 (terminated) or 0.02 (truncated) per step
void fill_random(spa::ReplayBuffer& b, std::int64_t count, spa::Rng& rng) {
  spa::AgentArray obs(kN, kObs), obs2(kN, kObs), act(kN, kAct), mu(kN, kAct), mu2(kN, kAct);
  Eigen::ArrayXd r(kN);
  auto randomise = [&rng](spa::AgentArray& m) {
    for (Eigen::Index k = 0; k < m.size(); ++k) m.data()[k] = rng.uniform(-1, 1);
  };
  randomise(obs);
  for (std::int64_t t = 0; t < count; ++t) {
    randomise(obs2);
    for (auto* m : {&act, &mu, &mu2}) randomise(*m);
    for (int i = 0; i < kN; ++i) r[i] = rng.uniform(-1, 1);
    const bool term = rng.uniform() < 0.05, trunc = !term && rng.uniform() < 0.02;
    b.add(obs, act, r, obs2, mu, mu2, term, trunc);
    if (term || trunc) randomise(obs);  // the next episode's first observation
    else obs = obs2;
  }
}

// --- the kernels on each instruction set ---------------------------------------------------

// one small_gemm of an update, for one agent
struct Product {
  std::int64_t M, N, K;
  int a_layout;  // 0: row-major A [M, K]; 1: the transpose of a row-major [K, M]; 2: ones
  spa::GemmInit init;
  double flops() const { return 2.0 * static_cast<double>(M * N * K); }
};

// the products of nn::Mlp::forward(x, tape) and backward(), as libspa/nn/layers.cpp calls them
void mlp_forward(std::vector<Product>& out, const std::vector<std::int64_t>& widths, std::int64_t rows) {
  for (std::size_t k = 0; k + 1 < widths.size(); ++k)
    out.push_back({rows, widths[k + 1], widths[k], 0, spa::GemmInit::kBias});
}
void mlp_backward(std::vector<Product>& out, const std::vector<std::int64_t>& widths,
                  std::int64_t rows, bool param_grads, bool input_grad) {
  for (std::size_t k = widths.size() - 1; k-- > 0;) {
    const std::int64_t in = widths[k], o = widths[k + 1];
    if (param_grads) {
      out.push_back({in, o, rows, 1, spa::GemmInit::kZero});  // dW = h^T g
      out.push_back({1, o, rows, 2, spa::GemmInit::kZero});   // db: the column sums of g
    }
    if (k == 0 && !input_grad) break;
    out.push_back({rows, in, o, 0, spa::GemmInit::kZero});  // dx = g W^T
  }
}

// every product of one Learner::update (maddpg or spa-marl and its ablations), per agent, in
// learner.cpp's order: target actor over the n agents' next observations, target critic (two
// halves under the SPA target), critic regression, actor, critic at pi (and mu), the backward
// passes
std::vector<Product> update_products(const spa::LearnerConfig& cfg) {
  const std::int64_t B = cfg.batch_size, D = kN * (kObs + kAct);
  std::vector<std::int64_t> actor = {kObs}, critic = {D};
  for (int h : cfg.actor_hidden) actor.push_back(h);
  for (int h : cfg.critic_hidden) critic.push_back(h);
  actor.push_back(kAct);
  critic.push_back(1);
  const bool q_mu = cfg.actor_loss == spa::ActorLoss::kDac || cfg.log_q_mu;
  std::vector<Product> p;
  mlp_forward(p, actor, kN * B);
  mlp_forward(p, critic, cfg.critic_target == spa::CriticTarget::kSpa ? 2 * B : B);
  mlp_forward(p, critic, B);
  mlp_backward(p, critic, B, true, false);
  mlp_forward(p, actor, B);
  mlp_forward(p, critic, q_mu ? 2 * B : B);
  mlp_backward(p, critic, B, false, true);
  mlp_backward(p, actor, B, true, false);
  return p;
}

double total_flops(const std::vector<Product>& products) {
  double f = 0.0;
  for (const auto& p : products) f += p.flops();
  return f * kN;
}

// median us of the update's products for kN agents through one build's small_gemm
double products_us(const std::vector<Product>& products, spa::detail::SmallGemmFn gemm, int reps) {
  spa::Rng rng(4);
  std::vector<float> a(96 * 64 * 2), b(96 * 64 * 2), c(96 * 64 * 2), bias(128);
  for (auto* v : {&a, &b, &c, &bias})
    for (auto& x : *v) x = static_cast<float>(rng.uniform(-1, 1));
  const float one = 1.0f;
  return median_us(reps, [&] {
    for (int agent = 0; agent < kN; ++agent)
      for (const auto& p : products) {
        const float* ap = p.a_layout == 2 ? &one : a.data();
        const std::int64_t a_row = p.a_layout == 0 ? p.K : p.a_layout == 1 ? 1 : 0;
        const std::int64_t a_col = p.a_layout == 0 ? 1 : p.a_layout == 1 ? p.M : 0;
        gemm(p.M, p.N, p.K, ap, a_row, a_col, b.data(), p.N, c.data(), p.N, p.init, bias.data());
      }
  });
}

// The FMA peak of one core: 12 independent chains of the ISA's widest FMA (more than latency x
// throughput on any x86 core: 4 x 2 on Zen 3, Zen 4, Ice Lake and later), best of 3 rounds of
// ~0.1 s; the baseline x86-64 build has no FMA, so its peak is SSE2's multiply + add
constexpr int kChains = 12;

__attribute__((target("avx512f"))) float peak_loop_avx512(std::int64_t iters) {
  __m512 acc[kChains];
  for (int j = 0; j < kChains; ++j) acc[j] = _mm512_set1_ps(0.5f + 0.01f * j);
  const __m512 m = _mm512_set1_ps(0.999999f), add = _mm512_set1_ps(1e-6f);
  for (std::int64_t i = 0; i < iters; ++i)
    for (int j = 0; j < kChains; ++j) acc[j] = _mm512_fmadd_ps(acc[j], m, add);
  for (int j = 1; j < kChains; ++j) acc[0] = _mm512_add_ps(acc[0], acc[j]);
  float out[16];
  _mm512_storeu_ps(out, acc[0]);
  return out[0];
}

__attribute__((target("avx2,fma"))) float peak_loop_avx2(std::int64_t iters) {
  __m256 acc[kChains];
  for (int j = 0; j < kChains; ++j) acc[j] = _mm256_set1_ps(0.5f + 0.01f * j);
  const __m256 m = _mm256_set1_ps(0.999999f), add = _mm256_set1_ps(1e-6f);
  for (std::int64_t i = 0; i < iters; ++i)
    for (int j = 0; j < kChains; ++j) acc[j] = _mm256_fmadd_ps(acc[j], m, add);
  for (int j = 1; j < kChains; ++j) acc[0] = _mm256_add_ps(acc[0], acc[j]);
  return _mm_cvtss_f32(_mm256_castps256_ps128(acc[0]));
}

float peak_loop_baseline(std::int64_t iters) {
  __m128 acc[kChains];
  for (int j = 0; j < kChains; ++j) acc[j] = _mm_set1_ps(0.5f + 0.01f * j);
  const __m128 m = _mm_set1_ps(0.999999f), add = _mm_set1_ps(1e-6f);
  for (std::int64_t i = 0; i < iters; ++i)
    for (int j = 0; j < kChains; ++j) acc[j] = _mm_add_ps(_mm_mul_ps(acc[j], m), add);
  for (int j = 1; j < kChains; ++j) acc[0] = _mm_add_ps(acc[0], acc[j]);
  return _mm_cvtss_f32(acc[0]);
}

double peak_gflops(int lanes, float (*loop)(std::int64_t)) {
  const std::int64_t iters = 4'000'000;
  double best = 0.0;
  for (int round = 0; round < 3; ++round) {
    const auto t0 = Clock::now();
    const float sink = loop(iters);
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    if (sink == 12345.0f) std::printf(" ");  // the result is used
    best = std::max(best, 2.0 * kChains * lanes * static_cast<double>(iters) / s * 1e-9);
  }
  return best;
}

// "update_us ALGO X" lines of a child run with SPA_ISA=isa
std::map<std::string, double> child_update_us(spa::CpuIsa isa, int updates) {
  std::map<std::string, double> out;
  const std::string cmd = std::string("SPA_ISA=") + spa::cpu_isa_name(isa) + " " +
                          std::filesystem::read_symlink("/proc/self/exe").string() +
                          " --update-only --updates " + std::to_string(updates);
  std::FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char line[256], algo[64];
  double v = 0;
  while (std::fgets(line, sizeof line, p))
    if (std::sscanf(line, "update_us %63s %lf", algo, &v) == 2) out[algo] = v;
  pclose(p);
  return out;
}

void isa_table(int updates) {
  struct Isa {
    spa::CpuIsa isa;
    int lanes;
    float (*peak)(std::int64_t);
    spa::detail::SmallGemmFn gemm;
  };
  const Isa isas[] = {
      {spa::CpuIsa::kAvx512, 16, peak_loop_avx512, spa::detail::small_gemm_avx512},
      {spa::CpuIsa::kAvx2, 8, peak_loop_avx2, spa::detail::small_gemm_avx2},
      {spa::CpuIsa::kBaseline, 4, peak_loop_baseline, spa::detail::small_gemm_portable}};
  spa::LearnerConfig spa_cfg, maddpg_cfg;
  spa::apply_algo_preset("spa-marl", spa_cfg);
  spa::apply_algo_preset("maddpg", maddpg_cfg);
  const auto products = update_products(spa_cfg);
  const double spa_flops = total_flops(products), maddpg_flops = total_flops(update_products(maddpg_cfg));
  std::printf("\nkernels on each ISA this CPU runs; an update's small_gemm products: %zu per agent, "
              "%.2f MFLOP (spa-marl), %.2f MFLOP (maddpg)\n",
              products.size(), spa_flops * 1e-6, maddpg_flops * 1e-6);
  std::printf("%-9s %12s %22s %30s %30s\n", "isa", "peak GFLOP/s", "small_gemm GFLOP/s",
              "spa-marl update us GFLOP/s", "maddpg update us GFLOP/s");
  auto gflops = [](double flops, double us) { return us > 0 ? flops / us * 1e-3 : 0.0; };
  double core_peak = 0.0;
  std::vector<std::pair<const Isa*, double>> peaks;
  for (const auto& i : isas) {
    if (!spa::cpu_has(i.isa)) continue;
    const double peak = peak_gflops(i.lanes, i.peak);
    core_peak = std::max(core_peak, peak);
    peaks.emplace_back(&i, peak);
  }
  for (const auto& [i, peak] : peaks) {
    const double gemm_us = products_us(products, i->gemm, i->isa == spa::CpuIsa::kBaseline ? 200 : 2000);
    const auto upd = child_update_us(i->isa, i->isa == spa::CpuIsa::kBaseline ? updates / 10 : updates);
    const double g = gflops(spa_flops, gemm_us);
    const double su = upd.count("spa-marl") ? upd.at("spa-marl") : 0.0;
    const double mu = upd.count("maddpg") ? upd.at("maddpg") : 0.0;
    std::printf("%-9s %12.1f %13.1f (%5.1f %%) %11.1f %8.1f (%5.1f %%) %11.1f %8.1f (%5.1f %%)\n",
                spa::cpu_isa_name(i->isa), peak, g, 100 * g / core_peak, su, gflops(spa_flops, su),
                100 * gflops(spa_flops, su) / core_peak, mu, gflops(maddpg_flops, mu),
                100 * gflops(maddpg_flops, mu) / core_peak);
  }
  // the portable kernel where FMA is a base instruction (AArch64's case; only its speed on x86
  // can be measured here)
  if (spa::cpu_has(spa::CpuIsa::kAvx2)) {
    const struct {
      const char* name;
      spa::detail::SmallGemmFn gemm;
    } portable[] = {{"portable kernel, compiled -mavx2 -mfma", spa::bench::portable_gemm_fma256},
                    {"portable kernel, compiled -mfma, 128-bit vectors (NEON's width)",
                     spa::bench::portable_gemm_fma128}};
    for (const auto& v : portable) {
      const double g = gflops(spa_flops, products_us(products, v.gemm, 2000));
      std::printf("%s: small_gemm %.1f GFLOP/s (%.1f %%)\n", v.name, g, 100 * g / core_peak);
    }
  }
  std::printf("(%% of the core's FMA peak, %.1f GFLOP/s: 12 independent chains of its widest FMA, "
              "measured above; an update's GFLOP/s counts its products only)\n", core_peak);
}

std::map<std::string, double> python_reference(const std::string& script, int updates) {
  std::map<std::string, double> out;
  const std::string cmd = "/usr/bin/python3 " + script + " " + std::to_string(updates) + " 2>&1";
  std::FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char line[256];
  while (std::fgets(line, sizeof line, p)) {
    char name[64];
    double v = 0;
    if (std::sscanf(line, "%63s %lf", name, &v) == 2 && std::strstr(name, "_us")) out[name] = v;
    else if (std::strstr(line, "No module named")) std::printf("  python: %s", line);
  }
  pclose(p);
  return out;
}

// --update-only: the two update figures alone, one line each, for scripts
void update_only_figures(int updates) {
  spa::Rng rng(1);
  spa::ReplayBuffer buffer(10000, kN, kObs, kAct);
  fill_random(buffer, 10000, rng);
  for (const char* algo : {"maddpg", "spa-marl"}) {
    spa::LearnerConfig cfg;
    spa::apply_algo_preset(algo, cfg);
    spa::Rng init(2), sample(3);
    spa::Learner learner(cfg, kN, kObs, kAct, init);
    std::printf("update_us %s %.3f\n", algo, median_us(updates, [&] { learner.update(buffer, sample); }));
  }
}

// peak resident memory with a full buffer (first: ru_maxrss is a lifetime peak), then a pack's
void memory_figures(double rss_at_start) {
  spa::LearnerConfig cfg;
  spa::Rng init(2), sample(3);
  spa::Learner learner(cfg, kN, kObs, kAct, init);
  spa::ReplayBuffer full(cfg.buffer_capacity, kN, kObs, kAct);
  spa::Rng fill_rng(9);
  fill_random(full, cfg.buffer_capacity, fill_rng);
  for (int k = 0; k < 100; ++k) learner.update(full, sample);
  // a checkpoint of it streams from the buffer: no second copy in memory
  const auto path = std::filesystem::temp_directory_path() / "spa_learn_benchmark.ckpt";
  {
    spa::CheckpointWriter w(path);
    learner.save(w);
    for (const auto& f : full.fields()) w.put(f.name, f.data, f.bytes);
    w.commit();
  }
  std::printf("peak RSS before anything else: %.1f MiB\n", rss_at_start);
  std::printf("full buffer (%d transitions, %.1f MiB of per-row storage) + learner + checkpoint "
              "write (%.1f MiB): peak RSS %.1f MiB\n",
              cfg.buffer_capacity, full.bytes_at_capacity() / 1048576.0,
              std::filesystem::file_size(path) / 1048576.0, peak_rss_mb());
  std::filesystem::remove(path);
  // a pack of three: two more learners and full buffers beside the first
  std::vector<std::unique_ptr<spa::Learner>> more;
  std::vector<std::unique_ptr<spa::ReplayBuffer>> buffers;
  for (int k = 0; k < 2; ++k) {
    spa::Rng init_k(10 + k), fill_k(20 + k);
    more.push_back(std::make_unique<spa::Learner>(cfg, kN, kObs, kAct, init_k));
    buffers.push_back(std::make_unique<spa::ReplayBuffer>(cfg.buffer_capacity, kN, kObs, kAct));
    fill_random(*buffers.back(), cfg.buffer_capacity, fill_k);
    for (int u = 0; u < 100; ++u) more.back()->update(*buffers.back(), sample);
  }
  std::printf("a pack of 3 seeds, each with a full buffer and its learner: peak RSS %.1f MiB\n",
              peak_rss_mb());
}

// The ratios against the baselines, measured in rounds (below); one round's figures.
struct Round {
  double fast = 0, base = 0, py = 0, fast_around_py = 0;
  double torch = 0;  // the same learner under learner.backend = torch (batched torch::nn, autograd)
};

// each algorithm's update alone (us) and per seed-update in packs of K = 1, 3, 6 (packed_us)
struct UpdateCosts {
  std::map<std::string, double> us;
  std::map<std::pair<std::string, int>, double> packed_us;
};

UpdateCosts update_costs(const spa::ReplayBuffer& buffer, int updates) {
  UpdateCosts costs;
  auto& us = costs.us;
  auto& packed_us = costs.packed_us;
  // K learners, each with its own buffer and sampling stream, updated in turn as a pack does;
  // the figure is per seed-update (one update of all 3 agents of one seed)
  std::vector<std::unique_ptr<spa::ReplayBuffer>> seed_buffers;
  for (int k = 0; k < 6; ++k) {
    spa::Rng fill(100 + k);
    seed_buffers.push_back(std::make_unique<spa::ReplayBuffer>(10000, kN, kObs, kAct));
    fill_random(*seed_buffers.back(), 10000, fill);
  }
  for (const char* algo : {"maddpg", "spa-marl", "matd3", "spa-matd3"}) {
    spa::LearnerConfig cfg;
    spa::apply_algo_preset(algo, cfg);
    {
      spa::Rng init(2), sample(3);
      spa::Learner learner(cfg, kN, kObs, kAct, init);
      us[algo] = median_us(updates, [&] { learner.update(buffer, sample); });
    }
    for (int K : {1, 3, 6}) {
      std::vector<std::unique_ptr<spa::Learner>> learners;
      std::vector<spa::Rng> samplers;
      for (int k = 0; k < K; ++k) {
        spa::Rng init(200 + k);
        learners.push_back(std::make_unique<spa::Learner>(cfg, kN, kObs, kAct, init));
        samplers.emplace_back(300 + k);
      }
      packed_us[{algo, K}] = median_us(std::max(100, updates / K), [&] {
        for (int k = 0; k < K; ++k) learners[k]->update(*seed_buffers[k], samplers[k]);
      }) / K;
    }
  }
  return costs;
}

std::map<std::string, std::vector<Round>> baseline_rounds(spa::ReplayBuffer& buffer, int updates, int rounds,
                                                          bool skip_python) {
  // The ratios against the baselines. A VM's speed drifts (2x over minutes on the Zen 3 of
  // 2026-12-17), so a ratio of two figures taken a minute apart says as much of the drift as of
  // the code: the update and its per-agent LibTorch baseline (the same update as
  // reference_update.cpp states it: per-agent modules, autograd) are timed in `rounds` rounds,
  // each timing both back to back, and the Python reference once a round, between two timings
  // of the update. A round's ratio is of figures taken seconds apart; the table gives the
  // median round's ratio and the range over the rounds.
  std::map<std::string, std::vector<Round>> rounds_of;
  const std::string script = std::string(SPA_SOURCE_DIR) + "/benchmarks/python/reference_update.py";
  bool python = !skip_python;
  if (python && std::system("/usr/bin/python3 -c 'import torch' >/dev/null 2>&1") != 0) {
    std::printf("python reference skipped: /usr/bin/python3 has no torch "
                "(apt-get install -y python3-torch)\n\n");
    python = false;
  }
  {
    // per algorithm: the learner, its baseline (a copy of its networks) and their samplers
    struct Compared {
      std::unique_ptr<spa::Learner> fast, torch_backend;
      std::unique_ptr<spa::ReferenceLearner> reference;
      spa::Rng fast_sample{3}, base_sample{3}, torch_sample{3};
    };
    spa::register_torch_backend();
    std::map<std::string, Compared> compared_of;
    const char* compared[] = {"maddpg", "spa-marl"};
    for (const char* algo : compared) {
      spa::LearnerConfig cfg;
      spa::apply_algo_preset(algo, cfg);
      spa::Rng init(2);
      Compared& c = compared_of[algo];
      c.fast = std::make_unique<spa::Learner>(cfg, kN, kObs, kAct, init);
      c.reference = std::make_unique<spa::ReferenceLearner>(*c.fast);
      cfg.backend = spa::Backend::kTorch;
      spa::Rng torch_init(2);
      c.torch_backend = std::make_unique<spa::Learner>(cfg, kN, kObs, kAct, torch_init);
    }
    const int fast_reps = std::max(100, updates / rounds), base_reps = std::max(100, updates / 4 / rounds);
    auto time_fast = [&](const std::string& algo) {
      Compared& c = compared_of.at(algo);
      return median_us(fast_reps, [&] { c.fast->update(buffer, c.fast_sample); });
    };
    std::vector<std::int64_t> idx;
    for (int r = 0; r < rounds; ++r) {
      std::map<std::string, Round> now;
      for (const char* algo : compared) {
        Compared& c = compared_of.at(algo);
        now[algo].fast = time_fast(algo);
        const int B = c.fast->config().batch_size;
        now[algo].base = median_us(base_reps, [&] {
          buffer.sample_indices(c.base_sample, B, idx);
          c.reference->update(buffer, idx);
        });
        now[algo].torch = median_us(base_reps, [&] { c.torch_backend->update(buffer, c.torch_sample); });
      }
      if (python) {
        std::map<std::string, double> before;
        for (const char* algo : compared) before[algo] = time_fast(algo);
        const auto py = python_reference(script, 300);
        for (const char* algo : compared) {
          const auto it = py.find(std::string(algo) + "_us");
          if (it == py.end()) continue;
          now[algo].py = it->second;
          now[algo].fast_around_py = 0.5 * (before[algo] + time_fast(algo));
        }
      }
      for (const char* algo : compared) rounds_of[algo].push_back(now[algo]);
    }
  }
  return rounds_of;
}

void print_update_table(const UpdateCosts& costs, const std::map<std::string, std::vector<Round>>& rounds_of,
                        int rounds) {
  auto us = costs.us;
  auto packed_us = costs.packed_us;
  // median and range over the rounds of f(round)
  struct Spread {
    double median = 0, lo = 0, hi = 0;
  };
  auto spread = [](const std::vector<Round>& rs, double (*f)(const Round&)) {
    std::vector<double> v;
    for (const Round& r : rs)
      if (f(r) > 0) v.push_back(f(r));
    if (v.empty()) return Spread{};
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    return Spread{median(v), *lo, *hi};
  };
  std::printf("%-10s %12s %13s %22s %13s %22s   (over %d rounds)\n", "update", "spa::learn us",
              "per-agent us", "ratio (range)", "python us", "ratio (range)", rounds);
  for (const char* algo : {"maddpg", "spa-marl", "matd3", "spa-matd3"}) {
    const auto it = rounds_of.find(algo);
    if (it == rounds_of.end()) {  // no baseline of matd3: its cost vs maddpg's
      std::printf("%-10s %12.1f %13s %22s %13s %22s   (%.2fx maddpg's)\n", algo, us[algo], "-", "-",
                  "-", "-", us[algo] / us["maddpg"]);
      continue;
    }
    const auto& rs = it->second;
    const Spread fast_us = spread(rs, [](const Round& r) { return r.fast; });
    const Spread base_us = spread(rs, [](const Round& r) { return r.base; });
    const Spread ratio = spread(rs, [](const Round& r) { return r.base / r.fast; });
    const Spread py_us = spread(rs, [](const Round& r) { return r.py; });
    const Spread py_ratio =
        spread(rs, [](const Round& r) { return r.py > 0 ? r.py / r.fast_around_py : 0.0; });
    std::printf("%-10s %12.1f %13.1f %7.2fx (%5.2f-%5.2f)", algo, fast_us.median, base_us.median,
                ratio.median, ratio.lo, ratio.hi);
    if (py_us.median > 0)
      std::printf(" %13.1f %7.2fx (%5.2f-%5.2f)\n", py_us.median, py_ratio.median, py_ratio.lo,
                  py_ratio.hi);
    else
      std::printf(" %13s %22s\n", "-", "-");
  }
  // learner.backend = torch: the same learner with its networks as batched torch::nn modules
  // (one baddbmm per layer for the 3 agents), autograd and torch::optim::Adam; timed in the
  // rounds above, beside the per-agent baseline and the native update
  std::printf("\n%-10s %12s %22s %22s   (learner.backend = torch, same rounds)\n", "update", "torch us",
              "per-agent / torch", "torch / native");
  for (const char* algo : {"maddpg", "spa-marl"}) {
    const auto it = rounds_of.find(algo);
    if (it == rounds_of.end()) continue;
    const auto& rs = it->second;
    const Spread torch_us = spread(rs, [](const Round& r) { return r.torch; });
    const Spread vs_base = spread(rs, [](const Round& r) { return r.base / r.torch; });
    const Spread vs_native = spread(rs, [](const Round& r) { return r.torch / r.fast; });
    std::printf("%-10s %12.1f %7.2fx (%5.2f-%5.2f) %7.2fx (%5.2f-%5.2f)\n", algo, torch_us.median, vs_base.median,
                vs_base.lo, vs_base.hi, vs_native.median, vs_native.lo, vs_native.hi);
  }
  std::printf("\nper seed-update, K seeds updated in turn in one process (a pack), us:\n");
  std::printf("%-10s %10s %10s %10s\n", "", "K = 1", "K = 3", "K = 6");
  for (const char* algo : {"maddpg", "spa-marl", "matd3", "spa-matd3"})
    std::printf("%-10s %10.1f %10.1f %10.1f\n", algo, packed_us[{algo, 1}], packed_us[{algo, 3}],
                packed_us[{algo, 6}]);
}

// the update of each algorithm, its per-agent LibTorch and Python baselines, and packs of K seeds
void update_figures(int updates, int rounds, bool skip_python) {
  spa::Rng rng(1);
  spa::ReplayBuffer buffer(10000, kN, kObs, kAct);
  fill_random(buffer, 10000, rng);
  const UpdateCosts costs = update_costs(buffer, updates);
  const auto rounds_of = baseline_rounds(buffer, updates, rounds, skip_python);
  print_update_table(costs, rounds_of, rounds);
}

// acting latency at batch 1, per seed of a pack
void acting_figures() {
  spa::LearnerConfig cfg;
  std::vector<std::unique_ptr<spa::Learner>> learners;
  for (int k = 0; k < 6; ++k) {
    spa::Rng init(2 + k);
    learners.push_back(std::make_unique<spa::Learner>(cfg, kN, kObs, kAct, init));
  }
  spa::AgentArray obs = spa::AgentArray::Random(kN, kObs), actions;
  std::printf("\nactor forward, all 3 agents at batch 1, us per seed:");
  for (int K : {1, 3, 6}) {
    const double act_us = median_us(5000, [&] {
      for (int k = 0; k < K; ++k) learners[k]->act(obs, actions);
    }) / K;
    std::printf("  K = %d: %.2f", K, act_us);
  }
  std::printf("\n");
}

// end-to-end training on the flocking env, mu = APF: one run, three in a row, a pack
void training_figures(int episodes) {
  spa::FlockingConfig env_cfg;
  spa::FlockingEnv env(env_cfg);
  spa::ApfPolicy apf(spa::ApfConfig{}, env_cfg);
  spa::LearnerConfig lc;
  const auto root = std::filesystem::temp_directory_path() / "spa_learn_benchmark_run";
  std::filesystem::remove_all(root);
  auto trainer_for = [&](std::uint64_t seed, const std::string& name) {
    spa::TrainConfig tc;
    tc.episodes = episodes;
    tc.seed = seed;
    const auto dir = root / name;
    std::filesystem::create_directories(dir);
    return std::make_unique<spa::Trainer>(lc, tc, env, apf, dir);
  };
  std::int64_t steps = 0, n_updates = 0;
  auto t0 = Clock::now();
  for (std::uint64_t seed : {0, 1, 2}) {
    const auto r = trainer_for(seed, "alone" + std::to_string(seed))->run();
    if (seed == 0) {
      const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
      std::printf("\ntraining spa-marl, default config, %d episodes, seed 0: %.1f s wall, %.1f "
                  "episodes/s, %lld env steps, %lld updates (%.1f us per env step)\n",
                  episodes, wall, episodes / wall, static_cast<long long>(r.env_steps),
                  static_cast<long long>(r.updates), wall * 1e6 / static_cast<double>(r.env_steps));
    }
    steps += r.env_steps;
    n_updates += r.updates;
  }
  const double sequential = std::chrono::duration<double>(Clock::now() - t0).count();
  std::vector<std::unique_ptr<spa::Trainer>> pack;
  std::vector<spa::Trainer*> runs;
  for (std::uint64_t seed : {0, 1, 2}) {
    pack.push_back(trainer_for(seed, "pack" + std::to_string(seed)));
    runs.push_back(pack.back().get());
  }
  t0 = Clock::now();
  spa::Trainer::run_pack(runs);
  const double packed = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf("seeds 0, 1, 2 (%lld env steps, %lld updates in all): one after another %.1f s, as a "
              "pack %.1f s (%.2fx)\n",
              static_cast<long long>(steps), static_cast<long long>(n_updates), sequential, packed,
              sequential / packed);
  for (std::uint64_t seed : {0, 1, 2}) {
    const auto a = root / ("alone" + std::to_string(seed)) / "metrics" / "train.csv";
    const auto b = root / ("pack" + std::to_string(seed)) / "metrics" / "train.csv";
    if (std::filesystem::file_size(a) != std::filesystem::file_size(b))
      std::printf("  seed %llu: the packed train.csv differs from the run alone\n",
                  static_cast<unsigned long long>(seed));
  }
  std::filesystem::remove_all(root);
}

}  // namespace

int main(int argc, char** argv) {
  int episodes = 2000, updates = 3000, rounds = 3;
  bool skip_python = false, skip_training = false, skip_isas = false, update_only = false;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--episodes" && k + 1 < argc) episodes = std::stoi(argv[++k]);
    else if (a == "--updates" && k + 1 < argc) updates = std::stoi(argv[++k]);
    else if (a == "--skip-python") skip_python = true;
    else if (a == "--skip-training") skip_training = true;
    else if (a == "--skip-isas") skip_isas = true;
    else if (a == "--update-only") update_only = true;
    else if (a == "--rounds" && k + 1 < argc) rounds = std::max(1, std::stoi(argv[++k]));
  }
  const double rss_at_start = peak_rss_mb();
  torch::set_num_threads(1);
  if (update_only) {
    update_only_figures(updates);
    return 0;
  }
  std::printf("spa::learn benchmark (1 thread, 3 agents, obs 15, act 2, MLP 3x64, batch 32), "
              "kernels %s\n\n", spa::cpu_isa_summary().c_str());
  memory_figures(rss_at_start);
  update_figures(updates, rounds, skip_python);
  acting_figures();
  if (!skip_training) training_figures(episodes);
  if (!skip_isas) isa_table(updates);
  return 0;
}
