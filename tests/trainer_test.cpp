#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "spa/core/run_dir.hpp"
#include "spa/learn/checkpoint_file.hpp"
#include "spa/learn/replay_buffer.hpp"
#include "spa/learn/trainer.hpp"
#include "learn_test_support.hpp"
#include "test_files.hpp"

namespace fs = std::filesystem;

namespace {

using spa::test::slurp;

int lines(const fs::path& p) {
  const auto text = slurp(p);
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

fs::path fresh_dir(const std::string& name) { return spa::test::fresh_dir("spa_trainer_test_" + name); }

spa::LearnerConfig tiny_learner(const std::string& algo) {
  spa::LearnerConfig c;
  spa::apply_algo_preset(algo, c);
  c.actor_hidden = {16, 16};
  c.critic_hidden = {16, 16};
  c.batch_size = 8;
  c.warmup_transitions = 40;
  c.buffer_capacity = 2000;
  c.angle_component = 1;  // the stand-in env's actions are (thrust, angle)
  return c;
}

spa::TrainConfig tiny_train(std::int64_t episodes) {
  spa::TrainConfig t;
  t.episodes = episodes;
  t.seed = 3;
  t.eval_every = 5;
  t.eval_episodes = 3;
  t.save_every = 6;
  t.bc_episodes = 6;
  t.bc_iterations = 300;
  t.bc_eval_every = 100;
  t.bc_save_every = 150;
  return t;
}

// a PointFlockEnv behind the interface; the test envs below change step (and reset) only
class PointFlockWrapper : public spa::MultiAgentEnv {
 public:
  int num_agents() const override { return env_.num_agents(); }
  const spa::BoxSpec& observation_spec() const override { return env_.observation_spec(); }
  const spa::BoxSpec& action_spec() const override { return env_.action_spec(); }
  int max_episode_steps() const override { return env_.max_episode_steps(); }
  const spa::EpisodeSpec& episode_spec() const override { return env_.episode_spec(); }
  const spa::AgentArray& reset(std::uint64_t seed) override { return env_.reset(seed); }

 protected:
  spa::test::PointFlockEnv env_;
};

// sets *flag on its k-th step (per instance: the evaluator's copies count their own steps)
class StopAtStep final : public PointFlockWrapper {
 public:
  StopAtStep(std::atomic<bool>* flag, int k) : flag_(flag), k_(k) {}
  const spa::StepResult& step(const spa::AgentArray& a) override {
    if (++steps_ == k_) flag_->store(true);
    return env_.step(a);
  }
  std::unique_ptr<spa::MultiAgentEnv> clone() const override {
    return std::make_unique<StopAtStep>(flag_, k_);  // a fresh count
  }

 private:
  std::atomic<bool>* flag_;
  int k_;
  int steps_ = 0;
};

// turns every reward into NaN from its k-th step on (per instance), as a diverging reward
// model or a bug upstream would
class NanRewardsAfter final : public PointFlockWrapper {
 public:
  explicit NanRewardsAfter(int k) : k_(k) {}
  const spa::StepResult& step(const spa::AgentArray& a) override {
    result_ = env_.step(a);
    if (++steps_ >= k_) result_.rewards.setConstant(std::numeric_limits<double>::quiet_NaN());
    return result_;
  }
  std::unique_ptr<spa::MultiAgentEnv> clone() const override {
    return std::make_unique<NanRewardsAfter>(k_);
  }

 private:
  spa::StepResult result_;
  int k_;
  int steps_ = 0;
};

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> cells;
  std::istringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
  return cells;
}

// what the trainer's own env saw: every observation it returned and every action it was given
struct EnvLog {
  std::vector<spa::AgentArray> obs_before, actions, obs_after;
  std::vector<Eigen::ArrayXd> rewards;
  std::vector<bool> terminated, truncated;
};

// records into `log` when it is the trainer's copy: the first clone of the instance a test
// makes; the evaluator's clones (of the trainer's copy) do not record
class RecordingEnv final : public PointFlockWrapper {
 public:
  explicit RecordingEnv(std::shared_ptr<EnvLog> log, bool recording = false)
      : log_(std::move(log)), recording_(recording) {}
  const spa::AgentArray& reset(std::uint64_t seed) override {
    const auto& obs = env_.reset(seed);
    last_obs_ = obs;
    return obs;
  }
  const spa::StepResult& step(const spa::AgentArray& a) override {
    const auto& r = env_.step(a);
    if (recording_) {
      log_->obs_before.push_back(last_obs_);
      log_->actions.push_back(a);
      log_->obs_after.push_back(r.observations);
      log_->rewards.push_back(r.rewards);
      log_->terminated.push_back(r.terminated);
      log_->truncated.push_back(r.truncated);
    }
    last_obs_ = r.observations;
    return r;
  }
  std::unique_ptr<spa::MultiAgentEnv> clone() const override {
    const bool first = !recording_ && !handed_out_;
    handed_out_ = true;
    return std::make_unique<RecordingEnv>(log_, first);
  }

