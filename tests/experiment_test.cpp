#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include "spa/experiment/experiment.hpp"
#include "spa/experiment/flocking_entry.hpp"
#include "spa/learn/learn_config.hpp"

using spa::flocking;

TEST_CASE("experiment: flocking's policies by name are its priors, then still and crash", "[experiment]") {
  const spa::ExperimentConfig c;
  CHECK(c.env_name() == "flocking");
  const auto& priors = c.entry().priors;
  const auto& policies = spa::policy_names(c);
  CHECK(priors == std::vector<std::string>{"apf", "boids", "olfati-saber"});
  REQUIRE(policies.size() == priors.size() + 2);
  CHECK(std::equal(priors.begin(), priors.end(), policies.begin()));
  CHECK(policies[priors.size()] == "still");
  CHECK(policies[priors.size() + 1] == "crash");
  CHECK(spa::choice_list(policies) == "apf, boids, olfati-saber, still or crash");
}

TEST_CASE("experiment: make_policy builds every name it lists, and names them for another", "[experiment]") {
  const spa::ExperimentConfig c = spa::load_experiment(std::nullopt, {});
  for (const auto& name : spa::policy_names(c)) {
    const auto policy = spa::make_policy(name, c);
    REQUIRE(policy != nullptr);
    CHECK(policy->name() == name);
  }
  CHECK_THROWS_WITH(spa::make_policy("bogus", c),
                    "invalid policy = bogus: expected apf, boids, olfati-saber, still or crash");
}

TEST_CASE("experiment: the document records the env's name; older documents are flocking's", "[experiment]") {
  const spa::ExperimentConfig c;
  const spa::Json doc = spa::to_json(c);
  CHECK(doc.at("env_name") == "flocking");
  for (const char* section : {"env", "apf", "boids", "olfati_saber", "eval", "learner", "train"})
    CHECK(doc.contains(section));
  spa::Json old = doc;
  old.erase("env_name");
  CHECK(spa::experiment_from_json(old).env_name() == "flocking");
  CHECK(spa::to_json(spa::experiment_from_json(doc)) == spa::to_json(spa::resolved(c)));
  CHECK_THROWS_WITH(spa::experiment_from_json(spa::Json{{"env_name", "nope"}}),
                    Catch::Contains("invalid --env = nope: expected flocking | mpe-spread"));
  CHECK_THROWS_WITH(spa::load_experiment(std::nullopt, {"env_name=mpe-spread"}),
                    Catch::Contains("the env is chosen with --env NAME"));
  CHECK_THROWS_WITH(spa::experiment_from_json(spa::Json{{"bogus", spa::Json::object()}}),
                    Catch::Contains("unknown config section(s): bogus"));
}

TEST_CASE("experiment: train.prior is one of the env's priors", "[experiment]") {
  CHECK(spa::load_experiment(std::nullopt, {"train.prior=boids"}).train.prior == "boids");
  CHECK_THROWS_WITH(spa::load_experiment(std::nullopt, {"train.prior=still"}),
                    "invalid train.prior = still: expected one of apf | boids | olfati-saber");
}

TEST_CASE("experiment: a registered env and its duplicates", "[experiment]") {
  spa::EnvEntry copy = spa::env_entry("flocking");
  CHECK_THROWS_WITH(spa::register_env(copy), Catch::Contains("is registered already"));
  copy.name = "flocking-bad";
  copy.priors.push_back("nowhere");
  CHECK_THROWS_WITH(spa::register_env(copy), Catch::Contains("prior 'nowhere' is not one of its policies"));
  copy.priors.pop_back();
  copy.name = "flocking-copy";
  spa::register_env(copy);
  const spa::ExperimentConfig c = spa::load_experiment(std::nullopt, {"env.num_agents=4"}, {}, {}, "", "flocking-copy");
  CHECK(c.env_name() == "flocking-copy");
  CHECK(c.sections().num_agents() == 4);
  CHECK(spa::make_env(c)->num_agents() == 4);
}

