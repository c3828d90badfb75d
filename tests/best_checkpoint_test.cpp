// best_checkpoint: which snapshot --checkpoint best picks, on a hand-made run directory (the
// files' contents other than config.json, eval.csv and results.json are never read).
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

#include "spa/core/config_io.hpp"
#include "spa/core/run_dir.hpp"
#include "spa/experiment/best_checkpoint.hpp"
#include "spa/experiment/experiment.hpp"
#include "test_files.hpp"

namespace fs = std::filesystem;

namespace {

// a flocking run of 8 episodes, evaluated every 2, snapshots at 2, 4 and 6
spa::RunDir fake_run(const std::string& eval_rows, const std::string& status = "completed") {
  const spa::RunDir run(spa::test::fresh_dir("spa-best-checkpoint"));
  spa::write_file_atomic(run.config(), spa::run_document(spa::ExperimentConfig("flocking")).dump());
  fs::create_directories(run.metrics());
  spa::write_file_atomic(run.eval_csv(), "episode,env_steps,updates,iteration,success_rate,success_rate_se,reward,reward_se\n" + eval_rows);
  fs::create_directories(run.checkpoints());
  for (const char* f : {"episode_000000002.ckpt", "episode_000000004.ckpt", "episode_000000006.ckpt", "latest.ckpt"})
    spa::write_file_atomic(run.checkpoint(f), "x");
  spa::write_file_atomic(run.results(), "{\"status\": \"" + status + "\", \"episodes\": 8, \"bc_iterations\": 0}");
  return run;
}

const std::string kRows =
    "2,50,10,0,0.2,0.1,-3,1\n"
    "4,100,20,0,0.5,0.1,-5,1\n"
    "6,150,30,0,0.5,0.1,-4,1\n"   // ties 4 on success, better return
    "8,200,40,0,0.1,0.1,0,1\n";   // the final evaluation: latest.ckpt

}  // namespace

TEST_CASE("best checkpoint: the highest success, the higher return on a tie", "[best_checkpoint]") {
  const auto run = fake_run(kRows);
  const auto best = spa::best_checkpoint(run.root);
  CHECK(best.file == run.checkpoint("episode_000000006.ckpt"));
  CHECK(best.success_metric == "success_rate");
  CHECK(best.return_metric == "reward");
  CHECK(best.success == 0.5);
  CHECK(best.ret == -4.0);
  CHECK(best.compared == 4);  // the three snapshots and the final checkpoint
  fs::remove_all(run.root);
}

TEST_CASE("best checkpoint: the final checkpoint competes; the later one wins a full tie", "[best_checkpoint]") {
  const auto run = fake_run("2,50,10,0,0.2,0.1,-3,1\n6,150,30,0,0.5,0.1,-4,1\n8,200,40,0,0.5,0.1,-4,1\n");
  CHECK(spa::best_checkpoint(run.root).file == run.latest_checkpoint());
  fs::remove_all(run.root);
}

TEST_CASE("best checkpoint: rows without a snapshot, and an unfinished run's latest, do not compete", "[best_checkpoint]") {
  const auto run = fake_run(kRows + "10,250,50,0,0.9,0.1,0,1\n", "interrupted");
  fs::remove(run.checkpoint("episode_000000006.ckpt"));
  const auto best = spa::best_checkpoint(run.root);
  CHECK(best.file == run.checkpoint("episode_000000004.ckpt"));
  CHECK(best.compared == 2);
  fs::remove_all(run.root);
}

TEST_CASE("best checkpoint: refused, naming why", "[best_checkpoint]") {
  const auto none = fake_run("");
  CHECK(spa::test::message_of([&] { spa::best_checkpoint(none.root); })
            .find("invalid --checkpoint = best: the run has no periodic evaluations") == 0);
  fs::remove_all(none.root);
  const auto unsaved = fake_run("3,75,15,0,0.2,0.1,-3,1\n", "interrupted");
  CHECK(spa::test::message_of([&] { spa::best_checkpoint(unsaved.root); })
            .find("no checkpoint of " + unsaved.root.string() + " holds the parameters of a periodic evaluation") !=
        std::string::npos);
  fs::remove_all(unsaved.root);
}