 private:
  std::shared_ptr<EnvLog> log_;
  bool recording_;
  mutable bool handed_out_ = false;
  spa::AgentArray last_obs_;
};

// the run's outputs are byte-identical to a reference run's
void check_same_outputs(const fs::path& reference, const fs::path& run) {
  for (const char* file : {"metrics/train.csv", "metrics/eval.csv", "checkpoints/latest.ckpt"}) {
    INFO(file);
    const bool same = slurp(reference / file) == slurp(run / file);
    CHECK(same);
  }
}

}  // namespace

TEST_CASE("trainer: training seeds are disjoint from evaluation seeds", "[trainer]") {
  const auto s = spa::training_episode_seed(7, 123);
  CHECK(s == ((std::uint64_t{1} << 62) | (std::uint64_t{7} << 32) | 123));
  CHECK(s >= (std::uint64_t{1} << 62));
}

TEST_CASE("trainer: every algo runs at a tiny budget and writes its outputs", "[trainer]") {
  spa::test::PointFlockEnv env;
  spa::test::SteerToTarget mu;
  for (const char* algo : {"maddpg", "spa-marl", "spa-marl-actor", "spa-marl-critic", "naive-spa",
                           "bc"}) {
    INFO(algo);
    const auto dir = fresh_dir(algo);
    spa::Trainer trainer(tiny_learner(algo), tiny_train(12), env, mu, dir);
    int reports = 0;
    spa::TrainProgress last;
    const auto result = trainer.run([&](const spa::TrainProgress& p) {
      ++reports;
      last = p;
    });
    CHECK(result.status == spa::TrainStatus::kCompleted);
    CHECK(fs::exists(dir / "results.json"));
    CHECK(fs::exists(dir / "checkpoints" / "latest.ckpt"));
    const bool bc = std::string(algo) == "bc";
    CHECK(lines(dir / "metrics" / "train.csv") == 1 + (bc ? 6 : 12));
    // RL: evaluations at 5, 10 and the final one at 12; BC: at 100, 200, 300 iterations
    CHECK(lines(dir / "metrics" / "eval.csv") == 1 + 3);
    CHECK(reports > 0);
    CHECK(last.has_eval);
    if (bc) {
      CHECK(result.iterations == 300);
      CHECK(last.phase == spa::TrainPhase::kFit);
    } else {
      CHECK(result.updates > 0);
      CHECK(fs::exists(dir / "checkpoints" / "episode_000000006.ckpt"));
      CHECK(std::isfinite(last.critic_loss));
    }
    auto policy = spa::load_trained_policy(dir, &env);
    spa::AgentArray actions;
    policy->act(env.reset(1), actions);
    CHECK((actions.abs() <= 1.0).all());
  }
}

TEST_CASE("trainer: train.csv's outcomes, eval.csv's columns and the success window follow the env's spec",
          "[trainer]") {
  spa::test::PointFlockEnv env(3, 20, 0.3);  // a wide arrival radius: some episodes succeed
  spa::test::SteerToTarget mu;
  const auto dir = fresh_dir("spec");
  spa::TrainConfig tc = tiny_train(12);
  tc.progress_window = 100;
  spa::Trainer trainer(tiny_learner("spa-marl"), tc, env, mu, dir);
  spa::TrainProgress last;
  trainer.run([&](const spa::TrainProgress& p) { last = p; });
  std::istringstream train(slurp(dir / "metrics" / "train.csv"));
  std::string line;
  std::getline(train, line);
  std::map<std::string, int> outcomes;
  while (std::getline(train, line)) {
    const auto cells = spa::split_csv_line(line);
    REQUIRE(cells.size() > 2);
    ++outcomes[cells[2]];
  }
  for (const auto& [name, count] : outcomes) {
    INFO(name);
    CHECK((name == "success" || name == "out_of_bounds" || name == "timeout"));
  }
  INFO("success " << outcomes["success"] << ", out of bounds " << outcomes["out_of_bounds"]);
  CHECK(outcomes["success"] > 0);
  CHECK(last.recent_success_rate == Approx(outcomes["success"] / 12.0));
  std::istringstream eval(slurp(dir / "metrics" / "eval.csv"));
  std::getline(eval, line);
  CHECK(line == "episode,env_steps,updates,iteration,success_rate,success_rate_se,out_of_bounds_rate,"
                "out_of_bounds_rate_se,reward,reward_se,time_steps,time_steps_se,thrust,thrust_se");
  CHECK(last.last_eval.names == env.episode_spec().metric_names());
}

