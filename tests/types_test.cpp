#include <catch2/catch.hpp>

#include <string>

#include "core/types.hpp"

TEST_CASE("outcome names are the ones the CSV files and the docs use") {
  CHECK(std::string(spa::outcome_name(spa::Outcome::kRunning)) == "running");
  CHECK(std::string(spa::outcome_name(spa::Outcome::kSuccess)) == "success");
  CHECK(std::string(spa::outcome_name(spa::Outcome::kCollision)) == "collision");
  CHECK(std::string(spa::outcome_name(spa::Outcome::kCrossing)) == "crossing");
  CHECK(std::string(spa::outcome_name(spa::Outcome::kTimeout)) == "timeout");
}

TEST_CASE("reward terms are in SPEC section 5's order") {
  const auto& names = spa::reward_term_names();
  REQUIRE(names.size() == 6);
  CHECK(names[spa::kTrans] == "trans");
  CHECK(names[spa::kFlock] == "flock");
  CHECK(names[spa::kCol] == "col");
  CHECK(names[spa::kCross] == "cross");
  CHECK(names[spa::kStep] == "step");
  CHECK(names[spa::kStab] == "stab");
}
