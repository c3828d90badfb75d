#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "spa/flocking/flocking_env.hpp"
#include "spa/flocking/flocking_spec.hpp"

TEST_CASE("outcome names are the ones the CSV files and the docs use") {
  CHECK(std::string(spa::outcome_name(spa::Outcome::kRunning)) == "running");
  CHECK(std::string(spa::outcome_name(spa::Outcome::kSuccess)) == "success");
  CHECK(std::string(spa::outcome_name(spa::Outcome::kCollision)) == "collision");
  CHECK(std::string(spa::outcome_name(spa::Outcome::kCrossing)) == "crossing");
  CHECK(std::string(spa::outcome_name(spa::Outcome::kTimeout)) == "timeout");
}

TEST_CASE("the flocking spec: its outcome codes, terms, info and the paper's seven metrics in table order") {
  const spa::EpisodeSpec& s = spa::flocking_episode_spec();
  REQUIRE_NOTHROW(s.validate());
  // the codes are the enum's: train.csv, episodes.csv and the Python module's arrays use them
  CHECK(s.outcomes == std::vector<std::string>{"running", "success", "collision", "crossing", "timeout"});
  CHECK(s.success_outcome == 1);
  CHECK(s.reward_terms == std::vector<std::string>{"trans", "flock", "col", "cross", "step", "stab"});
  REQUIRE(s.info.size() == 2);
  CHECK(s.info[spa::kInfoFlockDistance].name == "flock_distance");
  CHECK(s.info[spa::kInfoFlockDistance].reduce == spa::InfoSpec::Reduce::kMeanOverAgentSteps);
  CHECK(s.info[spa::kInfoForce].name == "force");
  CHECK(s.info[spa::kInfoForce].reduce == spa::InfoSpec::Reduce::kSumOverAgentSteps);
  CHECK(s.metric_names() == std::vector<std::string>{"success_rate", "collision_rate", "crossing_rate",
                                                     "reward", "flock_distance", "time_steps", "force"});
  using Of = spa::MetricSpec::Of;
  CHECK((s.metrics[0].of == Of::kOutcomeRate && s.metrics[0].index == 1));
  CHECK((s.metrics[1].of == Of::kOutcomeRate && s.metrics[1].index == 2));
  CHECK((s.metrics[2].of == Of::kOutcomeRate && s.metrics[2].index == 3));
  CHECK(s.metrics[3].of == Of::kReturn);
  CHECK((s.metrics[4].of == Of::kInfo && s.metrics[4].index == spa::kInfoFlockDistance));
  CHECK(s.metrics[5].of == Of::kLength);
  CHECK((s.metrics[6].of == Of::kInfo && s.metrics[6].index == spa::kInfoForce));
  CHECK(&spa::FlockingEnv().episode_spec() == &s);
}