TEST_CASE("trainer: learner.log_q_mu adds train.csv's q_mu and changes nothing else",
          "[trainer]") {
  spa::test::PointFlockEnv env;
  spa::test::SteerToTarget mu;
  auto run = [&](bool log_q_mu) {
    auto cfg = tiny_learner("maddpg");
    cfg.log_q_mu = log_q_mu;
    const auto dir = fresh_dir(log_q_mu ? "log_q_mu_on" : "log_q_mu_off");
    spa::Trainer trainer(cfg, tiny_train(12), env, mu, dir);
    REQUIRE(trainer.run().status == spa::TrainStatus::kCompleted);
    return dir;
  };
  const auto off = run(false), on = run(true);
  CHECK(slurp(off / "metrics" / "eval.csv") == slurp(on / "metrics" / "eval.csv"));
  // train.csv: every column but the last (q_mu) equal; q_mu empty-valued (nan) when off
  std::istringstream a(slurp(off / "metrics" / "train.csv")), b(slurp(on / "metrics" / "train.csv"));
  std::string la, lb;
  std::getline(a, la);
  std::getline(b, lb);
  CHECK(la == lb);
  const auto header = split_csv(la);
  REQUIRE(header.back() == "q_mu");
  const auto updates_col = std::find(header.begin(), header.end(), "updates") - header.begin();
  int rows = 0, with_updates = 0;
  while (std::getline(a, la) && std::getline(b, lb)) {
    ++rows;
    auto ca = split_csv(la), cb = split_csv(lb);
    REQUIRE(ca.size() == header.size());
    REQUIRE(cb.size() == header.size());
    CHECK(ca.back() == "nan");
    const std::string q_on = cb.back();
    ca.pop_back();
    cb.pop_back();
    CHECK(ca == cb);
    if (std::stoi(cb[updates_col]) > 0) {
      ++with_updates;
      CHECK(std::isfinite(std::stod(q_on)));
    } else {
      CHECK(q_on == "nan");
    }
  }
  CHECK(rows == 12);
  CHECK(with_updates > 0);
}

TEST_CASE("trainer: the buffer holds o, the noisy action sent, r, o' and mu(o), mu(o') in line",
          "[trainer]") {
  auto log = std::make_shared<EnvLog>();
  RecordingEnv env(log);
  spa::test::SteerToTarget mu;
  auto cfg = tiny_learner("spa-marl");
  cfg.noise_sigma = 0.3;  // large enough that clipping and wrapping happen
  const auto dir = fresh_dir("buffer_in_line");
  spa::Trainer trainer(cfg, tiny_train(12), env, mu, dir);
  REQUIRE(trainer.run().status == spa::TrainStatus::kCompleted);

  const auto steps = static_cast<std::int64_t>(log->actions.size());
  REQUIRE(steps > cfg.warmup_transitions);
  REQUIRE(steps < cfg.buffer_capacity);  // nothing overwritten: row t is env step t
  spa::CheckpointReader in(dir / "checkpoints" / "latest.ckpt");
  const auto state = nlohmann::json::parse(in.get_text("state.json"));
  const int n = env.num_agents(), O = 8, A = 2;
  spa::ReplayBuffer buffer(cfg.buffer_capacity, n, O, A);
  buffer.restore_layout(state.at("buffer_layout").get<std::vector<std::int64_t>>());
  for (const auto& f : buffer.fields()) in.get(f.name, f.data, f.bytes);
  REQUIRE(buffer.size() == steps);

  auto same = [](const float* stored, const spa::AgentArray& x) {
    for (Eigen::Index k = 0; k < x.size(); ++k)
      if (stored[k] != static_cast<float>(x.data()[k])) return false;
    return true;
  };
  int clipped = 0, wrapped_side = 0, bad_rows = 0;
  spa::AgentArray mu_o, mu_next;
  for (std::int64_t t = 0; t < steps; ++t) {
    mu.act(log->obs_before[t], mu_o);
    mu.act(log->obs_after[t], mu_next);
    const bool ok = same(buffer.obs(t), log->obs_before[t]) &&
                    same(buffer.actions(t), log->actions[t]) &&
                    same(buffer.next_obs(t), log->obs_after[t]) &&
                    same(buffer.mu_action(t), mu_o) && same(buffer.mu_next_action(t), mu_next) &&
                    buffer.terminated(t) == log->terminated[t] &&
                    buffer.truncated(t) == log->truncated[t];
    bool rewards_ok = true;
    for (int i = 0; i < n; ++i)
      rewards_ok = rewards_ok && buffer.rewards(t)[i] == static_cast<float>(log->rewards[t][i]);
    if (!ok || !rewards_ok) ++bad_rows;
    // the action sent: thrust clipped into [-1, 1], the angle wrapped into [-1, 1)
    for (int i = 0; i < n; ++i) {
      const double u0 = log->actions[t](i, 0), u1 = log->actions[t](i, 1);
      CHECK(u0 >= -1.0);
      CHECK(u0 <= 1.0);
      CHECK(u1 >= -1.0);
      CHECK(u1 < 1.0);
      clipped += std::fabs(u0) == 1.0 ? 1 : 0;
      wrapped_side += u1 < -0.9 || u1 > 0.9 ? 1 : 0;
    }
  }
  CHECK(bad_rows == 0);
  CHECK(clipped > 0);       // the noise pushed thrust past the box and it was clipped, not dropped
  CHECK(wrapped_side > 0);  // and headings near +-pi occur
}

