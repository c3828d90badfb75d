#include <catch2/catch.hpp>

#include <string>

#include "spa/core/types.hpp"

namespace {

/// A second env's spec, not the flocking one: two outcomes besides running, one info column.
spa::EpisodeSpec small_spec() {
  spa::EpisodeSpec s;
  s.outcomes = {"running", "reached", "lost"};
  s.success_outcome = 1;
  s.info = {{"energy", spa::InfoSpec::Reduce::kSumOverAgentSteps}};
  using Of = spa::MetricSpec::Of;
  s.metrics = {{"reach_rate", Of::kOutcomeRate, 1}, {"reward", Of::kReturn, 0},
               {"steps", Of::kLength, 0}, {"energy", Of::kInfo, 0}};
  return s;
}

}  // namespace

TEST_CASE("an env's episode spec names its outcomes and metrics") {
  const spa::EpisodeSpec s = small_spec();
  REQUIRE_NOTHROW(s.validate());
  CHECK(s.outcome_name(0) == "running");
  CHECK(s.outcome_name(2) == "lost");
  CHECK_THROWS_WITH(s.outcome_name(3), Catch::Contains("outcome code 3") && Catch::Contains("3 outcomes"));
  CHECK_THROWS_AS(s.outcome_name(-1), std::out_of_range);
  CHECK(s.metric_names() == std::vector<std::string>{"reach_rate", "reward", "steps", "energy"});
}

TEST_CASE("an episode spec that does not hold together is refused, naming the problem") {
  spa::EpisodeSpec s = small_spec();
  SECTION("no outcomes") {
    s = spa::EpisodeSpec{};
    CHECK_THROWS_WITH(s.validate(), Catch::Contains("no outcomes"));
  }
  SECTION("a repeated outcome") {
    s.outcomes.push_back("lost");
    CHECK_THROWS_WITH(s.validate(), Catch::Contains("outcome \"lost\" appears twice"));
  }
  SECTION("a repeated metric") {
    s.metrics.push_back({"reward", spa::MetricSpec::Of::kLength, 0});
    CHECK_THROWS_WITH(s.validate(), Catch::Contains("metric \"reward\" appears twice"));
  }
  SECTION("an empty info name") {
    s.info.push_back({"", spa::InfoSpec::Reduce::kMeanOverAgentSteps});
    CHECK_THROWS_WITH(s.validate(), Catch::Contains("empty info column name"));
  }
  SECTION("success is the running state") {
    s.success_outcome = 0;
    CHECK_THROWS_WITH(s.validate(), Catch::Contains("success_outcome = 0") && Catch::Contains("[1, 2]"));
  }
  SECTION("success past the outcomes") {
    s.success_outcome = 3;
    CHECK_THROWS_WITH(s.validate(), Catch::Contains("success_outcome = 3"));
  }
  SECTION("success below -1") {
    s.success_outcome = -2;
    CHECK_THROWS_WITH(s.validate(), Catch::Contains("success_outcome = -2"));
  }
  SECTION("an empty outcome name") {
    s.outcomes[1] = "";
    CHECK_THROWS_WITH(s.validate(), Catch::Contains("empty outcome name"));
  }
  SECTION("a repeated reward term or info column") {
    s.reward_terms = {"trans", "trans"};
    CHECK_THROWS_WITH(s.validate(), Catch::Contains("reward term \"trans\" appears twice"));
    s.reward_terms = {"trans"};
    s.info.push_back(s.info[0]);
    CHECK_THROWS_WITH(s.validate(), Catch::Contains("info column \"energy\" appears twice"));
  }
  SECTION("a name that would break a CSV file") {
    s.outcomes[2] = "lost,badly";
    CHECK_THROWS_WITH(s.validate(), Catch::Contains("outcome \"lost,badly\"") && Catch::Contains("without commas"));
    s.outcomes[2] = "lost";
    s.metrics[1].name = "re\nward";
    CHECK_THROWS_WITH(s.validate(), Catch::Contains("line breaks"));
  }
  SECTION("an info column named like one of episodes.csv's own") {
    s.info[0].name = "return";
    s.metrics[3].name = "energy";
    CHECK_THROWS_WITH(s.validate(), Catch::Contains("info column \"return\" would repeat"));
  }
  SECTION("no success outcome is allowed") {
    s.success_outcome = -1;
    CHECK_NOTHROW(s.validate());
  }
  SECTION("a rate of the running state") {
    s.metrics[0].index = 0;
    CHECK_THROWS_WITH(s.validate(), Catch::Contains("\"reach_rate\" counts outcome 0"));
  }
  SECTION("a rate of a code past the outcomes") {
    s.metrics[0].index = 3;
    CHECK_THROWS_WITH(s.validate(), Catch::Contains("\"reach_rate\" counts outcome 3") && Catch::Contains("[1, 2]"));
  }
  SECTION("a negative info column") {
    s.metrics[3].index = -1;
    CHECK_THROWS_WITH(s.validate(), Catch::Contains("\"energy\" reads info column -1"));
  }
  SECTION("an info column that is not there") {
    s.metrics[3].index = 1;
    CHECK_THROWS_WITH(s.validate(), Catch::Contains("\"energy\" reads info column 1") && Catch::Contains("[0, 1)"));
  }
}
