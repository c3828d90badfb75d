#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>

#include "spa/plot/run_curves.hpp"

namespace fs = std::filesystem;

namespace {

// A fresh directory under the system temp dir, removed when the test ends.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = fs::temp_directory_path() / ("spa-plot-test-" + std::to_string(rd()) + std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void write(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

// A run whose eval.csv has its columns in a shuffled order, with extra columns.
fs::path make_run(const fs::path& dir, const std::string& algo, int seed, const std::string& rows) {
  write(dir / "config.json",
        R"({"learner": {"algo": ")" + algo + R"("}, "train": {"seed": )" + std::to_string(seed) + "}}");
  write(dir / "metrics" / "eval.csv", "reward,collision_rate,episode,success_rate_se,success_rate\n" + rows);
  return dir;
}

}  // namespace

TEST_CASE("a run is read by column name, whatever the column order", "[run_curves]") {
  TempDir tmp;
  const fs::path dir = make_run(tmp.path() / "r1", "spa-marl", 7,
                                "-30.5,0.1,1000,0.01,0.0\n"
                                "-12.25,0.05,3000,0.02,0.4\n"
                                "\n"
                                "-20,0.07,2000,0.03,0.2\r\n");  // out of order, CRLF, blank line
  const spa::RunCurve run = spa::read_run(dir);
  CHECK(run.algo == "spa-marl");
  REQUIRE(run.seed.has_value());
  CHECK(*run.seed == 7);
  CHECK(run.episodes == std::vector<double>{1000, 2000, 3000});
  CHECK(run.metrics.at("success_rate") == std::vector<double>{0.0, 0.2, 0.4});
  CHECK(run.metrics.at("reward") == std::vector<double>{-30.5, -20.0, -12.25});
  CHECK(run.metrics.count("collision_rate") == 0);  // only what was asked for
}

TEST_CASE("a run without config.json is labelled by its directory name", "[run_curves]") {
  TempDir tmp;
  write(tmp.path() / "my-run" / "metrics" / "eval.csv", "episode,success_rate,reward\n100,0.5,-3\n");
  const spa::RunCurve run = spa::read_run(tmp.path() / "my-run" / "");  // trailing separator
  CHECK(run.algo == "my-run");
  CHECK_FALSE(run.seed.has_value());

  // a config without learner.algo falls back too
  write(tmp.path() / "my-run" / "config.json", R"({"train": {"episodes": 10}})");
  CHECK(spa::read_run(tmp.path() / "my-run").algo == "my-run");
}

TEST_CASE("a repeated evaluation point keeps its later row", "[run_curves]") {
  TempDir tmp;
  write(tmp.path() / "r" / "metrics" / "eval.csv",
        "episode,success_rate,reward\n100,0.1,-3\n200,0.2,-2\n200,0.3,-1\n");
  const spa::RunCurve run = spa::read_run(tmp.path() / "r");
  CHECK(run.episodes == std::vector<double>{100, 200});
  CHECK(run.metrics.at("success_rate") == std::vector<double>{0.1, 0.3});
}