TEST_CASE("trainer: noise sigma per episode, warm-up and update period as configured",
          "[trainer]") {
  spa::test::PointFlockEnv env;
  spa::test::SteerToTarget mu;
  auto cfg = tiny_learner("maddpg");
  cfg.noise_sigma = 0.4;
  cfg.noise_decay = 0.8;
  cfg.noise_sigma_min = 0.1;
  cfg.warmup_transitions = 51;  // a multiple of the period: the first update is at exactly the warm-up
  cfg.update_every = 3;
  const auto dir = fresh_dir("sigma_warmup_period");
  spa::Trainer trainer(cfg, tiny_train(12), env, mu, dir);
  REQUIRE(trainer.run().status == spa::TrainStatus::kCompleted);

  std::istringstream csv(slurp(dir / "metrics" / "train.csv"));
  std::string line;
  std::getline(csv, line);
  const auto header = split_csv(line);
  auto col = [&](const char* name) {
    return std::find(header.begin(), header.end(), name) - header.begin();
  };
  const auto c_episode = col("episode"), c_length = col("length"), c_updates = col("updates"),
             c_sigma = col("noise_sigma");
  std::int64_t steps = 0;
  int rows = 0;
  while (std::getline(csv, line)) {
    const auto cells = split_csv(line);
    const int e = std::stoi(cells[c_episode]);
    // sigma_e = max(sigma_min, sigma * decay^e): 0.4, 0.32, 0.256, 0.2048, 0.16384, 0.131072, 0.1, ...
    CHECK(std::stod(cells[c_sigma]) == Approx(std::max(0.1, 0.4 * std::pow(0.8, e))).epsilon(1e-6));
    // an update after env step t (1-based) when t >= warm-up and t % update_every == 0
    const std::int64_t first = steps + 1, last = steps + std::stoi(cells[c_length]);
    int expected = 0;
    for (std::int64_t t = first; t <= last; ++t)
      expected += t >= cfg.warmup_transitions && t % cfg.update_every == 0 ? 1 : 0;
    INFO("episode " << e << ", env steps " << first << ".." << last);
    CHECK(std::stoi(cells[c_updates]) == expected);
    steps = last;
    ++rows;
  }
  CHECK(rows == 12);
  CHECK(steps > cfg.warmup_transitions);  // the warm-up ended inside the run
}

TEST_CASE("trainer: N episodes straight equal N/2 + resume + N/2, byte for byte", "[trainer]") {
  spa::test::PointFlockEnv env;
  spa::test::SteerToTarget mu;
  for (const char* algo : {"spa-marl", "bc"}) {
    INFO(algo);
    const auto lc = tiny_learner(algo);
    auto train_full = tiny_train(16);
    auto train_half = tiny_train(8);
    if (std::string(algo) == "bc") {
      train_half.bc_iterations = 140;  // stops inside the fit phase
    }
    const auto straight = fresh_dir(std::string("straight_") + algo);
    spa::Trainer(lc, train_full, env, mu, straight).run();

    const auto split = fresh_dir(std::string("split_") + algo);
    spa::Trainer(lc, train_half, env, mu, split).run();
    {
      spa::Trainer resumed(lc, train_full, env, mu, split);
      resumed.resume(split);
      resumed.run();
    }
    check_same_outputs(straight, split);
  }
}

TEST_CASE("trainer: a stop flag mid-episode checkpoints, and resuming is exact", "[trainer]") {
  spa::test::SteerToTarget mu;
  spa::test::PointFlockEnv env;
  const auto lc = tiny_learner("spa-marl");
  const auto tc = tiny_train(10);
  const auto straight = fresh_dir("stop_straight");
  spa::Trainer(lc, tc, env, mu, straight).run();

  std::atomic<bool> stop{false};
  StopAtStep stopping(&stop, 37);
  const auto dir = fresh_dir("stop_split");
  const auto r = spa::Trainer(lc, tc, stopping, mu, dir).run({}, &stop);
  CHECK(r.status == spa::TrainStatus::kInterrupted);
  CHECK(r.env_steps == 37);
  CHECK_THAT(slurp(dir / "results.json"), Catch::Contains("interrupted"));
  spa::Trainer resumed(lc, tc, env, mu, dir);
  resumed.resume(dir / "checkpoints" / "latest.ckpt");
  CHECK(resumed.run().status == spa::TrainStatus::kCompleted);
  check_same_outputs(straight, dir);
}

TEST_CASE("trainer: Ornstein-Uhlenbeck noise runs, and a stop mid-episode resumes exactly",
          "[trainer]") {
  spa::test::SteerToTarget mu;
  spa::test::PointFlockEnv env;
  auto lc = tiny_learner("maddpg");
  lc.noise_type = spa::NoiseType::kOu;
  lc.noise_sigma = 0.2;
  const auto tc = tiny_train(8);
  const auto straight = fresh_dir("ou_straight");
  spa::Trainer(lc, tc, env, mu, straight).run();
  // the process state must travel in the checkpoint: stop inside an episode, mid-process
  std::atomic<bool> stop{false};
  StopAtStep stopping(&stop, 29);
  const auto dir = fresh_dir("ou_split");
  CHECK(spa::Trainer(lc, tc, stopping, mu, dir).run({}, &stop).status ==
        spa::TrainStatus::kInterrupted);
  spa::Trainer resumed(lc, tc, env, mu, dir);
  resumed.resume(dir);
  resumed.run();
  check_same_outputs(straight, dir);
  // and it is not the Gaussian noise
  auto gaussian = lc;
  gaussian.noise_type = spa::NoiseType::kGaussian;
  const auto g = fresh_dir("ou_gaussian");
  spa::Trainer(gaussian, tc, env, mu, g).run();
  CHECK(slurp(g / "metrics" / "train.csv") != slurp(straight / "metrics" / "train.csv"));
}

