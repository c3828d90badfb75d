#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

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

TEST_CASE("experiment: a run's n-rules follow another env.num_agents, its own choices stay",
          "[experiment]") {
  // a run at n = 6: spawn radius n/2, d_arr n, th_f n/2, APF d_arr and beta_nav = 1/d_arr, all
  // recorded resolved; its spawn radius given by hand
  spa::ExperimentConfig run = spa::load_experiment(std::nullopt, {"env.num_agents=6", "env.spawn_radius=4"});
  REQUIRE(*run.env.arrival_distance == 6.0);
  REQUIRE(*run.apf.beta_nav == Approx(1.0 / 6.0));
  const spa::ExperimentConfig back = spa::with_n_rules_restored(run);
  CHECK_FALSE(back.env.arrival_distance.has_value());
  CHECK_FALSE(back.env.flock_threshold.has_value());
  CHECK_FALSE(back.apf.arrival_distance.has_value());
  CHECK_FALSE(back.apf.beta_nav.has_value());
  CHECK_FALSE(back.boids.arrival_distance.has_value());
  CHECK(*back.env.spawn_radius == 4.0);  // not the rule's 3: kept
  // evaluated at n = 12 the rules give 12's values; at n = 6 the run's own, exactly
  const auto at12 = spa::load_experiment(std::nullopt, {"env.num_agents=12"}, {}, back);
  CHECK(*at12.env.arrival_distance == 12.0);
  CHECK(*at12.env.flock_threshold == 6.0);
  CHECK(*at12.apf.beta_nav == Approx(1.0 / 12.0));
  CHECK(*at12.env.spawn_radius == 4.0);
  CHECK(*at12.env.map_size == 36.0);
  // and a run whose lengths all follow n, at n = 48, beyond env.area_scaling_from = 24: the map
  // too grows like sqrt(n / 24)
  const auto auto6 = spa::with_n_rules_restored(spa::load_experiment(std::nullopt, {"env.num_agents=6"}));
  CHECK_FALSE(auto6.env.map_size.has_value());
  const auto at48 = spa::load_experiment(std::nullopt, {"env.num_agents=48"}, {}, auto6);
  CHECK(*at48.env.map_size == Approx(36.0 * std::sqrt(2.0)));
  CHECK(*at48.env.arrival_distance == Approx(24.0 * std::sqrt(2.0)));
  const auto at6 = spa::load_experiment(std::nullopt, {}, {}, back);
  CHECK(*at6.env.arrival_distance == *run.env.arrival_distance);
  CHECK(*at6.apf.beta_nav == *run.apf.beta_nav);
  // a d_arr chosen by hand keeps the APF's and boids' values too
  run = spa::load_experiment(std::nullopt, {"env.num_agents=6", "env.arrival_distance=5"});
  const auto kept = spa::with_n_rules_restored(run);
  CHECK(*kept.env.arrival_distance == 5.0);
  CHECK(kept.apf.arrival_distance.has_value());
}
