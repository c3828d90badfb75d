#include <catch2/catch.hpp>

#include "spa/nn/parameters.hpp"

using spa::nn::Parameters;

TEST_CASE("parameters: named tensors end to end, group blocks, segments", "[parameters]") {
  Parameters p(3);
  CHECK(p.add("a.weight", 2, 4) == 0);
  CHECK(p.add("a.bias", 1, 4) == 1);
  REQUIRE(p.size() == 3 * 8 + 3 * 4);
  CHECK(p.tensor("a.bias").offset == 24);
  // group g's block of tensor k starts at offset + g * rows * cols
  CHECK(p.value(0, 2) - p.values() == 16);
  CHECK(p.value(1, 1) - p.values() == 28);
  CHECK(p.grad(1, 2) - p.grads() == 32);
  const auto seg = p.segments();
  REQUIRE(seg.size() == 2);
  CHECK(seg[1].offset == 24);
  CHECK(seg[1].per_agent == 4);
  for (std::int64_t k = 0; k < p.size(); ++k) CHECK(p.values()[k] == 0.0f);
}

TEST_CASE("parameters: bad names and shapes are refused by name", "[parameters]") {
  Parameters p(2);
  p.add("w", 2, 2);
  CHECK_THROWS_WITH(p.add("w", 1, 1), Catch::Contains("'w'") && Catch::Contains("exists"));
  CHECK_THROWS_WITH(p.add("z", 0, 3), Catch::Contains("'z'") && Catch::Contains("[0, 3]"));
  CHECK_THROWS_WITH(p.tensor("q"), Catch::Contains("'q'") && Catch::Contains("there are: w"));
  Parameters other(2);
  other.add("w", 2, 3);
  CHECK_THROWS(p.copy_values_from(other));
  Parameters same(2);
  same.add("w", 2, 2);
  same.values()[5] = 4.0f;
  p.copy_values_from(same);
  CHECK(p.values()[5] == 4.0f);
}

TEST_CASE("parameters: a shared network's summed gradients become the agents' mean", "[parameters]") {
  Parameters shared(1), per_agent(3);
  shared.add("w", 1, 2);
  per_agent.add("w", 1, 2);
  for (Parameters* p : {&shared, &per_agent})
    for (std::int64_t k = 0; k < p->size(); ++k) p->grads()[k] = 6.0f;
  shared.average_shared_grads(3);     // one group for 3 agents: 6 / 3
  per_agent.average_shared_grads(3);  // each agent its own group: unchanged
  for (std::int64_t k = 0; k < shared.size(); ++k) CHECK(shared.grads()[k] == 2.0f);
  for (std::int64_t k = 0; k < per_agent.size(); ++k) CHECK(per_agent.grads()[k] == 6.0f);
  shared.average_shared_grads(1);  // one agent: its own gradient
  CHECK(shared.grads()[0] == 2.0f);
}