TEST_CASE("experiment: a run's n-rules follow another env.num_agents, its own choices stay",
          "[experiment]") {
  // a run at n = 6: spawn radius n/2, d_arr n, th_f n/2, APF d_arr and beta_nav = 1/d_arr, all
  // recorded resolved; its spawn radius given by hand
  spa::ExperimentConfig run = spa::load_experiment(std::nullopt, {"env.num_agents=6", "env.spawn_radius=4"});
  REQUIRE(*flocking(run).env.arrival_distance == 6.0);
  REQUIRE(*flocking(run).apf.beta_nav == Approx(1.0 / 6.0));
  const spa::ExperimentConfig back = spa::with_n_rules_restored(run);
  CHECK_FALSE(flocking(back).env.arrival_distance.has_value());
  CHECK_FALSE(flocking(back).env.flock_threshold.has_value());
  CHECK_FALSE(flocking(back).apf.arrival_distance.has_value());
  CHECK_FALSE(flocking(back).apf.beta_nav.has_value());
  CHECK_FALSE(flocking(back).boids.arrival_distance.has_value());
  CHECK(*flocking(back).env.spawn_radius == 4.0);  // not the rule's 3: kept
  // evaluated at n = 12 the rules give 12's values; at n = 6 the run's own, exactly
  const auto at12 = spa::load_experiment(std::nullopt, {"env.num_agents=12"}, {}, back);
  CHECK(*flocking(at12).env.arrival_distance == 12.0);
  CHECK(*flocking(at12).env.flock_threshold == 6.0);
  CHECK(*flocking(at12).apf.beta_nav == Approx(1.0 / 12.0));
  CHECK(*flocking(at12).env.spawn_radius == 4.0);
  CHECK(*flocking(at12).env.map_size == 36.0);
  // and a run whose lengths all follow n, at n = 48, beyond env.area_scaling_from = 24: the map
  // too grows like sqrt(n / 24)
  const auto auto6 = spa::with_n_rules_restored(spa::load_experiment(std::nullopt, {"env.num_agents=6"}));
  CHECK_FALSE(flocking(auto6).env.map_size.has_value());
  const auto at48 = spa::load_experiment(std::nullopt, {"env.num_agents=48"}, {}, auto6);
  CHECK(*flocking(at48).env.map_size == Approx(36.0 * std::sqrt(2.0)));
  CHECK(*flocking(at48).env.arrival_distance == Approx(24.0 * std::sqrt(2.0)));
  // the spawn method follows n too: recorded whole_set at 6, back to auto, sequential at 48;
  // one chosen by hand stays
  CHECK(flocking(back).env.spawn == spa::SpawnMethod::kAuto);
  CHECK(flocking(at48).env.spawn == spa::SpawnMethod::kSequential);
  CHECK(flocking(at12).env.spawn == spa::SpawnMethod::kWholeSet);
  const auto chosen = spa::with_n_rules_restored(
      spa::load_experiment(std::nullopt, {"env.num_agents=6", "env.spawn=sequential"}));
  CHECK(flocking(chosen).env.spawn == spa::SpawnMethod::kSequential);
  const auto at6 = spa::load_experiment(std::nullopt, {}, {}, back);
  CHECK(*flocking(at6).env.arrival_distance == *flocking(run).env.arrival_distance);
  CHECK(*flocking(at6).apf.beta_nav == *flocking(run).apf.beta_nav);
  // a d_arr chosen by hand keeps the APF's and boids' values too
  run = spa::load_experiment(std::nullopt, {"env.num_agents=6", "env.arrival_distance=5"});
  const auto kept = spa::with_n_rules_restored(run);
  CHECK(*flocking(kept).env.arrival_distance == 5.0);
  CHECK(flocking(kept).apf.arrival_distance.has_value());
}

