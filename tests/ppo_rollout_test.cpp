// PPO's rollout computations by hand (libspa/learn/ppo_rollout.cpp): GAE with terminal and
// truncated steps, the advantages' normalisation, MAPPO's value normaliser.

#include <catch2/catch.hpp>

#include "spa/learn/ppo_rollout.hpp"

TEST_CASE("ppo rollout: GAE by hand, a terminal step bootstraps nothing, a truncated one V(final obs)", "[ppo]") {
  spa::PpoRollout r;
  r.resize(/*T=*/3, /*B=*/2, /*n=*/1, /*O=*/1, /*A=*/1, 0);
  // both envs: rewards 1, 2, 3 and values 0.5, 1, 1.5, then 2 after the last step
  for (int t = 0; t < 3; ++t)
    for (int b = 0; b < 2; ++b) {
      r.reward[r.at(t, b, 0)] = static_cast<float>(t + 1);
      r.value[r.at(t, b, 0)] = 0.5f * static_cast<float>(t + 1);
    }
  r.value[r.at(3, 0, 0)] = r.value[r.at(3, 1, 0)] = 2.0f;
  // env 1: truncated at step 0 (its last observation worth 4), terminal at step 2
  r.truncated[0 * 2 + 1] = 1;
  r.final_value[r.at(0, 1, 0)] = 4.0f;
  r.terminated[2 * 2 + 1] = 1;
  spa::compute_gae(r, /*gamma=*/0.5, /*lambda=*/0.5);
  // env 0, no end: delta = 2.5, 1.75, 1.0; A2 = 2.5, A1 = 1.75 + 0.25 A2, A0 = 1 + 0.25 A1
  CHECK(r.advantage[r.at(2, 0, 0)] == Approx(2.5));
  CHECK(r.advantage[r.at(1, 0, 0)] == Approx(2.375));
  CHECK(r.advantage[r.at(0, 0, 0)] == Approx(1.59375));
  CHECK(r.ret[r.at(0, 0, 0)] == Approx(2.09375));
  CHECK(r.ret[r.at(2, 0, 0)] == Approx(4.0));
  // env 1: step 2 terminal, delta = 3 - 1.5; step 1 continues into it; step 0 truncated:
  // delta = 1 + 0.5 * 4 - 0.5, nothing of step 1 (another episode's) carried back
  CHECK(r.advantage[r.at(2, 1, 0)] == Approx(1.5));
  CHECK(r.advantage[r.at(1, 1, 0)] == Approx(2.125));
  CHECK(r.advantage[r.at(0, 1, 0)] == Approx(2.5));
  CHECK(r.ret[r.at(0, 1, 0)] == Approx(3.0));
}

TEST_CASE("ppo rollout: the advantages normalised over the whole rollout", "[ppo]") {
  spa::PpoRollout r;
  r.resize(3, 1, 1, 1, 1, 0);
  r.advantage = {1.0f, 2.0f, 3.0f};
  spa::normalise_advantages(r);
  // mean 2, the unbiased std 1
  CHECK(r.advantage[0] == Approx(-1.0 / (1.0 + 1e-5)));
  CHECK(r.advantage[1] == Approx(0.0).margin(1e-7));
  CHECK(r.advantage[2] == Approx(1.0 / (1.0 + 1e-5)));
}

TEST_CASE("ppo rollout: MAPPO's ValueNorm by hand", "[ppo]") {
  spa::ValueNorm v;
  const float first[] = {1.0f, 3.0f};
  v.update(first, 2);
  // debiased: the mean 2 and mean square 5 of the batch, so var 1
  CHECK(v.mean() == Approx(2.0));
  CHECK(v.var() == Approx(1.0));
  CHECK(v.normalise(4.0f) == Approx(2.0));
  CHECK(v.denormalise(-1.0f) == Approx(1.0));
  // a second batch of one value 10 weighs (almost) as much as the first: (2 beta + 10) / (beta + 1)
  const float second[] = {10.0f};
  v.update(second, 1);
  const double beta = spa::ValueNorm::kBeta;
  CHECK(v.mean() == Approx((2 * beta + 10) / (beta + 1)));
  // a constant batch has var 0: floored at 1e-2
  spa::ValueNorm c;
  const float flat[] = {5.0f, 5.0f, 5.0f};
  c.update(flat, 3);
  CHECK(c.var() == Approx(1e-2));
  // a strided update reads every n-th value (one agent of a per-agent value)
  spa::ValueNorm s;
  const float interleaved[] = {1.0f, 100.0f, 3.0f, 100.0f};
  s.update(interleaved, 2, 2);
  CHECK(s.mean() == Approx(2.0));
  CHECK_THROWS_WITH(s.set_state({1.0, 2.0}), Catch::Contains("3 finite numbers"));
}
