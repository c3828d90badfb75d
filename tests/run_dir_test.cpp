// RunDir's layout, the metrics files' number format and CsvAppender's fresh / resumed / failing
// writes (a full disk is /dev/full: every write fails with ENOSPC).
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "spa/core/run_dir.hpp"
#include "test_files.hpp"

namespace fs = std::filesystem;

namespace {

using spa::test::fresh_dir;
using spa::test::slurp;

}  // namespace

TEST_CASE("run dir: one place names every file of a run", "[run_dir]") {
  const spa::RunDir d("runs/x");
  CHECK(d.config() == fs::path("runs/x/config.json"));
  CHECK(d.command() == fs::path("runs/x/command.txt"));
  CHECK(d.log() == fs::path("runs/x/log.txt"));
  CHECK(d.pack() == fs::path("runs/x/pack.json"));
  CHECK(d.train_csv() == fs::path("runs/x/metrics/train.csv"));
  CHECK(d.eval_csv() == fs::path("runs/x/metrics/eval.csv"));
  CHECK(d.checkpoint("episode_000000100.ckpt") == fs::path("runs/x/checkpoints/episode_000000100.ckpt"));
  CHECK(d.latest_checkpoint() == fs::path("runs/x/checkpoints/latest.ckpt"));
  CHECK(d.results() == fs::path("runs/x/results.json"));
}

TEST_CASE("run dir: numbers are written with 9 significant digits, non-finite as nan", "[run_dir]") {
  CHECK(spa::format_number(0.1) == "0.1");
  CHECK(spa::format_number(2.0 / 3.0) == "0.666666667");
  CHECK(spa::format_number(-2.5) == "-2.5");
  CHECK(spa::format_number(1234567891.0) == "1.23456789e+09");
  CHECK(spa::format_number(3e-12) == "3e-12");
  CHECK(spa::format_number(0.0) == "0");
  CHECK(spa::format_number(std::nan("")) == "nan");
  CHECK(spa::format_number(std::numeric_limits<double>::infinity()) == "nan");
  CHECK(spa::format_number(2.0 / 3.0, 10) == "0.6666666667");
  // the shortest text that reads back exactly; a missing value is empty
  CHECK(spa::format_exact(0.1) == "0.1");
  CHECK(spa::format_exact(2.0 / 3.0) == "0.6666666666666666");
  CHECK(spa::format_exact(1e300) == "1e+300");
  CHECK(spa::format_exact(std::nan("")).empty());
}

TEST_CASE("run dir: CSV lines split at commas, trimmed; a table keeps line numbers", "[run_dir]") {
  using V = std::vector<std::string>;
  CHECK(spa::split_csv_line("a,b,c") == V{"a", "b", "c"});
  CHECK(spa::split_csv_line(" a , \"b\",c\r") == V{"a", "b", "c"});
  CHECK(spa::split_csv_line("a,,b,") == V{"a", "", "b", ""});
  CHECK(spa::split_csv_line("") == V{});
  const fs::path dir = fresh_dir("spa-run-dir-csv");
  std::ofstream(dir / "t.csv") << "episode,x\n\n1,2.5\n  \n3,nan\n";
  const spa::CsvTable t = spa::read_csv_table(dir / "t.csv");
  CHECK(t.header == V{"episode", "x"});
  CHECK(t.header_text == "episode,x");
  REQUIRE(t.rows.size() == 2);
  CHECK(t.rows[0].line == 3);
  CHECK(t.rows[0].fields == V{"1", "2.5"});
  CHECK(t.rows[1].line == 5);
  CHECK(t.rows[1].fields == V{"3", "nan"});
  CHECK_THROWS_WITH(spa::read_csv_table(dir / "none.csv"), Catch::Contains("none.csv"));
  fs::remove_all(dir);
}