TEST_CASE("experiment: config.json stores the n-rules as rules, their values beside", "[experiment]") {
  // a run at n = 6 whose spawn radius was chosen by hand
  const spa::ExperimentConfig run = spa::load_experiment(std::nullopt, {"env.num_agents=6", "env.spawn_radius=4"});
  const spa::Json doc = spa::run_document(run);
  // the rules as "auto", the values they had beside; a number given by hand stays a number
  CHECK(doc.at("env").at("arrival_distance") == "auto");
  CHECK(doc.at("env").at("map_size") == "auto");
  CHECK(doc.at("env").at("spawn") == "auto");
  CHECK(doc.at("apf").at("beta_nav") == "auto");
  CHECK(doc.at("env").at("spawn_radius") == 4.0);
  CHECK(doc.at("resolved").at("env").at("arrival_distance") == 6.0);
  CHECK(doc.at("resolved").at("env").at("flock_threshold") == 3.0);
  CHECK(doc.at("resolved").at("env").at("map_size") == 36.0);
  CHECK(doc.at("resolved").at("env").at("spawn") == "whole_set");
  CHECK(doc.at("resolved").at("apf").at("beta_nav") == Approx(1.0 / 6.0));
  CHECK_FALSE(doc.at("resolved").at("env").contains("spawn_radius"));
  // read back for flying: the rules stay rules, so at n = 12 they take 12's values
  const spa::ExperimentConfig back = spa::run_config_from_json(doc);
  CHECK_FALSE(flocking(back).env.arrival_distance.has_value());
  CHECK(*flocking(back).env.spawn_radius == 4.0);
  const auto at12 = spa::load_experiment(std::nullopt, {"env.num_agents=12"}, {}, back);
  CHECK(*flocking(at12).env.arrival_distance == 12.0);
  CHECK(*flocking(at12).env.spawn_radius == 4.0);
  // and a run whose lengths all follow n, at 48: the sqrt(n) arena and the sequential spawn
  const auto rules6 = spa::run_config_from_json(spa::run_document(spa::load_experiment(std::nullopt, {"env.num_agents=6"})));
  const auto at48 = spa::load_experiment(std::nullopt, {"env.num_agents=48"}, {}, rules6);
  CHECK(*flocking(at48).env.map_size == Approx(36.0 * std::sqrt(2.0)));
  CHECK(flocking(at48).env.spawn == spa::SpawnMethod::kSequential);
  // at the run's own n every value is the run's, and the document reads as it always did
  CHECK(spa::to_json(spa::resolved(back)) == spa::to_json(run));
  CHECK(spa::to_json(spa::experiment_from_json(doc)) == spa::to_json(run));
  // a config.json of before (the numbers recorded) reads the same way, its rules restored
  const spa::ExperimentConfig old = spa::run_config_from_json(spa::to_json(run));
  CHECK(spa::to_json(old) == spa::to_json(back));
}

TEST_CASE("experiment: mpe-spread's document, defaults, policies and n-rule", "[experiment]") {
  const spa::ExperimentConfig c("mpe-spread");
  CHECK(c.env_name() == "mpe-spread");
  const spa::Json doc = spa::to_json(c);
  CHECK(doc.at("env_name") == "mpe-spread");
  CHECK(doc.contains("spread"));
  CHECK_FALSE(doc.contains("apf"));
  // the entry's patch over the generic defaults
  CHECK(c.train.prior == "nearest-landmark");
  CHECK(c.train.episodes == 30000);
  CHECK(spa::policy_names(c) == std::vector<std::string>{"nearest-landmark", "assignment"});
  for (const auto& name : spa::policy_names(c)) CHECK(spa::make_policy(name, c)->name() == name);
  const auto env = spa::make_env(c);
  CHECK(env->num_agents() == 3);
  CHECK(env->observation_spec().dim() == 18);  // MPE2's simple_spread at N = 3
  CHECK(env->action_spec().dim() == 5);
  // a document names its env; it round-trips
  CHECK(spa::to_json(spa::experiment_from_json(doc)) == spa::to_json(spa::resolved(c)));
  // num_landmarks follows N unless given: recorded resolved, restored to auto
  const auto run = spa::load_experiment(std::nullopt, {"env.num_agents=4"}, {}, {}, "", "mpe-spread");
  CHECK(spa::to_json(run).at("env").at("num_landmarks") == 4);
  const auto at6 = spa::load_experiment(std::nullopt, {"env.num_agents=6"}, {}, spa::with_n_rules_restored(run));
  CHECK(spa::to_json(at6).at("env").at("num_landmarks") == 6);
}

