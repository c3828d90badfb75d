#include <catch2/catch.hpp>

#include <string>

#include "core/types.hpp"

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
  SECTION("no success outcome is allowed") {
    s.success_outcome = -1;
    CHECK_NOTHROW(s.validate());
  }
  SECTION("a rate of the running state") {
    s.metrics[0].index = 0;
    CHECK_THROWS_WITH(s.validate(), Catch::Contains("\"reach_rate\" counts outcome 0"));
  }
  SECTION("an info column that is not there") {
    s.metrics[3].index = 1;
    CHECK_THROWS_WITH(s.validate(), Catch::Contains("\"energy\" reads info column 1") && Catch::Contains("[0, 1)"));
  }
}