TEST_CASE("two seeds of one algorithm and one of another are pooled by algorithm", "[run_curves]") {
  TempDir tmp;
  // seed 2 of spa-marl has one more point (4000) than seed 1: only common points are pooled
  const auto a1 = make_run(tmp.path() / "sweep" / "runs" / "a-s1", "spa-marl", 1,
                           "-30,0,1000,0,0.0\n-20,0,2000,0,0.2\n-10,0,3000,0,0.4\n");
  const auto a2 = make_run(tmp.path() / "sweep" / "runs" / "a-s2", "spa-marl", 2,
                           "-26,0,1000,0,0.1\n-16,0,2000,0,0.4\n-8,0,3000,0,0.5\n-4,0,4000,0,0.9\n");
  const auto b1 = make_run(tmp.path() / "b-s1", "maddpg", 1, "-40,0,1000,0,0.0\n-35,0,3000,0,0.05\n");
  const spa::RunSelection sel = spa::read_runs({tmp.path() / "sweep", b1});
  REQUIRE(sel.runs.size() == 3);
  CHECK(sel.not_started.empty());

  const auto curves = spa::group_curves(sel.runs, {"success_rate", "reward"});
  REQUIRE(curves.size() == 2);
  const auto& spa_marl = curves[0];
  CHECK(spa_marl.algo == "spa-marl");
  CHECK(spa_marl.runs.size() == 2);
  CHECK(spa_marl.episodes == std::vector<double>{1000, 2000, 3000});
  CHECK(spa_marl.dropped_points == 1);
  const auto& sr = spa_marl.metrics.at("success_rate");
  CHECK(sr.mean[0] == Approx(0.05));
  CHECK(sr.mean[1] == Approx(0.3));
  CHECK(sr.mean[2] == Approx(0.45));
  CHECK(sr.lower[1] == Approx(0.2));
  CHECK(sr.upper[1] == Approx(0.4));
  const auto& rw = spa_marl.metrics.at("reward");
  CHECK(rw.mean[0] == Approx(-28.0));
  CHECK(rw.lower[2] == Approx(-10.0));
  CHECK(rw.upper[2] == Approx(-8.0));

  const auto& maddpg = curves[1];
  CHECK(maddpg.algo == "maddpg");
  CHECK(maddpg.episodes == std::vector<double>{1000, 3000});
  CHECK(maddpg.metrics.at("success_rate").mean[1] == Approx(0.05));
  // one run: the band is the line
  CHECK(maddpg.metrics.at("success_rate").lower[1] == Approx(0.05));
  CHECK(maddpg.metrics.at("success_rate").upper[1] == Approx(0.05));

  SECTION("standard error over seeds") {
    const auto se = spa::group_curves(sel.runs, {"success_rate"}, spa::Spread::kStandardError);
    // seeds 0.2 and 0.4: mean 0.3, sample std 0.1414, se = 0.1414 / sqrt(2) = 0.1
    CHECK(se[0].metrics.at("success_rate").lower[1] == Approx(0.2));
    CHECK(se[0].metrics.at("success_rate").upper[1] == Approx(0.4));
    CHECK(se[1].metrics.at("success_rate").upper[1] == Approx(0.05));  // n = 1: no spread
  }

  SECTION("curves.csv holds the numbers behind the figure") {
    const std::string csv = spa::curves_csv(curves);
    CHECK(csv.rfind("algorithm,episodes,metric,mean,lower,upper\n", 0) == 0);
    CHECK(csv.find("spa-marl,2000,success_rate,0.3,0.2,0.4\n") != std::string::npos);
    CHECK(csv.find("maddpg,1000,reward,-40,-40,-40\n") != std::string::npos);
    CHECK(std::count(csv.begin(), csv.end(), '\n') == 1 + 2 * 3 + 2 * 2);
  }

  SECTION("the chart has a series per algorithm with its run count") {
    const spa::LineChart chart = spa::curve_chart(curves, "reward", "Reward", "reward",
                                                  {spa::AxisScale::kSymlog, 1.0});
    REQUIRE(chart.series.size() == 2);
    CHECK(chart.series[0].label == "spa-marl (n = 2)");
    CHECK(chart.series[1].label == "maddpg (n = 1)");
    CHECK(chart.series[0].y == spa_marl.metrics.at("reward").mean);
    CHECK(chart.x_label == "training episodes");
  }
}

TEST_CASE("a run named directly and through its sweep is read once", "[run_curves]") {
  TempDir tmp;
  const auto r = make_run(tmp.path() / "sw" / "runs" / "r1", "maddpg", 1, "-1,0,100,0,0.5\n");
  const auto sel = spa::read_runs({tmp.path() / "sw", r, tmp.path() / "sw" / "runs" / "." / "r1"});
  CHECK(sel.runs.size() == 1);
}

