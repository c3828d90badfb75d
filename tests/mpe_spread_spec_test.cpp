// The MPE spread env's episode spec: outcome codes, reward terms, info columns, metrics in order.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "spa/mpe_spread/mpe_spread_env.hpp"
#include "spa/mpe_spread/mpe_spread_spec.hpp"

TEST_CASE("spread outcome names are the ones the CSV files and the docs use", "[mpe_spread][spec]") {
  CHECK(std::string(spa::spread_outcome_name(spa::SpreadOutcome::kRunning)) == "running");
  CHECK(std::string(spa::spread_outcome_name(spa::SpreadOutcome::kCovered)) == "covered");
  CHECK(std::string(spa::spread_outcome_name(spa::SpreadOutcome::kUncovered)) == "uncovered");
}

TEST_CASE("the spread spec: outcomes, the two terms, collisions and distances, four metrics",
          "[mpe_spread][spec]") {
  const spa::EpisodeSpec& s = spa::mpe_spread_episode_spec();
  REQUIRE_NOTHROW(s.validate());
  CHECK(s.outcomes == std::vector<std::string>{"running", "covered", "uncovered"});
  CHECK(s.success_outcome == static_cast<int>(spa::SpreadOutcome::kCovered));
  CHECK(s.reward_terms == std::vector<std::string>{"global", "local"});
  CHECK(spa::spread_reward_term_names()[spa::kSpreadGlobal] == "global");
  CHECK(spa::spread_reward_term_names()[spa::kSpreadLocal] == "local");
  REQUIRE(s.info.size() == spa::kNumSpreadInfoColumns);
  CHECK(s.info[spa::kSpreadCollisions].name == "collisions");
  CHECK(s.info[spa::kSpreadCollisions].reduce == spa::InfoSpec::Reduce::kSumOverAgentSteps);
  CHECK(s.info[spa::kSpreadMinDistanceSum].name == "min_distance_sum");
  CHECK(s.info[spa::kSpreadMinDistanceSum].reduce == spa::InfoSpec::Reduce::kMeanOverAgentSteps);
  CHECK(s.metric_names() ==
        std::vector<std::string>{"coverage_rate", "return", "collisions", "min_distance_sum"});
  using Of = spa::MetricSpec::Of;
  CHECK((s.metrics[0].of == Of::kOutcomeRate && s.metrics[0].index == 1));
  CHECK(s.metrics[1].of == Of::kReturn);
  CHECK((s.metrics[2].of == Of::kInfo && s.metrics[2].index == spa::kSpreadCollisions));
  CHECK((s.metrics[3].of == Of::kInfo && s.metrics[3].index == spa::kSpreadMinDistanceSum));
  CHECK(&spa::MpeSpreadEnv().episode_spec() == &s);
}
