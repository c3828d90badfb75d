// The algorithm registry (libspa/learn/algorithm_registry.cpp): the built-in names and kinds, the
// fields each leaves unread, registering from outside, and the refusals.

#include <catch2/catch.hpp>

#include <algorithm>

#include "spa/learn/algorithm_registry.hpp"
#include "spa/learn/learn_config.hpp"

TEST_CASE("algorithm registry: the built-in algorithms, their families and kinds of run", "[registry]") {
  const auto names = spa::algorithm_names();
  for (const char* name : {"maddpg", "spa-marl", "spa-marl-actor", "spa-marl-critic", "naive-spa", "matd3",
                           "spa-matd3", "bc", "mappo", "ippo", "custom"})
    CHECK(std::find(names.begin(), names.end(), name) != names.end());
  CHECK(spa::algorithm_entry("mappo").kind == spa::RunKind::kOnPolicy);
  CHECK(spa::algorithm_entry("mappo").value_input == spa::ValueInput::kJoint);
  CHECK(spa::algorithm_entry("ippo").value_input == spa::ValueInput::kOwn);
  CHECK(spa::algorithm_entry("bc").kind == spa::RunKind::kBehaviourCloning);
  CHECK(spa::algorithm_entry("spa-marl").kind == spa::RunKind::kOffPolicy);
  CHECK(spa::algorithm_names("ppo") == std::vector<std::string>{"mappo", "ippo"});
  CHECK(spa::algorithm_names(spa::RunKind::kBehaviourCloning) == std::vector<std::string>{"bc"});
  // the DDPG presets the learner tests cover are the ddpg family's with flags
  const auto rl = spa::rl_preset_names();
  CHECK(std::find(rl.begin(), rl.end(), "mappo") == rl.end());
  CHECK(std::find(rl.begin(), rl.end(), "custom") == rl.end());
  CHECK(rl.size() == 7);
  CHECK_THROWS_WITH(spa::algorithm_entry("ppo"), Catch::Contains("invalid learner.algo = \"ppo\"") &&
                                                      Catch::Contains("mappo") && Catch::Contains("maddpg"));
}

TEST_CASE("algorithm registry: the fields an algorithm never reads", "[registry]") {
  const std::vector<std::string> set = {"learner.tau", "ppo.epochs", "learner.network", "train.bc_episodes",
                                        "train.episodes", "learner.policy_delay", "train.prior"};
  CHECK(spa::unread_fields(spa::algorithm_entry("mappo"), set) ==
        std::vector<std::string>{"learner.tau", "train.bc_episodes", "learner.policy_delay", "train.prior"});
  CHECK(spa::unread_fields(spa::algorithm_entry("maddpg"), set) ==
        std::vector<std::string>{"ppo.epochs", "train.bc_episodes", "learner.policy_delay"});
  CHECK(spa::unread_fields(spa::algorithm_entry("matd3"), set) == std::vector<std::string>{"ppo.epochs", "train.bc_episodes"});
  CHECK(spa::unread_fields(spa::algorithm_entry("bc"), set) ==
        std::vector<std::string>{"learner.tau", "ppo.epochs", "train.episodes", "learner.policy_delay"});
}

TEST_CASE("algorithm registry: an entry registered from outside, and the refusals", "[registry]") {
  spa::AlgorithmEntry e;
  e.name = "registry-test-ppo-variant";
  e.family = "ppo";
  e.kind = spa::RunKind::kOnPolicy;
  e.value_input = spa::ValueInput::kOwn;
  e.summary = "another preset of the PPO family";
  spa::register_algorithm(e);
  CHECK(spa::has_algorithm("registry-test-ppo-variant"));
  spa::LearnerConfig lc;
  spa::apply_algo_preset("registry-test-ppo-variant", lc);
  CHECK_NOTHROW(lc.validate());
  CHECK(spa::run_kind(lc) == spa::RunKind::kOnPolicy);
  CHECK_THROWS_WITH(spa::register_algorithm(e), Catch::Contains("registered already"));
  spa::AlgorithmEntry outside;
  outside.name = "registry-test-outside";
  outside.family = "evolution";
  CHECK_THROWS_WITH(spa::register_algorithm(outside), Catch::Contains("needs a make_run"));
  spa::AlgorithmEntry nameless;
  CHECK_THROWS_WITH(spa::register_algorithm(nameless), Catch::Contains("needs a name"));
}
