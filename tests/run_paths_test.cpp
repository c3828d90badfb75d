// Run names, and what --force may replace: hand-made directories of each kind.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "spa/core/run_paths.hpp"
#include "test_files.hpp"

using spa::test::message_of;

namespace fs = std::filesystem;

namespace {

using spa::test::fresh_dir;

void put(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

const char* kRunConfig = R"({"env": {}, "learner": {}, "train": {}, "eval": {}})";

/// A run as the trainer leaves it, with an evaluation inside and a temporary of a killed write.
fs::path make_run(const std::string& name) {
  const fs::path d = fresh_dir(name);
  put(d / "config.json", kRunConfig);
  put(d / "command.txt", "spa-cli train\n");
  put(d / "log.txt", "");
  put(d / ".lock", "1 host\n");
  put(d / "results.json", "{}");
  put(d / "metrics/train.csv", "episode\n");
  put(d / "metrics/eval.csv", "episode\n");
  put(d / "checkpoints/latest.ckpt", "x");
  put(d / "checkpoints/policy_000000008.ckpt", "x");
  put(d / "checkpoints/latest.ckpt.tmp.4242", "x");
  put(d / "config.json.tmp.17", "x");
  put(d / "eval/metrics.json", "{}");
  put(d / "eval/episodes.csv", "seed\n");
  put(d / "eval-apf/metrics.json", "{}");
  return d;
}

}  // namespace

TEST_CASE("run paths: a run name is one plain path component", "[run_paths]") {
  for (const std::string ok : {"a", "spa-marl-s0-20261217-101500", "x.y_z-1", ".hidden", "..a", "-", "A9"})
    CHECK_NOTHROW(spa::validate_run_name(ok, "--name"));
  CHECK_NOTHROW(spa::validate_run_name(std::string(spa::kMaxRunNameLength, 'n'), "--name"));
  const std::vector<std::string> bad = {"",  ".",         "..",     "a/b",      "/",  "/abs", "../x",
                                        "a\\b", "new\nline", "h\xC3\xA9llo", "a b", "a:b", std::string("a\0b", 3),
                                        std::string(spa::kMaxRunNameLength + 1, 'n')};
  for (const auto& name : bad) {
    INFO(spa::printable(name));
    const std::string msg = message_of([&] { spa::validate_run_name(name, "--name"); });
    CHECK(msg.find("invalid --name = '" + spa::printable(name) + "'") == 0);
    CHECK(msg.find("one path component of letters, digits") != std::string::npos);
  }
}

TEST_CASE("run paths: printable writes control and non-ASCII bytes out", "[run_paths]") {
  CHECK(spa::printable("plain-name.1") == "plain-name.1");
  CHECK(spa::printable("a\nb\tc") == "a\\nb\\tc");
  CHECK(spa::printable(std::string("a\0b", 3)) == "a\\0b");
  CHECK(spa::printable("h\xC3\xA9") == "h\\xC3\\xA9");
  CHECK(spa::printable("back\\slash") == "back\\\\slash");
  CHECK(spa::printable("\x7f") == "\\x7F");
}

TEST_CASE("run paths: user paths are not empty and hold no NUL", "[run_paths]") {
  CHECK_NOTHROW(spa::validate_user_path("runs", "--runs-dir"));
  CHECK(message_of([] { spa::validate_user_path("", "--runs-dir"); }) == "invalid --runs-dir = '': expected a path");
  CHECK(message_of([] { spa::validate_user_path(std::string("ru\0ns", 5), "--out"); })
            .find("invalid --out = 'ru\\0ns'") == 0);
}

TEST_CASE("run paths: a run's own files are known, anything else is listed", "[run_paths]") {
  const fs::path run = make_run("run-paths-known");
  CHECK(spa::foreign_run_entries(run).empty());
  CHECK_NOTHROW(spa::require_replaceable_run(run, "--force"));

  put(run / "notes.txt", "mine");
  put(run / "metrics/mine.csv", "mine");
  put(run / "checkpoints/best.pt", "mine");
  put(run / "checkpoints/latest.ckpt.tmp.x1", "mine");  // not a temporary of ours: not digits
  put(run / "data/set.bin", "mine");
  put(run / "eval/plot.svg", "mine");  // an evaluation folder with more in it is not an evaluation
  fs::create_directories(run / "metrics/sub");
  fs::create_symlink("/etc", run / "etc-link");
  const std::vector<std::string> expected = {"checkpoints/best.pt", "checkpoints/latest.ckpt.tmp.x1",
                                             "data/", "etc-link", "eval/", "metrics/mine.csv",
                                             "metrics/sub/", "notes.txt"};
  CHECK(spa::foreign_run_entries(run) == expected);
  const std::string msg = message_of([&] { spa::require_replaceable_run(run, "--force"); });
  CHECK(msg.find("is not a run directory spa-cli made: it holds checkpoints/best.pt, ") != std::string::npos);
  CHECK(msg.find("nothing was replaced") != std::string::npos);

  // remove_run_files takes the run's files and leaves every foreign one (and the lock)
  spa::remove_run_files(run);
  for (const char* gone : {"config.json", "command.txt", "log.txt", "results.json", "metrics/train.csv",
                           "metrics/eval.csv", "checkpoints/latest.ckpt", "checkpoints/policy_000000008.ckpt",
                           "checkpoints/latest.ckpt.tmp.4242", "config.json.tmp.17", "eval-apf"}) {
    INFO(gone);
    CHECK_FALSE(fs::exists(run / gone));
  }
  for (const char* kept : {".lock", "notes.txt", "metrics/mine.csv", "checkpoints/best.pt", "data/set.bin",
                           "eval/plot.svg", "eval/metrics.json", "metrics/sub"}) {
    INFO(kept);
    CHECK(fs::exists(run / kept));
  }
  CHECK(fs::is_symlink(run / "etc-link"));
  CHECK(fs::exists("/etc/passwd"));  // the link's target is untouched
  fs::remove_all(run);
}

TEST_CASE("run paths: --force needs a run's config.json, or nothing but a lock", "[run_paths]") {
  const fs::path d = fresh_dir("run-paths-config");
  // empty, or a lock and a temporary only (a run killed before its config was written)
  CHECK_NOTHROW(spa::require_replaceable_run(d, "--force"));
  put(d / ".lock", "1 host\n");
  put(d / "config.json.tmp.99", "{");
  CHECK_NOTHROW(spa::require_replaceable_run(d, "--force"));
  // a lone metrics file could be anybody's
  put(d / "metrics/train.csv", "x");
  CHECK(message_of([&] { spa::require_replaceable_run(d, "--force"); }).find("has no config.json") !=
        std::string::npos);
  fs::remove_all(d / "metrics");
  // somebody else's config.json, or one that is not JSON
  put(d / "config.json", R"({"mine": true})");
  CHECK(message_of([&] { spa::require_replaceable_run(d, "--force"); }).find("its config.json is not a run's") !=
        std::string::npos);
  put(d / "config.json", "not json");
  CHECK_FALSE(spa::is_run_config(d / "config.json"));
  put(d / "config.json", kRunConfig);
  CHECK(spa::is_run_config(d / "config.json"));
  CHECK_NOTHROW(spa::require_replaceable_run(d, "--force"));
  // a file, or a link to a run
  put(d / "file", "x");
  CHECK(message_of([&] { spa::require_replaceable_run(d / "file", "--force"); }).find("is not a directory") !=
        std::string::npos);
  const fs::path run = make_run("run-paths-linked");
  fs::create_symlink(run, d / "link");
  CHECK(message_of([&] { spa::require_replaceable_run(d / "link", "--force"); }).find("is a link") !=
        std::string::npos);
  fs::remove_all(d);
  fs::remove_all(run);
}

TEST_CASE("run paths: --force replaces an evaluation's files only", "[run_paths]") {
  const fs::path d = fresh_dir("run-paths-eval");
  const std::vector<std::string> files = {"metrics.json", "episodes.csv"};
  CHECK_NOTHROW(spa::require_replaceable_evaluation(d, files));  // nothing there yet
  put(d / "metrics.json", R"({"policy": "apf", "metrics": {}})");
  put(d / "episodes.csv", "seed,outcome,length,return\n1,success,3,0.5\n");
  CHECK_NOTHROW(spa::require_replaceable_evaluation(d, files));
  put(d / "episodes.csv", "id,value\n");
  CHECK(message_of([&] { spa::require_replaceable_evaluation(d, files); }).find("episodes.csv' was not written") !=
        std::string::npos);
  fs::remove(d / "episodes.csv");
  put(d / "metrics.json", R"({"metrics": {}})");
  CHECK(message_of([&] { spa::require_replaceable_evaluation(d, files); }).find("metrics.json' was not written") !=
        std::string::npos);
  fs::remove(d / "metrics.json");
  fs::create_directories(d / "metrics.json");
  CHECK(message_of([&] { spa::require_replaceable_evaluation(d, files); }).find("(a folder or a link)") !=
        std::string::npos);
  fs::remove_all(d);
}
