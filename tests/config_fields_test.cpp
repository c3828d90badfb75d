#include <catch2/catch.hpp>

#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "spa/core/config_fields.hpp"
#include "test_files.hpp"

using spa::test::message_of;

namespace {

enum class Mode { kFast, kSlow };

// a section of four fields, one of each kind the lists hold
struct Demo {
  double rate = 0.5;
  std::optional<double> radius;  // auto
  int count = 3;
  Mode mode = Mode::kSlow;
};

const std::initializer_list<std::pair<const char*, Mode>> kModeNames = {{"fast", Mode::kFast}, {"slow", Mode::kSlow}};

}  // namespace

template <>
struct spa::FieldList<Demo> {
  template <class C, class Visit>
  static void visit(C& c, Visit&& visit) {
    visit(spa::Field{"rate", "1/step", "how fast", spa::kPositive}, c.rate);
    visit(spa::Field{"radius", "units", "how far; auto: the rule", spa::kNonNegative}, c.radius);
    visit(spa::Field{"count", "", "how many | at most 9", {[](double x) { return x >= 1 && x <= 9; }, "in [1, 9]"}},
          c.count);
    visit(spa::Field{"mode", "", "which way", spa::kAnyValue}, spa::enum_ref(c.mode, kModeNames));
  }
};

TEST_CASE("config fields: one list gives JSON out and in, the checks and the table", "[config_fields]") {
  Demo d;
  spa::Json j;
  spa::write_fields(d, j);
  // written by key, auto as "auto", the enum by name (nlohmann orders keys)
  CHECK(j.dump() == R"({"count":3,"mode":"slow","radius":"auto","rate":0.5})");

  Demo back;
  spa::read_fields(spa::Json{{"rate", 2.0}, {"radius", 1.5}, {"mode", "fast"}}, back, "demo");
  CHECK(back.rate == 2.0);
  CHECK(back.radius == 1.5);
  CHECK(back.count == 3);  // absent: kept
  CHECK(back.mode == Mode::kFast);
  spa::read_fields(spa::Json{{"radius", "auto"}}, back, "demo");
  CHECK_FALSE(back.radius.has_value());
  // strict: an unknown key, a wrong type and an unknown name are refused by section.key
  CHECK_THAT(message_of([&] { spa::read_fields(spa::Json{{"rat", 1.0}}, back, "demo"); }),
             Catch::Contains("demo.rat"));
  CHECK_THAT(message_of([&] { spa::read_fields(spa::Json{{"count", 2.5}}, back, "demo"); }),
             Catch::StartsWith("invalid demo.count = 2.5"));
  CHECK_THAT(message_of([&] { spa::read_fields(spa::Json{{"mode", "up"}}, back, "demo"); }),
             Catch::StartsWith("invalid demo.mode = \"up\": expected one of fast | slow"));

  // each value's own check, in the list's order, with the declared wording
  Demo bad;
  CHECK_NOTHROW(spa::check_fields(bad, "demo"));
  bad.count = 10;
  CHECK(message_of([&] { spa::check_fields(bad, "demo"); }) == "invalid demo.count = 10: expected in [1, 9]");
  bad.rate = 0.0;  // the first failing field is named
  CHECK(message_of([&] { spa::check_fields(bad, "demo"); }) == "invalid demo.rate = 0: expected a finite number > 0");
  bad = Demo{};
  bad.radius = -1.0;  // an auto field is checked when it holds a number
  CHECK(message_of([&] { spa::check_fields(bad, "demo"); }) ==
        "invalid demo.radius = -1: expected a finite number >= 0");

  // the reference table's rows, then the Markdown (a pipe in a cell is escaped)
  const auto rows = spa::field_rows(Demo{}, "demo");
  REQUIRE(rows.size() == 4);
  CHECK(rows[1].name == "demo.radius");
  CHECK(rows[1].value == "\"auto\"");
  CHECK(rows[1].unit == "units");
  CHECK(rows[1].expected == "a finite number >= 0");
  CHECK(rows[3].expected.empty());
  const std::string md = spa::field_table_markdown(rows);
  CHECK_THAT(md, Catch::StartsWith("| field | default | unit | allowed | meaning |\n|---|---|---|---|---|\n"));
  CHECK_THAT(md, Catch::Contains("| `demo.rate` | `0.5` | 1/step | a finite number > 0 | how fast |\n"));
  CHECK_THAT(md, Catch::Contains("| `demo.count` | `3` |  | in [1, 9] | how many \\| at most 9 |\n"));
}
