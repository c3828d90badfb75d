#include <catch2/catch.hpp>

#include <algorithm>

#include "experiment/experiment.hpp"
#include "learn/learn_config.hpp"

TEST_CASE("experiment: the policies by name are the priors, then still and crash", "[experiment]") {
  const auto& priors = spa::prior_names();
  const auto& policies = spa::policy_names();
  REQUIRE(policies.size() == priors.size() + 2);
  CHECK(std::equal(priors.begin(), priors.end(), policies.begin()));
  CHECK(policies[priors.size()] == "still");
  CHECK(policies[priors.size() + 1] == "crash");
  CHECK(spa::policy_list() == "apf, boids, olfati-saber, still or crash");
}

TEST_CASE("experiment: make_policy builds every name it lists, and names them for another", "[experiment]") {
  const spa::ExperimentConfig c = spa::load_experiment(std::nullopt, {});
  for (const auto& name : spa::policy_names()) {
    const auto policy = spa::make_policy(name, c);
    REQUIRE(policy != nullptr);
    CHECK(policy->name() == name);
  }
  CHECK_THROWS_WITH(spa::make_policy("bogus", c),
                    "invalid policy = bogus: expected apf, boids, olfati-saber, still or crash");
}
