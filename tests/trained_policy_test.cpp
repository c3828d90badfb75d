#include <catch2/catch.hpp>

#include "learn/learner.hpp"
#include "learn/trained_policy.hpp"

TEST_CASE("trained policy: acts like the actors, clones are independent", "[trained_policy]") {
  spa::LearnerConfig cfg;
  spa::Rng init(5);
  spa::Learner L(cfg, 3, 15, 2, init);
  spa::ActorWeights w;
  w.num_agents = 3;
  w.obs_dim = 15;
  w.act_dim = 2;
  w.hidden = cfg.actor_hidden;
  const float* p = L.actor()->flat().data_ptr<float>();
  w.params.assign(p, p + L.actor()->flat().numel());
  spa::ActorPolicy policy(w, "test");
  CHECK(policy.name() == "test");
  spa::AgentArray obs = spa::AgentArray::Random(3, 15), a, b, c;
  policy.act(obs, a);
  L.act(obs, b);
  CHECK(a.isApprox(b, 1e-6));
  auto copy = policy.clone();
  copy->act(obs, c);
  CHECK((a == c).all());
  CHECK_THROWS_AS(policy.act(spa::AgentArray::Zero(3, 14), a), std::invalid_argument);
  w.params.pop_back();
  CHECK_THROWS_AS(spa::ActorPolicy(w, "short"), std::invalid_argument);
}