TEST_CASE("trainer: a pack of seeds gives every seed the outputs of its own run, byte for byte",
          "[trainer][pack]") {
  spa::test::PointFlockEnv env;
  spa::test::SteerToTarget mu;
  for (const char* algo : {"spa-marl", "maddpg", "bc"}) {
    INFO(algo);
    const auto lc = tiny_learner(algo);
    const std::vector<std::uint64_t> seeds = {3, 4, 11};
    std::vector<fs::path> alone, packed;
    std::vector<std::unique_ptr<spa::Trainer>> trainers;
    for (auto seed : seeds) {
      auto tc = tiny_train(9);
      tc.seed = seed;
      alone.push_back(fresh_dir(std::string("alone_") + algo + std::to_string(seed)));
      spa::Trainer(lc, tc, env, mu, alone.back()).run();
      packed.push_back(fresh_dir(std::string("packed_") + algo + std::to_string(seed)));
      trainers.push_back(std::make_unique<spa::Trainer>(lc, tc, env, mu, packed.back()));
    }
    std::vector<spa::Trainer*> pack;
    for (auto& t : trainers) pack.push_back(t.get());
    std::vector<std::size_t> reported(seeds.size(), 0);
    const auto results = spa::Trainer::run_pack(
        pack, [&](std::size_t k, const spa::TrainProgress&) { ++reported.at(k); });
    for (std::size_t k = 0; k < seeds.size(); ++k) {
      INFO("seed " << seeds[k]);
      CHECK(results[k].status == spa::TrainStatus::kCompleted);
      CHECK(reported[k] > 0);
      check_same_outputs(alone[k], packed[k]);
      CHECK(slurp(alone[k] / "results.json") == slurp(packed[k] / "results.json"));
    }
    // the seeds really differ: a pack is not one run three times
    CHECK(slurp(packed[0] / "metrics" / "train.csv") != slurp(packed[1] / "metrics" / "train.csv"));
  }
}

TEST_CASE("trainer: a pack stopped mid-way and resumed equals the straight pack", "[trainer][pack]") {
  spa::test::SteerToTarget mu;
  spa::test::PointFlockEnv env;
  const auto lc = tiny_learner("spa-marl");
  auto make = [&](const std::string& tag, const spa::MultiAgentEnv& e,
                  std::vector<std::unique_ptr<spa::Trainer>>& out, std::vector<fs::path>& dirs,
                  bool fresh) {
    for (std::uint64_t seed : {5, 6}) {
      auto tc = tiny_train(10);
      tc.seed = seed;
      if (fresh) dirs.push_back(fresh_dir(tag + std::to_string(seed)));
      out.push_back(std::make_unique<spa::Trainer>(lc, tc, e, mu, dirs[out.size()]));
    }
  };
  auto raw = [](std::vector<std::unique_ptr<spa::Trainer>>& v) {
    std::vector<spa::Trainer*> p;
    for (auto& t : v) p.push_back(t.get());
    return p;
  };
  std::vector<std::unique_ptr<spa::Trainer>> straight;
  std::vector<fs::path> straight_dirs;
  make("pack_straight", env, straight, straight_dirs, true);
  spa::Trainer::run_pack(raw(straight));

  // the flag is raised on the first run's 45th step; every run of the pack stops after its round
  std::atomic<bool> stop{false};
  StopAtStep stopping(&stop, 45);
  std::vector<std::unique_ptr<spa::Trainer>> first;
  std::vector<fs::path> dirs;
  make("pack_split", stopping, first, dirs, true);
  const auto r = spa::Trainer::run_pack(raw(first), {}, &stop);
  for (const auto& x : r) {
    CHECK(x.status == spa::TrainStatus::kInterrupted);
    CHECK(x.env_steps == 45);
  }
  std::vector<std::unique_ptr<spa::Trainer>> second;
  make("pack_split", env, second, dirs, false);
  for (std::size_t k = 0; k < second.size(); ++k) second[k]->resume(dirs[k]);
  for (const auto& x : spa::Trainer::run_pack(raw(second)))
    CHECK(x.status == spa::TrainStatus::kCompleted);
  for (std::size_t k = 0; k < dirs.size(); ++k) check_same_outputs(straight_dirs[k], dirs[k]);
}

TEST_CASE("trainer: a numerical fault in a pack ends only that run", "[trainer][pack]") {
  spa::test::SteerToTarget mu;
  spa::test::PointFlockEnv env;
  auto lc = tiny_learner("spa-marl");
  auto tc = tiny_train(40);  // the NaN arrives at step 150, in episode 10 or so
  tc.eval_every = 0;
  const auto bad_dir = fresh_dir("pack_nan"), good_dir = fresh_dir("pack_good");
  spa::Trainer bad(lc, tc, NanRewardsAfter(150), mu, bad_dir);
  tc.seed = 4;
  spa::Trainer good(lc, tc, env, mu, good_dir);
  const auto r = spa::Trainer::run_pack({&bad, &good});
  CHECK(r[0].status == spa::TrainStatus::kNumericalFault);
  CHECK_THAT(r[0].error, Catch::Contains("critic loss nan"));
  CHECK(spa::read_json_file(bad_dir / "results.json").at("status") == "numerical_fault");
  CHECK(r[1].status == spa::TrainStatus::kCompleted);
  CHECK(r[1].episodes == 40);
}