TEST_CASE("sweep members that have not evaluated yet are listed, not read", "[run_curves]") {
  TempDir tmp;
  make_run(tmp.path() / "sw" / "runs" / "done", "maddpg", 1, "-1,0,100,0,0.5\n");
  make_run(tmp.path() / "sw" / "runs" / "header-only", "maddpg", 2, "");
  fs::create_directories(tmp.path() / "sw" / "runs" / "not-started");
  const auto sel = spa::read_runs({tmp.path() / "sw"});
  CHECK(sel.runs.size() == 1);
  CHECK(sel.not_started.size() == 2);

  // a member with a broken CSV is still an error
  write(tmp.path() / "sw" / "runs" / "broken" / "metrics" / "eval.csv", "episode,reward\n100,-1\n");
  CHECK_THROWS_WITH(spa::read_runs({tmp.path() / "sw"}),
                    Catch::Contains("broken") && Catch::Contains("no column 'success_rate'"));
}

TEST_CASE("bad input is refused with the path and the problem", "[run_curves]") {
  TempDir tmp;
  const fs::path p = tmp.path();

  SECTION("a path that does not exist") {
    CHECK_THROWS_WITH(spa::read_runs({p / "nope"}), Catch::Contains("nope") && Catch::Contains("does not exist"));
  }
  SECTION("a directory that is neither a run nor a sweep") {
    fs::create_directories(p / "plain");
    CHECK_THROWS_WITH(spa::read_runs({p / "plain"}),
                      Catch::Contains("plain") && Catch::Contains("neither a run directory"));
  }
  SECTION("a run without eval.csv") {
    write(p / "r" / "config.json", "{}");
    CHECK_THROWS_WITH(spa::read_runs({p / "r"}), Catch::Contains((p / "r").string()) &&
                                                     Catch::Contains("no metrics/eval.csv"));
  }
  SECTION("an empty eval.csv") {
    write(p / "r" / "metrics" / "eval.csv", "");
    CHECK_THROWS_WITH(spa::read_run(p / "r"), Catch::Contains("eval.csv") && Catch::Contains("is empty"));
  }
  SECTION("an eval.csv with a header only, named directly") {
    write(p / "r" / "metrics" / "eval.csv", "episode,success_rate,reward\n");
    CHECK_THROWS_WITH(spa::read_runs({p / "r"}), Catch::Contains("eval.csv") && Catch::Contains("no evaluation rows"));
  }
  SECTION("a missing column") {
    write(p / "r" / "metrics" / "eval.csv", "episode,success_rate\n100,0.5\n");
    CHECK_THROWS_WITH(spa::read_run(p / "r"),
                      Catch::Contains((p / "r" / "metrics" / "eval.csv").string()) &&
                          Catch::Contains("no column 'reward'"));
  }
  SECTION("a value that is not a number, with its line") {
    write(p / "r" / "metrics" / "eval.csv", "episode,success_rate,reward\n100,0.5,-1\n200,abc,-1\n");
    CHECK_THROWS_WITH(spa::read_run(p / "r"), Catch::Contains("line 3") && Catch::Contains("'abc'"));
  }
  SECTION("a short row") {
    write(p / "r" / "metrics" / "eval.csv", "episode,success_rate,reward\n100,0.5\n");
    CHECK_THROWS_WITH(spa::read_run(p / "r"), Catch::Contains("line 2") && Catch::Contains("no 'reward'"));
  }
  SECTION("a config.json that is not JSON") {
    write(p / "r" / "config.json", "{not json");
    write(p / "r" / "metrics" / "eval.csv", "episode,success_rate,reward\n100,0.5,-1\n");
    CHECK_THROWS_WITH(spa::read_run(p / "r"), Catch::Contains("config.json") && Catch::Contains("not valid JSON"));
  }
  SECTION("runs of one algorithm with no common point") {
    const auto a = make_run(p / "a", "x", 1, "0,0,100,0,0\n");
    const auto b = make_run(p / "b", "x", 2, "0,0,200,0,0\n");
    const auto sel = spa::read_runs({a, b});
    CHECK_THROWS_WITH(spa::group_curves(sel.runs, {"success_rate"}),
                      Catch::Contains("share no evaluation point") && Catch::Contains(a.string()));
  }
  SECTION("an empty sweep") {
    fs::create_directories(p / "sw" / "runs");
    CHECK_THROWS_WITH(spa::read_runs({p / "sw"}), Catch::Contains("no run directories"));
  }
}