TEST_CASE("run dir: a CSV appender writes its header, rows, and resumes cut back", "[run_dir]") {
  const fs::path dir = fresh_dir("spa-run-dir");
  const fs::path path = dir / "m.csv";
  {
    spa::CsvAppender csv(path, "a,b\n", -1);
    CHECK(csv.bytes() == 4);
    csv.append("1,2\n");
    // flushed row by row: the file holds it before the appender closes
    CHECK(slurp(path) == "a,b\n1,2\n");
    csv.append("3,4\n");
    CHECK(csv.bytes() == 12);
  }
  {
    // resumed at 8 bytes: the row written after that point goes, new rows follow
    spa::CsvAppender csv(path, "ignored\n", 8);
    CHECK(csv.bytes() == 8);
    csv.append("5,6\n");
  }
  CHECK(slurp(path) == "a,b\n1,2\n5,6\n");
  SECTION("a file shorter than the checkpoint says is refused, untouched") {
    try {
      spa::CsvAppender csv(path, "", 100);
      FAIL("expected an error");
    } catch (const std::invalid_argument& e) {
      CHECK_THAT(e.what(), Catch::Contains(path.string()) && Catch::Contains("12 bytes") &&
                               Catch::Contains("at least 100"));
    }
    CHECK(slurp(path) == "a,b\n1,2\n5,6\n");
  }
  fs::remove_all(dir);
}

TEST_CASE("run dir: a failing write names the file and the reason, and nothing more is written",
          "[run_dir]") {
  if (!fs::exists("/dev/full")) {
    WARN("skipped: no /dev/full on this machine");
    return;
  }
  // fopen succeeds; the header's write fails as on a full disk
  try {
    spa::CsvAppender csv("/dev/full", "a,b\n", -1);
    FAIL("expected an error");
  } catch (const std::runtime_error& e) {
    CHECK_THAT(e.what(), Catch::Contains("'/dev/full'") && Catch::Contains("No space left on device"));
  }
  // a directory that cannot be written
  try {
    spa::CsvAppender csv("/proc/spa-no-such-dir/m.csv", "a\n", -1);
    FAIL("expected an error");
  } catch (const std::runtime_error& e) {
    CHECK_THAT(e.what(), Catch::Contains("/proc/spa-no-such-dir/m.csv"));
  }
}

TEST_CASE("run dir: the temporary files of writers that are gone are removed, the others kept",
          "[run_dir]") {
  const fs::path root = fresh_dir("stale_tmp");
  const spa::RunDir d(root);
  fs::create_directories(d.checkpoints());
  fs::create_directories(d.metrics());
  // a pid that no process has: a child that has exited and been waited for
  const pid_t gone = ::fork();
  if (gone == 0) ::_exit(0);
  REQUIRE(gone > 0);
  int status = 0;
  REQUIRE(::waitpid(gone, &status, 0) == gone);
  const std::string dead = std::to_string(gone), self = std::to_string(::getpid());
  const auto touch = [](const fs::path& p) { std::ofstream(p) << "x"; };
  const std::vector<fs::path> stale = {d.checkpoints() / ("latest.ckpt.tmp." + dead),
                                       root / ("results.json.tmp." + dead), d.metrics() / ("x.tmp." + dead)};
  const std::vector<fs::path> kept = {d.checkpoints() / ("latest.ckpt.tmp." + self),  // ours: being written
                                      d.checkpoints() / "latest.ckpt.tmp.", d.checkpoints() / "notes.tmp.12ab",
                                      d.checkpoints() / "latest.ckpt", root / ("config.json.tmp.1")};  // pid 1 runs
  for (const auto& p : stale) touch(p);
  for (const auto& p : kept) touch(p);
  std::vector<fs::path> removed = spa::remove_stale_temporaries(d);
  std::sort(removed.begin(), removed.end());
  std::vector<fs::path> want = stale;
  std::sort(want.begin(), want.end());
  CHECK(removed == want);
  for (const auto& p : stale) CHECK_FALSE(fs::exists(p));
  for (const auto& p : kept) CHECK(fs::exists(p));
  // a run without checkpoints/ or metrics/ yet: nothing to do, no error
  CHECK(spa::remove_stale_temporaries(spa::RunDir(fresh_dir("stale_tmp_bare"))).empty());
}
