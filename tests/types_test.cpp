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