TEST_CASE("trainer: the learner's periodic component must be the env's", "[trainer]") {
  // the stand-in env, declaring its action components as the cartesian flocking env does
  class NoPeriodic final : public spa::MultiAgentEnv {
   public:
    NoPeriodic() {
      spec_ = env_.action_spec();
      spec_.periodic = {false, false};
    }
    int num_agents() const override { return env_.num_agents(); }
    const spa::BoxSpec& observation_spec() const override { return env_.observation_spec(); }
    const spa::BoxSpec& action_spec() const override { return spec_; }
    int max_episode_steps() const override { return env_.max_episode_steps(); }
    const spa::EpisodeSpec& episode_spec() const override { return env_.episode_spec(); }
    const spa::AgentArray& reset(std::uint64_t seed) override { return env_.reset(seed); }
    const spa::StepResult& step(const spa::AgentArray& a) override { return env_.step(a); }
    std::unique_ptr<spa::MultiAgentEnv> clone() const override {
      return std::make_unique<NoPeriodic>();
    }

   private:
    spa::test::PointFlockEnv env_;
    spa::BoxSpec spec_;
  };
  const auto dir = fresh_dir("periodic");
  auto lc = tiny_learner("spa-marl");  // angle_component 1
  CHECK_THROWS_WITH(spa::Trainer(lc, tiny_train(2), NoPeriodic(), spa::test::SteerToTarget(), dir),
                    Catch::Contains("learner.angle_component = 1") &&
                        Catch::Contains("set learner.angle_component=auto (or -1)"));
  lc.angle_component = -1;
  CHECK_NOTHROW(spa::Trainer(lc, tiny_train(2), NoPeriodic(), spa::test::SteerToTarget(), dir));
  // auto, the default: the env's declared component, with no setting to keep in step
  lc.angle_component.reset();
  CHECK_NOTHROW(spa::Trainer(lc, tiny_train(2), NoPeriodic(), spa::test::SteerToTarget(), dir));
}

TEST_CASE("trainer: an env whose episode spec does not hold is refused before training", "[trainer]") {
  class BadSpec final : public PointFlockWrapper {
   public:
    BadSpec() : spec_(PointFlockWrapper::episode_spec()) { spec_.success_outcome = 7; }
    const spa::EpisodeSpec& episode_spec() const override { return spec_; }
    const spa::StepResult& step(const spa::AgentArray& a) override { return env_.step(a); }
    std::unique_ptr<spa::MultiAgentEnv> clone() const override { return std::make_unique<BadSpec>(*this); }

   private:
    spa::EpisodeSpec spec_;
  };
  const auto dir = fresh_dir("bad_spec");
  CHECK_THROWS_WITH(spa::Trainer(tiny_learner("spa-marl"), tiny_train(2), BadSpec(), spa::test::SteerToTarget(), dir),
                    Catch::Contains("success_outcome = 7"));
  CHECK(fs::is_empty(dir));
}

TEST_CASE("trainer: corrupted, truncated and mismatched checkpoints are rejected", "[trainer]") {
  spa::test::PointFlockEnv env;
  spa::test::SteerToTarget mu;
  const auto lc = tiny_learner("spa-marl");
  const auto tc = tiny_train(6);
  const auto dir = fresh_dir("bad");
  spa::Trainer(lc, tc, env, mu, dir).run();
  const auto good = dir / "checkpoints" / "latest.ckpt";
  auto try_resume = [&](const spa::LearnerConfig& l, const spa::MultiAgentEnv& e,
                        const fs::path& ckpt) {
    const auto other = fresh_dir("bad_resume");
    spa::Trainer t(l, tc, e, mu, other);
    t.resume(ckpt);
  };

  const auto truncated = dir / "truncated.ckpt";
  fs::copy_file(good, truncated);
  fs::resize_file(truncated, fs::file_size(good) / 2);
  CHECK_THROWS_WITH(try_resume(lc, env, truncated), Catch::Contains("truncated"));

  const auto corrupted = dir / "corrupted.ckpt";
  fs::copy_file(good, corrupted);
  {
    std::fstream f(corrupted, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(good) / 2));
    f.put('\x7f');
  }
  CHECK_THROWS_WITH(try_resume(lc, env, corrupted), Catch::Contains("corrupted"));

  auto other_gamma = lc;
  other_gamma.gamma = 0.9;
  CHECK_THROWS_WITH(try_resume(other_gamma, env, good),
                    Catch::Contains("learner.gamma") && Catch::Contains("another configuration"));
  // the per-agent MLP's fingerprint leaves out the set network's fields, as a build before them
  // wrote it, so that such checkpoints resume; a set network's names them
  const auto fingerprint = nlohmann::json::parse(spa::CheckpointReader(good).get_text("fingerprint"));
  CHECK_FALSE(fingerprint.at("learner").contains("network"));
  CHECK_FALSE(fingerprint.at("learner").contains("set_encoder"));
  CHECK(fingerprint.at("learner").contains("critic_hidden"));
  auto other_encoder = lc;
  other_encoder.set_encoder = {8};  // read by the set network only: no difference under mlp
  CHECK_NOTHROW(try_resume(other_encoder, env, good));
  spa::test::PointFlockEnv two_agents(2);
  CHECK_THROWS_WITH(try_resume(lc, two_agents, good), Catch::Contains("num_agents"));
  CHECK_THROWS_WITH(try_resume(lc, env, dir / "checkpoints" / "episode_000000006.ckpt"),
                    Catch::Contains("policy snapshot"));
  CHECK_THROWS_AS(spa::load_trained_policy(good, &two_agents), std::invalid_argument);
  CHECK_THROWS_AS(spa::load_trained_policy(truncated), std::invalid_argument);
  CHECK_THROWS_WITH(spa::Trainer(lc, tc, env, mu, dir / "missing"), Catch::Contains("does not exist"));
}