TEST_CASE("experiment: what belongs to another env is refused naming it", "[experiment]") {
  const auto spread = [](std::vector<std::string> sets) {
    return spa::load_experiment(std::nullopt, sets, {}, {}, "", "mpe-spread");
  };
  CHECK_THROWS_WITH(spread({"env.num_obstacles=3"}),
                    Catch::StartsWith("invalid env.num_obstacles: a field of env flocking, and this "
                                      "experiment's env is mpe-spread"));
  CHECK_THROWS_WITH(spread({"apf.beta_nav=0.2"}), Catch::StartsWith("invalid apf.beta_nav: a field of env flocking"));
  CHECK_THROWS_WITH(spread({"train.prior=apf"}),
                    "invalid train.prior = apf: expected one of nearest-landmark | assignment (the priors "
                    "of env mpe-spread); apf is a prior of env flocking");
  CHECK_THROWS_WITH(spread({"env.typo=1"}), Catch::Contains("no config key 'env.typo'"));
  CHECK_THROWS_WITH(spa::load_experiment(std::nullopt, {"env.local_ratio=0.1"}),
                    Catch::StartsWith("invalid env.local_ratio: a field of env mpe-spread"));
  spa::ExperimentConfig c("mpe-spread");
  CHECK_THROWS_WITH(spa::apply_patch(spa::Json{{"olfati_saber", spa::Json::object()}}, c),
                    Catch::StartsWith("invalid olfati_saber: a field of env flocking"));
  CHECK_THROWS_WITH(spa::apply_patch(spa::Json{{"env", {{"num_obstacles", 2}}}}, c),
                    Catch::StartsWith("invalid env.num_obstacles: a field of env flocking"));
  CHECK_THROWS_WITH(spa::apply_patch(spa::Json{{"env_name", "flocking"}}, c),
                    Catch::Contains("this experiment's env is mpe-spread"));
  CHECK_THROWS_WITH(spa::make_policy("apf", c), Catch::EndsWith("apf flies env flocking"));
  CHECK_THROWS_WITH(spa::preset_patch("literal", "mpe-spread"), Catch::Equals("invalid --preset = literal: env mpe-spread has no presets; literal is a preset of env flocking"));
  CHECK_THROWS_WITH(spa::flocking(c), "this needs env flocking, and the experiment's env is mpe-spread");
  // a run's env stays: --env of another is refused, the same one accepted
  CHECK_THROWS_WITH(spa::load_experiment(std::nullopt, {}, {}, c, "", "flocking", true),
                    Catch::StartsWith("--env flocking: the run was trained on env mpe-spread"));
  CHECK(spa::load_experiment(std::nullopt, {}, {}, c, "", "mpe-spread", true).env_name() == "mpe-spread");
  // another env's field under a run: the run's env, which --env cannot change
  CHECK_THROWS_WITH(spa::load_experiment(std::nullopt, {"env.num_obstacles=3"}, {}, c, "", "", true),
                    Catch::Contains("this run's env is mpe-spread") &&
                        Catch::EndsWith("a run flies only the env it was trained on)"));
  // BC trains no critic: the attention network (a critic's) is refused for it
  CHECK_THROWS_WITH(spa::load_experiment(std::nullopt, {"learner.algo=bc", "learner.network=attention",
                                                        "learner.backend=torch", "env.neighbours=2"}),
                    Catch::StartsWith("invalid learner.network = attention with learner.algo = bc"));
  // the set network needs the others as a set
  CHECK_THROWS_WITH(spread({"learner.network=set"}), Catch::Contains("env.others_as_set"));
  CHECK_NOTHROW(spread({"learner.network=set", "env.num_agent_neighbors=2", "env.others_as_set=true"}));
}

