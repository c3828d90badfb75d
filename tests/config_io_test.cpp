#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "spa/core/config_io.hpp"

using spa::Json;

namespace {
struct Demo {
  int count = 3;
  double radius = 0.5;
  std::string name = "x";
  bool on = false;
};
enum class Mode { kA, kB };
}  // namespace

TEST_CASE("ConfigReader reads present keys and keeps defaults for absent ones") {
  Demo d;
  Json j = {{"count", 5}, {"on", true}};
  spa::ConfigReader r(j, "demo");
  r.field("count", d.count).field("radius", d.radius).field("name", d.name).field("on", d.on);
  r.finish();
  CHECK(d.count == 5);
  CHECK(d.radius == 0.5);
  CHECK(d.on);
}

TEST_CASE("ConfigReader rejects unknown keys, naming them") {
  Demo d;
  Json j = {{"count", 5}, {"radus", 1.0}};
  spa::ConfigReader r(j, "demo");
  r.field("count", d.count).field("radius", d.radius);
  CHECK_THROWS_WITH(r.finish(), Catch::Contains("demo.radus"));
}

TEST_CASE("ConfigReader rejects wrong types, naming field and value") {
  Demo d;
  Json j = {{"count", "three"}};
  spa::ConfigReader r(j, "demo");
  CHECK_THROWS_WITH(r.field("count", d.count),
                    Catch::Contains("demo.count") && Catch::Contains("\"three\"") &&
                        Catch::Contains("integer"));
  CHECK_THROWS_AS(spa::ConfigReader(Json::array(), "demo"), std::invalid_argument);
}

TEST_CASE("enum fields accept only the listed names") {
  Mode m = Mode::kA;
  Json j = {{"mode", "b"}};
  spa::ConfigReader r(j, "demo");
  r.enum_field("mode", m, {{"a", Mode::kA}, {"b", Mode::kB}});
  CHECK(m == Mode::kB);
  Json bad = {{"mode", "c"}};
  spa::ConfigReader r2(bad, "demo");
  CHECK_THROWS_WITH(r2.enum_field("mode", m, {{"a", Mode::kA}, {"b", Mode::kB}}),
                    Catch::Contains("demo.mode") && Catch::Contains("a | b"));
  CHECK(std::string(spa::enum_name(Mode::kA, {{"a", Mode::kA}, {"b", Mode::kB}})) == "a");
}

TEST_CASE("require names the field, value and expectation") {
  CHECK_NOTHROW(spa::require(true, "env.x", 1, "> 0"));
  CHECK_THROWS_WITH(spa::require(false, "env.agent_radius", -1.5, "> 0"),
                    "invalid env.agent_radius = -1.5: expected > 0");
}

TEST_CASE("apply_override sets existing keys and checks types") {
  Json doc = {{"learner", {{"gamma", 0.95}, {"batch", 32}, {"algo", "maddpg"}, {"clip", false}}}};
  spa::apply_override(doc, "learner.gamma=0.99");
  spa::apply_override(doc, "learner.batch=64");
  spa::apply_override(doc, "learner.algo=spa");
  spa::apply_override(doc, "learner.clip=true");
  spa::apply_override(doc, "learner.gamma=1");  // an integer is a valid number
  CHECK(doc["learner"]["gamma"] == 1);
  CHECK(doc["learner"]["batch"] == 64);
  CHECK(doc["learner"]["algo"] == "spa");
  CHECK(doc["learner"]["clip"] == true);
  CHECK_THROWS_WITH(spa::apply_override(doc, "learner.gama=0.9"), Catch::Contains("learner.gama"));
  CHECK_THROWS_WITH(spa::apply_override(doc, "nope.x=1"), Catch::Contains("'nope'"));
  CHECK_THROWS_WITH(spa::apply_override(doc, "learner.batch=1.5"),
                    Catch::Contains("learner.batch") && Catch::Contains("integer"));
  CHECK_THROWS_WITH(spa::apply_override(doc, "learner.batch=abc"), Catch::Contains("integer"));
  CHECK_THROWS_WITH(spa::apply_override(doc, "learner"), Catch::Contains("key=value"));
  CHECK_THROWS_WITH(spa::apply_override(doc, "learner=3"), Catch::Contains("section"));
}

TEST_CASE("read_json_file reports missing files and bad JSON with the path") {
  const auto dir = std::filesystem::temp_directory_path() / "spa_config_io_test";
  std::filesystem::create_directories(dir);
  CHECK_THROWS_WITH(spa::read_json_file(dir / "missing.json"), Catch::Contains("missing.json"));
  {
    std::ofstream(dir / "bad.json") << "{ \"a\": ";
  }
  CHECK_THROWS_WITH(spa::read_json_file(dir / "bad.json"),
                    Catch::Contains("bad.json") && Catch::Contains("not valid JSON"));
  spa::write_file_atomic(dir / "ok.json", "{\"a\": 1}");
  CHECK(spa::read_json_file(dir / "ok.json")["a"] == 1);
  // rewriting replaces the content whole and leaves no temporary behind
  spa::write_file_atomic(dir / "ok.json", "{\"a\": 2}");
  CHECK(spa::read_json_file(dir / "ok.json")["a"] == 2);
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  CHECK(files == 2);
  CHECK_THROWS_AS(spa::write_file_atomic(dir / "no" / "such" / "dir.json", "x"), std::runtime_error);
  std::filesystem::remove_all(dir);
}

TEST_CASE("json_differences names every differing key, nested as a.b, in key order") {
  const Json was = Json::parse(R"({"env": {"n": 3, "r": 0.5}, "seeds": [0, 1], "gone": true, "same": "x"})");
  const Json now = Json::parse(R"({"env": {"n": 4, "r": 0.5, "new": 1}, "seeds": [0, 1, 2], "same": "x"})");
  CHECK(spa::json_differences(was, now, "there") ==
        std::vector<std::string>{"env.n = 3 there, 4 now", "env.new = (absent) there, 1 now",
                                 "gone = true there, (absent) now", "seeds = [0,1] there, [0,1,2] now"});
  CHECK(spa::json_differences(was, was, "there").empty());
  // an object on one side and a value on the other compares whole
  CHECK(spa::json_differences(Json{{"a", 1}}, Json{{"a", {{"b", 1}}}}, "in the checkpoint") ==
        std::vector<std::string>{"a = 1 in the checkpoint, {\"b\":1} now"});
}
