#include <catch2/catch.hpp>

#include "learn/behaviour_cloning.hpp"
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