namespace {

// an env's sections that declare no field rows (as examples/custom_env's): two plain sections
struct PlainSections final : spa::EnvSections {
  double radius = 0.5;
  int steps = 7;
  std::unique_ptr<spa::EnvSections> clone() const override { return std::make_unique<PlainSections>(*this); }
  std::vector<std::string> section_names() const override { return {"env", "ctrl"}; }
  void write(spa::Json& doc) const override {
    doc["env"] = {{"radius", radius}};
    doc["ctrl"] = {{"steps", steps}};
  }
  void apply(const std::string&, const spa::Json&) override {}
  void validate() const override {}
  int num_agents() const override { return 1; }
  std::unique_ptr<spa::MultiAgentEnv> make_env() const override { return nullptr; }
  std::unique_ptr<spa::Policy> make_policy(const std::string&) const override { return nullptr; }
};

}  // namespace

TEST_CASE("experiment: an env that declares no field rows gets one per field it writes", "[experiment]") {
  const auto rows = PlainSections().field_rows();
  REQUIRE(rows.size() == 2);
  CHECK(rows[0].name == "env.radius");
  CHECK(rows[0].value == "0.5");
  CHECK(rows[1].name == "ctrl.steps");
  CHECK(rows[1].value == "7");
  CHECK(rows[1].help == "(no help declared by the env)");
  // the built-in envs keep their own declared rows (units, checks, meanings)
  const auto spread = spa::ExperimentConfig("mpe-spread").sections().field_rows();
  REQUIRE_FALSE(spread.empty());
  CHECK_FALSE(spread.front().help.empty());
  CHECK(spread.front().help != "(no help declared by the env)");
}

TEST_CASE("experiment: a run's config.json with a bad value is named with the file", "[experiment]") {
  const auto dir = std::filesystem::temp_directory_path() / "spa_experiment_test_run";
  std::filesystem::create_directories(dir);
  spa::Json doc = spa::run_document(spa::load_experiment(std::nullopt, {}));
  doc["env"]["num_agents"] = 0;
  const auto file = dir / "config.json";
  spa::write_file_atomic(file, doc.dump(2));
  const std::string head = "'" + file.string() + "': invalid env.num_agents = 0";
  CHECK_THROWS_WITH(spa::run_config_from_file(file), Catch::StartsWith(head));
  CHECK_THROWS_WITH(spa::experiment_from_file(file), Catch::StartsWith(head));
  doc["env"]["num_agents"] = 3;
  spa::write_file_atomic(file, doc.dump(2));
  CHECK(spa::experiment_from_file(file).sections().num_agents() == 3);
  std::filesystem::remove_all(dir);
}

namespace {

struct RowSections {
  int seen = 7;
};
struct NamedStill final : spa::Policy {
  explicit NamedStill(int v) : value(v) {}
  std::string name() const override { return "still " + std::to_string(value); }
  void act(const spa::AgentArray& obs, spa::AgentArray& actions) override { actions.setZero(obs.rows(), 1); }
  std::unique_ptr<spa::Policy> clone() const override { return std::make_unique<NamedStill>(value); }
  int value;
};
const spa::PolicyRow<RowSections> kRows[] = {
    {"a", "a (a prior)", true, [](const RowSections& s) -> std::unique_ptr<spa::Policy> { return std::make_unique<NamedStill>(s.seen); }},
    {"b", "b (not one)", false, [](const RowSections&) -> std::unique_ptr<spa::Policy> { return std::make_unique<NamedStill>(2); }},
    {"c", "c (a prior)", true, [](const RowSections&) -> std::unique_ptr<spa::Policy> { return std::make_unique<NamedStill>(3); }},
};

}  // namespace

TEST_CASE("experiment: an entry's policies from table rows: order, priors, factories", "[experiment]") {
  spa::EnvEntry e;
  spa::add_policies(e, kRows);
  CHECK(e.policies == std::vector<std::string>{"a", "b", "c"});
  CHECK(e.policy_help == std::vector<std::string>{"a (a prior)", "b (not one)", "c (a prior)"});
  CHECK(e.priors == std::vector<std::string>{"a", "c"});
  const RowSections s;
  CHECK(dynamic_cast<NamedStill&>(*spa::make_policy_from(kRows, s, "rows", "a")).value == 7);
  CHECK(dynamic_cast<NamedStill&>(*spa::make_policy_from(kRows, s, "rows", "c")).value == 3);
  CHECK_THROWS_WITH(spa::make_policy_from(kRows, s, "rows", "d"), "the rows env has no policy 'd'");
}
