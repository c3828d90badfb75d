// TrainerState: the trainer's part of a checkpoint reads back as it was written, field by field.
#include <catch2/catch.hpp>

#include <stdexcept>
#include <string>

#include "spa/learn/trainer_state.hpp"

TEST_CASE("trainer state: phases by name, and a bad name is refused", "[trainer_state]") {
  CHECK(std::string(spa::phase_name(spa::TrainPhase::kTrain)) == "train");
  CHECK(std::string(spa::phase_name(spa::TrainPhase::kCollect)) == "collect");
  CHECK(std::string(spa::phase_name(spa::TrainPhase::kFit)) == "fit");
  CHECK(std::string(spa::phase_name(spa::TrainPhase::kDone)) == "done");
  for (auto p : {spa::TrainPhase::kTrain, spa::TrainPhase::kCollect, spa::TrainPhase::kFit,
                 spa::TrainPhase::kDone})
    CHECK(spa::phase_from_name(spa::phase_name(p)) == p);
  CHECK_THROWS_WITH(spa::phase_from_name("fitting"),
                    Catch::Contains("\"fitting\"") && Catch::Contains("train, collect, fit, done"));
}

TEST_CASE("trainer state: every field survives its JSON form", "[trainer_state]") {
  spa::TrainerState s;
  s.phase = spa::TrainPhase::kCollect;
  s.episode = 7;
  s.env_steps = 123;
  s.updates = 30;
  s.iteration = 2;
  s.in_episode = true;
  s.episode_actions = {0.5, -0.25, 1.0, 0.125};
  s.obs = {1.5, 2.5};
  s.ou_state = {0.01, -0.02};
  s.tally.returns = {-1.0, 2.0, 3.5};
  s.tally.updates = 4;
  s.tally.critic_loss = 0.1;
  s.tally.actor_loss = 0.2;
  s.tally.alpha = 0.3;
  s.tally.clone_fraction = 0.4;
  s.tally.actor_grad_norm = 0.5;
  s.tally.q_pi = -0.6;
  s.tally.q_mu = -0.7;
  s.tally.thrust_count = 9;
  s.tally.thrust_abs = 4.5;
  s.tally.thrust_saturated = 2.0;
  s.recent = {{true, 1.25}, {false, -3.0}};
  s.explore_rng = spa::Rng(11);
  s.explore_rng.normal();
  s.sample_rng = spa::Rng(12);
  s.buffer_layout = {5, 3, 1};
  s.train_csv_bytes = 400;
  s.eval_csv_bytes = 90;
  s.has_eval = true;
  s.last_eval.episodes = 20;
  s.last_eval.names = {"success_rate", "reward"};
  s.last_eval.values = {{0.75, 0.05}, {-2.5, 0.5}};
  s.last_eval_at = 5;

  const spa::Json j = spa::to_json(s);
  CHECK(j.at("phase") == "collect");
  CHECK(j.at("episode_actions").size() == 4);
  const spa::TrainerState back = spa::trainer_state_from_json(j, {"success_rate", "reward"});
  CHECK(back.phase == s.phase);
  CHECK(back.episode == 7);
  CHECK(back.env_steps == 123);
  CHECK(back.updates == 30);
  CHECK(back.iteration == 2);
  CHECK(back.in_episode);
  CHECK(back.episode_actions == s.episode_actions);
  CHECK(back.obs == s.obs);
  CHECK(back.ou_state == s.ou_state);
  CHECK(back.tally.returns == s.tally.returns);
  CHECK(back.tally.updates == 4);
  CHECK(back.tally.q_mu == -0.7);
  CHECK(back.tally.thrust_count == 9);
  CHECK(back.tally.thrust_saturated == 2.0);
  CHECK(back.recent == s.recent);
  CHECK(back.explore_rng.state() == s.explore_rng.state());
  CHECK(back.sample_rng.state() == s.sample_rng.state());
  CHECK(back.buffer_layout == s.buffer_layout);
  CHECK(back.train_csv_bytes == 400);
  CHECK(back.eval_csv_bytes == 90);
  CHECK(back.has_eval);
  CHECK(back.last_eval.names == s.last_eval.names);
  CHECK(back.last_eval.at("success_rate").mean == 0.75);
  CHECK(back.last_eval.at("success_rate").stderr_ == 0.05);
  CHECK(back.last_eval.at("reward").mean == -2.5);
  // the env's metrics name what is read: one the checkpoint lacks is named
  CHECK_THROWS_WITH(spa::trainer_state_from_json(j, {"success_rate", "force"}), Catch::Contains("\"force\""));
  CHECK(back.last_eval_at == 5);
  // and the JSON of what was read is the JSON written: nothing is dropped or renamed
  CHECK(spa::to_json(back) == j);
}

TEST_CASE("trainer state: without an evaluation last_eval is null; a missing field is named",
          "[trainer_state]") {
  spa::TrainerState s;
  spa::Json j = spa::to_json(s);
  CHECK(j.at("last_eval").is_null());
  CHECK(j.at("phase") == "train");
  CHECK_FALSE(spa::trainer_state_from_json(j, {"success_rate"}).has_eval);
  j.erase("sample_rng");
  CHECK_THROWS_WITH(spa::trainer_state_from_json(j, {}), Catch::Contains("sample_rng"));
  j = spa::to_json(s);
  j["phase"] = "warmup";
  CHECK_THROWS_WITH(spa::trainer_state_from_json(j, {}), Catch::Contains("warmup"));
}