TEST_CASE("trainer: a non-finite loss stops the run and keeps the last good checkpoint", "[trainer]") {
  const auto dir = fresh_dir("nan");
  auto lc = tiny_learner("spa-marl");
  auto tc = tiny_train(40);
  tc.save_every = 2;
  tc.eval_every = 0;
  // the stand-in env's episodes last at most 20 steps: NaN arrives after a few checkpoints
  spa::Trainer trainer(lc, tc, NanRewardsAfter(150), spa::test::SteerToTarget(), dir);
  CHECK_THROWS_AS(trainer.run(), spa::NumericalFault);
  const auto results = spa::read_json_file(dir / "results.json");
  CHECK(results.at("status") == "numerical_fault");
  CHECK(results.at("error").get<std::string>().find("critic loss nan") != std::string::npos);
  // the checkpoint left behind was written before the fault: it loads, and its actors are finite
  REQUIRE(fs::exists(dir / "checkpoints" / "latest.ckpt"));
  auto policy = spa::load_trained_policy(dir);
  for (float w : policy->weights().params) REQUIRE(std::isfinite(w));
  CHECK(results.at("episodes").get<int>() > 0);
}

TEST_CASE("trainer: train.env_steps ends training with the episode that reaches it", "[trainer]") {
  spa::test::PointFlockEnv env;
  spa::test::SteerToTarget mu;
  // the straight run's episodes and their cumulative env steps, from train.csv's lengths
  const auto straight = fresh_dir("env_steps_straight");
  spa::Trainer(tiny_learner("spa-marl"), tiny_train(16), env, mu, straight).run();
  std::istringstream csv(spa::test::slurp(straight / "metrics" / "train.csv"));
  std::string line;
  std::getline(csv, line);  // header: episode,seed,outcome,length,...
  std::vector<std::int64_t> steps;
  while (std::getline(csv, line)) {
    std::istringstream row(line);
    std::string field;
    for (int k = 0; k < 4; ++k) std::getline(row, field, ',');
    steps.push_back((steps.empty() ? 0 : steps.back()) + std::stoll(field));
  }
  REQUIRE(steps.size() == 16);
  // a budget one step past the end of episode 5: training ends with episode 6
  auto tc = tiny_train(16);
  tc.env_steps = steps[4] + 1;
  const auto dir = fresh_dir("env_steps_budget");
  const auto r = spa::Trainer(tiny_learner("spa-marl"), tc, env, mu, dir).run();
  CHECK(r.status == spa::TrainStatus::kCompleted);
  CHECK(r.episodes == 6);
  CHECK(r.env_steps == steps[5]);
  CHECK(lines(dir / "metrics" / "train.csv") == 1 + 6);
  // the same run as the straight one up to there: the budget changes no episode
  const std::string head = spa::test::slurp(dir / "metrics" / "train.csv");
  CHECK(spa::test::slurp(straight / "metrics" / "train.csv").compare(0, head.size(), head) == 0);
  // a budget exactly at an episode's end stops there; train.episodes still caps it
  tc.env_steps = steps[2];
  CHECK(spa::Trainer(tiny_learner("spa-marl"), tc, env, mu, fresh_dir("env_steps_exact")).run().episodes == 3);
  tc.env_steps = steps[15] * 10;
  CHECK(spa::Trainer(tiny_learner("spa-marl"), tc, env, mu, fresh_dir("env_steps_cap")).run().episodes == 16);
  tc.env_steps = -1;
  CHECK_THROWS_WITH(tc.validate(), Catch::Contains("train.env_steps"));
}

// --- the PPO family: rollouts of B envs, checkpoints between them ---------------------------

namespace {

spa::PpoConfig tiny_ppo() {
  spa::PpoConfig p;
  p.num_envs = 3;
  p.rollout_steps = 8;
  p.epochs = 2;
  p.minibatches = 2;
  p.actor_hidden = {16};
  p.critic_hidden = {16};
  return p;
}

}  // namespace

