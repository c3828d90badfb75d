#include <catch2/catch.hpp>

#include <cmath>

#include <torch/torch.h>

#include "learn/flat_adam.hpp"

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
