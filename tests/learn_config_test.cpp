#include <catch2/catch.hpp>

#include "spa/learn/learn_config.hpp"

using spa::LearnerConfig;
using spa::TrainConfig;

TEST_CASE("learn config: defaults are the paper's and valid", "[learn_config]") {
  LearnerConfig lc;
  TrainConfig tc;
  REQUIRE_NOTHROW(lc.validate());
  REQUIRE_NOTHROW(tc.validate());
  CHECK(lc.algo == "spa-marl");
  CHECK(lc.critic_target == spa::CriticTarget::kSpa);
  CHECK(lc.actor_loss == spa::ActorLoss::kDac);
  CHECK(lc.actor_hidden == std::vector<int>{64, 64, 64});
  CHECK(lc.gamma == 0.95);
  CHECK(lc.tau == 0.0004);
  CHECK(lc.batch_size == 32);
  CHECK(lc.buffer_capacity == 300000);
  CHECK(lc.update_every == 4);
  CHECK(lc.warmup_transitions == 1000);
  CHECK(lc.noise_sigma == 0.1);
  CHECK(lc.noise_type == spa::NoiseType::kGaussian);
  CHECK(lc.ou_theta == 0.15);
  CHECK(lc.grad_clip_norm == 0.0);
  CHECK(lc.preact_penalty == 0.0);
  CHECK_FALSE(lc.angle_component.has_value());  // auto: the env's declared periodic component
  CHECK(tc.episodes == 200000);
  CHECK(tc.eval_episodes == 100);
  CHECK(tc.bc_episodes == 8000);
  CHECK(tc.bc_iterations == 1000000);
}

TEST_CASE("learn config: presets map to the SPEC 7 flags", "[learn_config]") {
  LearnerConfig c;
  spa::apply_algo_preset("maddpg", c);
  CHECK((c.critic_target == spa::CriticTarget::kMaddpg && c.actor_loss == spa::ActorLoss::kMaddpg));
  spa::apply_algo_preset("spa-marl-actor", c);
  CHECK((c.critic_target == spa::CriticTarget::kMaddpg && c.actor_loss == spa::ActorLoss::kDac));
  spa::apply_algo_preset("spa-marl-critic", c);
  CHECK((c.critic_target == spa::CriticTarget::kSpa && c.actor_loss == spa::ActorLoss::kMaddpg));
  spa::apply_algo_preset("naive-spa", c);
  CHECK((c.critic_target == spa::CriticTarget::kSpa && c.actor_loss == spa::ActorLoss::kNaive));
  spa::apply_algo_preset("spa-marl", c);
  CHECK((c.critic_target == spa::CriticTarget::kSpa && c.actor_loss == spa::ActorLoss::kDac));
  spa::apply_algo_preset("bc", c);
  CHECK(spa::is_behaviour_cloning(c));
  try {
    spa::apply_algo_preset("ddpg", c);
    FAIL("no throw");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Catch::Contains("learner.algo") && Catch::Contains("maddpg | spa-marl") &&
                             Catch::Contains("naive-spa"));
  }
}

TEST_CASE("learn config: validation names the field and the value", "[learn_config]") {
  LearnerConfig c;
  c.buffer_capacity = 16;
  try {
    c.validate();
    FAIL("no throw");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Catch::Contains("learner.buffer_capacity = 16") &&
                             Catch::Contains("learner.batch_size = 32"));
  }
  c = LearnerConfig{};
  c.algo = "maddpg";  // flags still spa/dac
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("learner.critic_target") &&
                                      Catch::Contains("custom"));
  c.algo = "custom";
  CHECK_NOTHROW(c.validate());
  c.ou_theta = 0.0;
  CHECK_THROWS_WITH(c.validate(), Catch::Contains("learner.ou_theta = 0"));
  TrainConfig t;
  t.seed = std::uint64_t{1} << 31;
  CHECK_THROWS_WITH(t.validate(), Catch::Contains("train.seed"));
  t = TrainConfig{};
  t.eval_episodes = 0;
  CHECK_THROWS_WITH(t.validate(), Catch::Contains("train.eval_episodes = 0"));
}

TEST_CASE("learn config: JSON round trip, presets and unknown keys", "[learn_config]") {
  LearnerConfig c;
  c.gamma = 0.9;
  c.mu_reference = spa::MuReference::kAll;
  c.critic_hidden = {32, 16};
  c.noise_type = spa::NoiseType::kOu;
  c.ou_theta = 0.3;
  spa::Json j;
  to_json(j, c);
  CHECK(j.at("noise_type") == "ou");
  LearnerConfig back;
  from_json(j, back);
  CHECK(back.noise_type == spa::NoiseType::kOu);
  CHECK(back.ou_theta == 0.3);
  CHECK_THROWS_WITH(from_json(spa::Json{{"noise_type", "pink"}}, back),
                    Catch::Contains("gaussian | ou"));
  CHECK(back.gamma == 0.9);
  CHECK(back.mu_reference == spa::MuReference::kAll);
  CHECK(back.critic_hidden == std::vector<int>{32, 16});

  LearnerConfig m;
  from_json(spa::Json{{"algo", "maddpg"}}, m);
  CHECK(m.actor_loss == spa::ActorLoss::kMaddpg);
  CHECK_NOTHROW(m.validate());

  LearnerConfig bad;
  CHECK_THROWS_WITH(from_json(spa::Json{{"gama", 0.9}}, bad), Catch::Contains("learner.gama"));
  CHECK_THROWS_WITH(from_json(spa::Json{{"actor_loss", "dacc"}}, bad),
                    Catch::Contains("maddpg | dac | naive"));

  TrainConfig t;
  t.episodes = 77;
  to_json(j, t);
  TrainConfig tb;
  from_json(j, tb);
  CHECK(tb.episodes == 77);
  CHECK_THROWS_WITH(from_json(spa::Json{{"epsiodes", 1}}, tb), Catch::Contains("train.epsiodes"));
}

TEST_CASE("learn config: angle_component is auto, or a number the env must declare", "[learn_config]") {
  spa::LearnerConfig c;
  spa::Json j;
  to_json(j, c);
  CHECK(j.at("angle_component") == "auto");
  spa::LearnerConfig back;
  back.angle_component = 1;
  from_json(j, back);
  CHECK_FALSE(back.angle_component.has_value());
  // a document of a build before auto, with its number, still reads
  from_json(spa::Json{{"angle_component", -1}}, back);
  REQUIRE(back.angle_component.has_value());
  CHECK(*back.angle_component == -1);
  from_json(spa::Json{{"angle_component", 1}}, back);
  CHECK(*back.angle_component == 1);
  CHECK_THROWS_WITH(from_json(spa::Json{{"angle_component", "angle"}}, back),
                    Catch::Contains("learner.angle_component") && Catch::Contains("\"auto\""));
  back.angle_component = -2;
  CHECK_THROWS_WITH(back.validate(), Catch::Contains("learner.angle_component"));
}

TEST_CASE("learn_config: the RL presets are the table's, bc and custom left out", "[learn_config]") {
  const auto rl = spa::rl_preset_names();
  CHECK(rl == std::vector<std::string>{"maddpg", "spa-marl", "spa-marl-actor", "spa-marl-critic", "naive-spa",
                                       "matd3", "spa-matd3"});
  // each is a preset: it applies
  for (const auto& name : rl) {
    spa::LearnerConfig c;
    CHECK_NOTHROW(spa::apply_algo_preset(name, c));
  }
}