TEST_CASE("trainer: mappo and ippo run, write their columns, and resume to the same bytes", "[trainer][ppo]") {
  spa::test::PointFlockEnv env;
  spa::test::SteerToTarget mu;
  for (const char* algo : {"mappo", "ippo"}) {
    INFO(algo);
    const auto lc = tiny_learner(algo);
    const auto straight = fresh_dir(std::string("ppo_straight_") + algo);
    const auto r = spa::Trainer(lc, tiny_train(16), env, mu, straight, tiny_ppo()).run();
    CHECK(r.status == spa::TrainStatus::kCompleted);
    CHECK(r.episodes >= 16);
    CHECK(r.updates >= 1);
    CHECK(r.env_steps == r.updates * 3 * 8);  // whole rollouts only
    const auto header = slurp(straight / "metrics" / "train.csv").substr(0, 200);
    CHECK_THAT(header, Catch::Contains("return_2,updates,policy_loss,value_loss,entropy,approx_kl,clip_fraction,"
                                       "explained_variance,log_std_mean,log_std_max"));
    CHECK(lines(straight / "metrics" / "train.csv") == r.episodes + 1);
    // stopped at 8 episodes, resumed to 16: the same files
    const auto split = fresh_dir(std::string("ppo_split_") + algo);
    spa::Trainer(lc, tiny_train(8), env, mu, split, tiny_ppo()).run();
    {
      spa::Trainer resumed(lc, tiny_train(16), env, mu, split, tiny_ppo());
      resumed.resume(split);
      resumed.run();
    }
    check_same_outputs(straight, split);
  }
}

TEST_CASE("trainer: a stop mid-rollout ends the rollout, checkpoints, and resuming is exact", "[trainer][ppo]") {
  spa::test::SteerToTarget mu;
  spa::test::PointFlockEnv env;
  const auto lc = tiny_learner("mappo");
  const auto straight = fresh_dir("ppo_stop_straight");
  spa::Trainer(lc, tiny_train(12), env, mu, straight, tiny_ppo()).run();
  std::atomic<bool> stop{false};
  StopAtStep stopping(&stop, 13);  // in the second rollout of the first env
  const auto dir = fresh_dir("ppo_stop_split");
  const auto r = spa::Trainer(lc, tiny_train(12), stopping, mu, dir, tiny_ppo()).run({}, &stop);
  CHECK(r.status == spa::TrainStatus::kInterrupted);
  CHECK(r.env_steps == 2 * 3 * 8);  // the rollout in progress was finished, and its update made
  spa::Trainer resumed(lc, tiny_train(12), env, mu, dir, tiny_ppo());
  resumed.resume(dir);
  CHECK(resumed.run().status == spa::TrainStatus::kCompleted);
  check_same_outputs(straight, dir);
}

TEST_CASE("trainer: the same seed gives the same PPO run whatever the thread count", "[trainer][ppo]") {
  spa::test::PointFlockEnv env;
  spa::test::SteerToTarget mu;
  const auto lc = tiny_learner("ippo");
  auto one = tiny_train(10), two = tiny_train(10);
  two.threads = 2;
  const auto a = fresh_dir("ppo_threads_1"), b = fresh_dir("ppo_threads_2");
  spa::Trainer(lc, one, env, mu, a, tiny_ppo()).run();
  spa::Trainer(lc, two, env, mu, b, tiny_ppo()).run();
  CHECK(slurp(a / "metrics" / "train.csv") == slurp(b / "metrics" / "train.csv"));
  CHECK(slurp(a / "metrics" / "eval.csv") == slurp(b / "metrics" / "eval.csv"));
}

TEST_CASE("trainer: another family's checkpoint is refused by resume and --init-from", "[trainer][ppo]") {
  spa::test::PointFlockEnv env;
  spa::test::SteerToTarget mu;
  const auto ddpg = fresh_dir("family_ddpg"), ppo = fresh_dir("family_ppo");
  spa::Trainer(tiny_learner("maddpg"), tiny_train(3), env, mu, ddpg).run();
  spa::Trainer(tiny_learner("mappo"), tiny_train(3), env, mu, ppo, tiny_ppo()).run();
  spa::Trainer t(tiny_learner("mappo"), tiny_train(6), env, mu, ppo, tiny_ppo());
  CHECK_THROWS_WITH(t.resume(ddpg), Catch::Contains("learner.algo = maddpg (the ddpg family)") &&
                                        Catch::Contains("mappo (the ppo family)"));
  spa::Trainer u(tiny_learner("maddpg"), tiny_train(6), env, mu, ddpg);
  CHECK_THROWS_WITH(u.resume(ppo), Catch::Contains("the ppo family"));
  const spa::LearnerConfig lc = tiny_learner("mappo");
  const spa::TrainConfig tc = tiny_train(3);
  const spa::PpoConfig pc = tiny_ppo();
  CHECK_THROWS_WITH(spa::check_init_from({lc, tc, pc, env, mu}, ddpg / "checkpoints" / "latest.ckpt"),
                    Catch::Contains("maddpg (the ddpg family)"));
  CHECK_NOTHROW(spa::check_init_from({lc, tc, pc, env, mu}, ppo / "checkpoints" / "latest.ckpt"));
  // lr decay needs a budget in env steps
  auto decaying = tiny_ppo();
  decaying.lr_decay = true;
  CHECK_THROWS_WITH(spa::Trainer(lc, tc, env, mu, fresh_dir("decay"), decaying), Catch::Contains("ppo.lr_decay"));
}
