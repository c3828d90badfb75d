#include <catch2/catch.hpp>

#include "spa/learn/behaviour_cloning.hpp"
#include "spa/learn_torch/torch_backend.hpp"
#include "learn_test_support.hpp"
#include "nn_torch.hpp"

TEST_CASE("behaviour cloning: regression on mu's data reaches a low loss", "[behaviour_cloning]") {
  spa::test::PointFlockEnv env(3, 20);
  spa::test::SteerToTarget mu;
  const int O = env.observation_spec().dim();
  spa::ReplayBuffer buffer(4000, 3, O, 2);
  spa::AgentArray obs, mu_obs, mu_next;
  for (std::uint64_t seed = 0; buffer.size() < 3000; ++seed) {
    obs = env.reset(seed);
    mu.act(obs, mu_obs);
    for (bool done = false; !done;) {
      const auto& r = env.step(mu_obs);
      mu.act(r.observations, mu_next);
      buffer.add(obs, mu_obs, r.rewards, r.observations, mu_obs, mu_next, r.terminated, r.truncated);
      obs = r.observations;
      mu_obs = mu_next;
      done = r.terminated || r.truncated;
    }
  }
  spa::LearnerConfig cfg;
  spa::apply_algo_preset("bc", cfg);
  cfg.angle_component = 1;  // the stand-in's actions are (thrust, angle)
  cfg.actor_hidden = {64, 64};
  spa::Rng init(1), sample(2);
  spa::BehaviourCloning bc(cfg, 3, O, 2, init);
  double first = 0, last = 0;
  for (int it = 0; it < 3000; ++it) {
    const double loss = bc.update(buffer, sample);
    if (it < 50) first += loss / 50;
    if (it >= 2950) last += loss / 50;
  }
  INFO("first " << first << ", last " << last);
  CHECK(first > 0.2);
  CHECK(last < 0.05);
}

TEST_CASE("behaviour cloning: the angle distance wraps", "[behaviour_cloning]") {
  // one agent, mu's angle -0.95: an actor at +0.95 is 0.1 away, not 1.9
  spa::LearnerConfig cfg;
  spa::apply_algo_preset("bc", cfg);
  cfg.angle_component = 1;  // the stand-in's actions are (thrust, angle)
  cfg.actor_hidden = {1};
  cfg.batch_size = 1;
  cfg.warmup_transitions = 1;
  spa::Rng init(1);
  spa::BehaviourCloning bc(cfg, 1, 1, 2, init);
  {
    torch::NoGradGuard ng;
    spa::test::values(bc.actor()).zero_();
    spa::test::bias(bc.actor(), 1)[0][0][1].fill_(std::atanh(0.95));
  }
  spa::ReplayBuffer b(1, 1, 1, 2);
  spa::AgentArray o = spa::AgentArray::Zero(1, 1), mu(1, 2);
  mu << 0.0, -0.95;
  b.add(o, mu, Eigen::ArrayXd::Zero(1), o, mu, mu, false, false);
  CHECK(bc.update(b, std::vector<std::int64_t>{0}) == Approx(0.01).epsilon(1e-4));
}

TEST_CASE("behaviour cloning: under the set network one actor fits every agent's data, averaged",
          "[behaviour_cloning][set]") {
  // three agents with the same rows give the one shared actor the gradient of one agent: it
  // steps as a one-agent BC from the same weights does
  spa::LearnerConfig cfg;
  spa::apply_algo_preset("bc", cfg);
  cfg.actor_hidden = {8};
  cfg.batch_size = 4;
  cfg.angle_component = -1;
  spa::ReplayBuffer three(8, 3, 2, 2), one(8, 1, 2, 2);
  spa::Rng data(5);
  for (int t = 0; t < 8; ++t) {
    spa::AgentArray o(1, 2), a(1, 2);
    for (Eigen::Index e = 0; e < 2; ++e) o.data()[e] = data.uniform(-1, 1), a.data()[e] = data.uniform(-1, 1);
    const spa::AgentArray o3 = o.replicate(3, 1), a3 = a.replicate(3, 1);
    three.add(o3, a3, Eigen::ArrayXd::Zero(3), o3, a3, a3, false, false);
    one.add(o, a, Eigen::ArrayXd::Zero(1), o, a, a, false, false);
  }
  spa::LearnerConfig shared = cfg;
  shared.network = spa::NetworkKind::kSet;
  spa::Rng init_a(1), init_b(1);
  spa::BehaviourCloning set_bc(shared, 3, 2, 2, init_a), single(cfg, 1, 2, 2, init_b);
  REQUIRE(set_bc.actor().params().groups() == 1);
  REQUIRE(torch::equal(spa::test::values(set_bc.actor()), spa::test::values(single.actor())));
  const std::vector<std::int64_t> idx3 = {0, 3, 5, 7, 0, 3, 5, 7, 0, 3, 5, 7}, idx1 = {0, 3, 5, 7};
  for (int step = 0; step < 3; ++step) CHECK(set_bc.update(three, idx3) == Approx(single.update(one, idx1)));
  CHECK(torch::allclose(spa::test::values(set_bc.actor()), spa::test::values(single.actor()), 1e-5, 1e-6));
}

TEST_CASE("behaviour cloning: the native and the torch backend agree over 20 updates", "[behaviour_cloning][torch]") {
  spa::register_torch_backend();
  const int n = 3, O = 4, A = 2;
  spa::ReplayBuffer buffer(64, n, O, A);
  spa::Rng data(6);
  for (int t = 0; t < 64; ++t) {
    spa::AgentArray o(n, O), a(n, A);
    for (Eigen::Index e = 0; e < o.size(); ++e) o.data()[e] = data.uniform(-1, 1);
    for (Eigen::Index e = 0; e < a.size(); ++e) a.data()[e] = data.uniform(-1, 1);
    buffer.add(o, a, Eigen::ArrayXd::Zero(n), o, a, a, false, false);
  }
  for (auto network : {spa::NetworkKind::kMlp, spa::NetworkKind::kSet}) {
    spa::LearnerConfig cfg;
    spa::apply_algo_preset("bc", cfg);
    cfg.network = network;
    cfg.angle_component = 1;
    cfg.actor_hidden = {16, 16};
    cfg.batch_size = 8;
    cfg.warmup_transitions = 8;
    cfg.buffer_capacity = 64;
    spa::Rng init_native(1), init_torch(1), sample_native(2), sample_torch(2);
    spa::BehaviourCloning native(cfg, n, O, A, init_native);
    cfg.backend = spa::Backend::kTorch;
    spa::BehaviourCloning torch_bc(cfg, n, O, A, init_torch);
    for (int step = 0; step < 20; ++step)
      CHECK(torch_bc.update(buffer, sample_torch) == Approx(native.update(buffer, sample_native)).epsilon(1e-5));
    const auto a = spa::test::values(native.actor()), b = spa::test::values(torch_bc.actor());
    CHECK(((a - b).norm() / a.norm()).item<double>() < 1e-5);
  }
}
