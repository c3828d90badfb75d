#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <tuple>
#include <vector>

#include <torch/torch.h>

#include "spa/nn/cpu_isa.hpp"
#include "spa/nn/flat_adam.hpp"

TEST_CASE("flat adam: matches torch::optim::Adam", "[flat_adam]") {
  torch::manual_seed(3);
  auto p = torch::randn({50});
  auto torch_p = p.clone().requires_grad_(true);
  torch::optim::Adam opt({torch_p}, torch::optim::AdamOptions(1e-3));
  spa::FlatAdam flat(50, {1e-3, 0.9, 0.999, 1e-8});
  for (int step = 0; step < 5; ++step) {
    auto g = torch::randn({50}) * (step + 1);
    opt.zero_grad();
    torch_p.mutable_grad() = g.clone();
    opt.step();
    flat.step(p.data_ptr<float>(), g.data_ptr<float>());
  }
  CHECK(torch::allclose(p, torch_p.detach(), 1e-6, 1e-7));
  CHECK(flat.steps() == 5);
}

TEST_CASE("flat adam: soft update and per-agent clipping", "[flat_adam]") {
  std::vector<float> target = {0, 0, 10}, online = {1, -1, 0};
  spa::soft_update(target.data(), online.data(), 3, 0.25);
  CHECK(target[0] == Approx(0.25));
  CHECK(target[1] == Approx(-0.25));
  CHECK(target[2] == Approx(7.5));

  // two agents, one segment of 2 floats each: agent 0 has norm 5, agent 1 norm 0.5
  std::vector<float> g = {3, 4, 0.3f, 0.4f};
  CHECK(spa::mean_grad_norm_per_agent(g.data(), {{0, 2}}, 2) == Approx(2.75));
  const double mean = spa::clip_grad_norm_per_agent(g.data(), {{0, 2}}, 2, 1.0);
  CHECK(mean == Approx(2.75));
  CHECK(g[0] == Approx(0.6).epsilon(1e-5));
  CHECK(g[1] == Approx(0.8).epsilon(1e-5));
  CHECK(g[2] == Approx(0.3));
}

TEST_CASE("flat adam: gradient norms over long segments, several segments per agent", "[flat_adam]") {
  // agent a owns [offset + a * per_agent, + per_agent) of each segment: 2 agents, 2 segments
  const std::vector<spa::AgentSegment> segs = {{0, 21}, {42, 5}};
  std::vector<float> g(52, 0.0f);
  for (int e = 0; e < 21; ++e) g[e] = 1.0f;         // agent 0, segment 0: 21 ones
  for (int e = 0; e < 5; ++e) g[42 + e] = 2.0f;     // agent 0, segment 1: 5 twos
  for (int e = 0; e < 21; ++e) g[21 + e] = 0.0f;    // agent 1: zero, then one 3
  g[47] = 3.0f;
  // agent 0: sqrt(21 + 20) ; agent 1: 3
  CHECK(spa::mean_grad_norm_per_agent(g.data(), segs, 2) == Approx((std::sqrt(41.0) + 3.0) / 2));
}

TEST_CASE("flat adam: every build gives the bits of the fused float statement", "[flat_adam]") {
  // the multiply-adds GCC fused in the AVX-512 build that trained the runs of record (Zen 5),
  // written with glibc's fmaf (exact): each build the CPU runs, and the one FlatAdam dispatches
  // to, must give these bits, so those runs come back from their seeds on any CPU
  const int n = 1003;  // a vector tail too
  std::vector<float> p0(n), g(n);
  for (int k = 0; k < n; ++k) {
    p0[k] = std::sin(0.1f * static_cast<float>(k));
    g[k] = std::cos(0.37f * static_cast<float>(k)) * (1.0f + static_cast<float>(k % 7));
  }
  const float b1 = 0.9f, b2 = 0.999f, one_minus_b1 = static_cast<float>(1.0 - 0.9),
              one_minus_b2 = static_cast<float>(1.0 - 0.999), eps = 1e-8f;
  auto want = p0;
  std::vector<float> m(n, 0.0f), v(n, 0.0f);
  for (int t = 1; t <= 3; ++t) {
    const double bc1 = 1.0 - std::pow(0.9, t), bc2 = 1.0 - std::pow(0.999, t);
    const float inv_sqrt_bc2 = static_cast<float>(1.0 / std::sqrt(bc2));
    const float step = static_cast<float>(1e-3 / bc1);
    for (int k = 0; k < n; ++k) {
      m[k] = std::fmaf(b1, m[k], one_minus_b1 * g[k]);
      v[k] = std::fmaf(b2, v[k], one_minus_b2 * g[k] * g[k]);
      want[k] -= step * m[k] / std::fmaf(std::sqrt(v[k]), inv_sqrt_bc2, eps);
    }
  }
  auto dispatched = p0;
  spa::FlatAdam adam(n, {1e-3, 0.9, 0.999, 1e-8});
  for (int t = 1; t <= 3; ++t) adam.step(dispatched.data(), g.data());
  for (int k = 0; k < n; ++k) REQUIRE(std::memcmp(&dispatched[k], &want[k], sizeof(float)) == 0);

  using Adam = void (*)(float*, const float*, float*, float*, std::int64_t, float, float, float,
                        float, float, float, float);
  using Soft = void (*)(float*, const float*, std::int64_t, float);
  const std::vector<std::tuple<spa::CpuIsa, Adam, Soft>> builds = {
      {spa::CpuIsa::kAvx512, spa::detail::adam_avx512, spa::detail::soft_update_avx512},
      {spa::CpuIsa::kAvx2, spa::detail::adam_avx2, spa::detail::soft_update_avx2},
      {spa::CpuIsa::kBaseline, spa::detail::adam_baseline, spa::detail::soft_update_baseline}};
  std::vector<float> want_target = g;
  for (int k = 0; k < n; ++k)
    want_target[k] = std::fmaf(0.01f, want[k] - want_target[k], want_target[k]);
  for (const auto& [isa, adam_build, soft_build] : builds) {
    if (!spa::cpu_has(isa)) continue;
    INFO("build " << spa::cpu_isa_name(isa));
    auto p = p0;
    std::vector<float> bm(n, 0.0f), bv(n, 0.0f);
    for (int t = 1; t <= 3; ++t) {
      const double bc1 = 1.0 - std::pow(0.9, t), bc2 = 1.0 - std::pow(0.999, t);
      adam_build(p.data(), g.data(), bm.data(), bv.data(), n, b1, b2, one_minus_b1, one_minus_b2,
                 static_cast<float>(1.0 / std::sqrt(bc2)), eps, static_cast<float>(1e-3 / bc1));
    }
    for (int k = 0; k < n; ++k) REQUIRE(std::memcmp(&p[k], &want[k], sizeof(float)) == 0);
    auto target = g;
    soft_build(target.data(), p.data(), n, 0.01f);
    for (int k = 0; k < n; ++k)
      REQUIRE(std::memcmp(&target[k], &want_target[k], sizeof(float)) == 0);
  }
  auto target = g;
  spa::soft_update(target.data(), want.data(), n, 0.01);
  for (int k = 0; k < n; ++k) REQUIRE(std::memcmp(&target[k], &want_target[k], sizeof(float)) == 0);
}
