#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include "spa/learn/action_box.hpp"
#include "spa/learn/learner.hpp"
#include "spa/learn_torch/torch_backend.hpp"
#include "nn_torch.hpp"
#include "reference_update.hpp"

using spa::LearnerConfig;

namespace {

double wrap(double x) { return spa::wrap_unit(x); }

// --- hand-computable networks --------------------------------------------------------------
// Two agents, obs_dim 1, act_dim 2, one hidden unit. Critic i: Q_i = tanh(a_i,u0) (its own
// thrust slot). Actor: all weights 0, output bias beta, so pi = tanh(beta) everywhere.
constexpr double kBeta0 = 0.2, kBeta1 = 0.95;

void make_hand_networks(spa::Learner& L) {
  torch::NoGradGuard no_grad;
  for (auto* net : {&L.critic(), &L.target_critic()}) {
    spa::test::values(*net).zero_();
    for (int i = 0; i < 2; ++i) {
      // critic input: [o_0, o_1, a_0 (u0, u1), a_1 (u0, u1)]
      spa::test::weight(*net, 0)[i][2 + 2 * i][0].fill_(1.0);
      spa::test::weight(*net, 1)[i][0][0].fill_(1.0);
    }
  }
  for (auto* net : {&L.actor(), &L.target_actor()}) {
    spa::test::values(*net).zero_();
    for (int i = 0; i < 2; ++i) {
      spa::test::bias(*net, 1)[i][0][0].fill_(kBeta0);
      spa::test::bias(*net, 1)[i][0][1].fill_(kBeta1);
    }
  }
}

LearnerConfig hand_config(const std::string& algo) {
  LearnerConfig c;
  spa::apply_algo_preset(algo, c);
  c.actor_hidden = {1};
  c.critic_hidden = {1};
  c.batch_size = 2;
  c.warmup_transitions = 2;
  c.buffer_capacity = 4;
  c.critic_lr = 1e-12;  // keeps the critic as set while the actor loss reads it
  c.preact_penalty = 0.0;  // the hand-computed losses have no penalty term (its own test has)
  c.angle_component = 1;   // (thrust, angle): the cloning distance wraps the angle
  return c;
}

// t0 truncated (timeout), t1 terminated; the rewards are [1, 2] and [3, 4]
spa::ReplayBuffer hand_buffer() {
  spa::ReplayBuffer b(4, 2, 1, 2);
  spa::AgentArray obs(2, 1), act(2, 2), mu(2, 2), mu_next(2, 2);
  obs << 0.1, 0.2;
  act << 0.3, 0.0, -0.2, 0.5;
  mu << 0.9, -0.9, -0.5, 0.1;
  mu_next << 0.5, 0.0, -0.5, 0.0;
  Eigen::ArrayXd r(2);
  r << 1, 2;
  b.add(obs, act, r, obs, mu, mu_next, false, true);
  mu << 0.0, 0.0, -0.5, 0.1;
  r << 3, 4;
  b.add(obs, act, r, obs, mu, mu_next, true, false);
  return b;
}

const std::vector<std::int64_t> kHandIndices = {0, 1, 0, 1};

// one update of the hand-set networks on hand_buffer() with `algo`'s flags (or a given config)
struct HandUpdate {
  explicit HandUpdate(const std::string& algo) : HandUpdate(hand_config(algo)) {}
  explicit HandUpdate(const LearnerConfig& cfg) : L(cfg, 2, 1, 2, rng) {
    make_hand_networks(L);
    auto buffer = hand_buffer();
    stats = L.update(buffer, kHandIndices);
  }
  spa::Rng rng{1};
  spa::Learner L;
  spa::UpdateStats stats;
};

}  // namespace

TEST_CASE("learner: MADDPG target bootstraps on truncation, not termination", "[learner]") {
  HandUpdate h("maddpg");
  const auto& L = h.L;
  const auto& stats = h.stats;
  const double q_next = std::tanh(std::tanh(kBeta0));  // Q'(o', pi'(o'))
  const auto& y = L.trace().target;
  CHECK(y[0] == Approx(1 + 0.95 * q_next));  // agent 0, t0 truncated
  CHECK(y[1] == Approx(3));                  // agent 0, t1 terminated
  CHECK(y[2] == Approx(2 + 0.95 * q_next));
  CHECK(y[3] == Approx(4));
  // critic loss: Q_i(o, a) = tanh(a_i,u0) from the buffer
  const double q0 = std::tanh(0.3), q1 = std::tanh(-0.2);
  const double loss = (std::pow(q0 - y[0], 2) + std::pow(q0 - y[1], 2) + std::pow(q1 - y[2], 2) +
                       std::pow(q1 - y[3], 2)) / 4;
  CHECK(stats.critic_loss == Approx(loss));
  // MADDPG actor loss: -Q(o, pi_i(o_i)), no cloning
  CHECK(stats.actor_loss == Approx(-q_next).epsilon(1e-5));
  CHECK(stats.alpha == 0.0);
  CHECK(stats.clone_fraction == 0.0);
}

TEST_CASE("learner: the SPA target takes the max with mu's next action", "[learner]") {
  HandUpdate h("spa-marl");
  const auto& L = h.L;
  const double q_pi = std::tanh(std::tanh(kBeta0));
  const auto& y = L.trace().target;
  // agent 0: mu(o'_0) thrust 0.5 rates higher than pi'; agent 1: -0.5 rates lower
  CHECK(std::tanh(0.5) > q_pi);
  CHECK(y[0] == Approx(1 + 0.95 * std::tanh(0.5)));
  CHECK(y[1] == Approx(3));
  CHECK(y[2] == Approx(2 + 0.95 * q_pi));
  CHECK(y[3] == Approx(4));
}

TEST_CASE("learner: DAC clones only where Q_mu > Q_pi, alpha = mean |Q_pi|, angle wraps",
          "[learner]") {
  HandUpdate h("spa-marl");
  const auto& L = h.L;
  const auto& stats = h.stats;
  const auto& tr = L.trace();
  const double pi0 = std::tanh(kBeta0), pi1 = std::tanh(kBeta1);
  const double q_pi = std::tanh(pi0);
  // Q_mu = tanh(mu_i,u0): agent 0 t0 0.9 (> Q_pi), t1 0.0 (<); agent 1 -0.5 (<) twice
  CHECK(tr.mask == std::vector<float>{1, 0, 0, 0});
  CHECK(tr.q_mu[0] == Approx(std::tanh(0.9)).epsilon(1e-5));
  CHECK(stats.q_mu_mean == Approx((std::tanh(0.9) + 2 * std::tanh(-0.5)) / 4).epsilon(1e-5));
  CHECK(tr.alpha[0] == Approx(q_pi).epsilon(1e-5));
  CHECK(tr.alpha[1] == Approx(q_pi).epsilon(1e-5));
  // the angle difference 0.7398 - (-0.9) = 1.64 wraps to -0.36
  const double d0 = pi0 - 0.9, d1 = wrap(pi1 - (-0.9));
  CHECK(d1 == Approx(pi1 + 0.9 - 2));
  const double clone0 = q_pi * (d0 * d0 + d1 * d1) * 1.0 / 2.0;  // alpha * mean_b(dist * mask)
  CHECK(stats.actor_loss == Approx((-q_pi + clone0 + -q_pi) / 2).epsilon(1e-5));
  CHECK(stats.clone_fraction == Approx(0.25));
  CHECK(stats.alpha == Approx(q_pi).epsilon(1e-5));
}

TEST_CASE("learner: log_q_mu reports Q at mu's action and changes nothing learnt", "[learner]") {
  auto cfg = hand_config("maddpg");
  HandUpdate off(cfg);
  cfg.log_q_mu = true;
  HandUpdate on(cfg);
  const auto &off_stats = off.stats, &on_stats = on.stats;
  CHECK(std::isnan(off_stats.q_mu_mean));
  CHECK(off.L.trace().q_mu.empty());
  // Q_mu = tanh(mu_i,u0) with mu in agent i's slot: agent 0 0.9 and 0.0, agent 1 -0.5 twice
  const auto& q_mu = on.L.trace().q_mu;
  REQUIRE(q_mu.size() == 4);
  CHECK(q_mu[0] == Approx(std::tanh(0.9)).epsilon(1e-5));
  CHECK(q_mu[1] == Approx(0.0).margin(1e-6));
  CHECK(q_mu[2] == Approx(std::tanh(-0.5)).epsilon(1e-5));
  CHECK(on_stats.q_mu_mean == Approx((std::tanh(0.9) + 2 * std::tanh(-0.5)) / 4).epsilon(1e-5));
  // MADDPG stays MADDPG: no cloning, the same losses and the same weights, bit for bit
  CHECK(on_stats.clone_fraction == 0.0);
  CHECK(on_stats.actor_loss == off_stats.actor_loss);
  CHECK(on_stats.critic_loss == off_stats.critic_loss);
  CHECK(torch::equal(spa::test::values(on.L.actor()), spa::test::values(off.L.actor())));
  CHECK(torch::equal(spa::test::values(on.L.critic()), spa::test::values(off.L.critic())));
}

TEST_CASE("learner: naive SPA clones every sample", "[learner]") {
  HandUpdate h("naive-spa");
  const auto& stats = h.stats;
  const double pi0 = std::tanh(kBeta0), pi1 = std::tanh(kBeta1), q_pi = std::tanh(pi0);
  auto dist = [&](double m0, double m1) {
    return std::pow(pi0 - m0, 2) + std::pow(wrap(pi1 - m1), 2);
  };
  const double clone0 = q_pi * (dist(0.9, -0.9) + dist(0.0, 0.0)) / 2;
  const double clone1 = q_pi * (dist(-0.5, 0.1) + dist(-0.5, 0.1)) / 2;
  CHECK(stats.clone_fraction == 1.0);
  CHECK(stats.actor_loss == Approx((-q_pi + clone0 - q_pi + clone1) / 2).epsilon(1e-5));
}

// --- MATD3: twin critics, target smoothing, delayed actor ------------------------------------

namespace {

// matd3's second critic (and its target): Q2_i = 0.5 tanh(a_i,u0), so that min(Q1', Q2') is Q2'
// where the thrust is positive and Q1' where it is negative
void make_hand_twin(spa::Learner& L) {
  torch::NoGradGuard no_grad;
  for (auto* net : {&L.critic2(), &L.target_critic2()}) {
    spa::test::values(*net).zero_();
    for (int i = 0; i < 2; ++i) {
      spa::test::weight(*net, 0)[i][2 + 2 * i][0].fill_(1.0);
      spa::test::weight(*net, 1)[i][0][0].fill_(0.5);
    }
  }
}

struct HandTwinUpdate {
  explicit HandTwinUpdate(LearnerConfig cfg) : L(cfg, 2, 1, 2, rng) {
    make_hand_networks(L);
    make_hand_twin(L);
    buffer = std::make_unique<spa::ReplayBuffer>(hand_buffer());
  }
  spa::UpdateStats update() { return L.update(*buffer, kHandIndices, &noise); }
  spa::Rng rng{1}, noise{7};
  spa::Learner L;
  std::unique_ptr<spa::ReplayBuffer> buffer;
};

LearnerConfig hand_matd3(const std::string& algo) {
  LearnerConfig c = hand_config(algo);
  c.target_noise_sigma = 0.0;  // smoothing has its own test
  return c;
}

}  // namespace

TEST_CASE("learner: MATD3's target takes the smaller of the twin target critics", "[learner][matd3]") {
  HandTwinUpdate h(hand_matd3("matd3"));
  const auto stats = h.update();
  const double pi = std::tanh(kBeta0);  // pi'(o') thrust > 0: Q2' = 0.5 tanh(pi) is the smaller
  const auto& y = h.L.trace().target;
  CHECK(y[0] == Approx(1 + 0.95 * 0.5 * std::tanh(pi)));
  CHECK(y[1] == Approx(3));  // terminated
  CHECK(y[2] == Approx(2 + 0.95 * 0.5 * std::tanh(pi)));
  CHECK(y[3] == Approx(4));
  // both critics regress on y: Q1 = tanh(a_u0), Q2 = 0.5 tanh(a_u0) from the buffer
  double loss = 0.0;
  for (double scale : {1.0, 0.5}) {
    const double q0 = scale * std::tanh(0.3), q1 = scale * std::tanh(-0.2);
    loss += (std::pow(q0 - y[0], 2) + std::pow(q0 - y[1], 2) + std::pow(q1 - y[2], 2) +
             std::pow(q1 - y[3], 2)) / 4 / 2;
  }
  CHECK(stats.critic_loss == Approx(loss));
  // the actor reads the first critic only: -Q1(o, pi) = -tanh(tanh(beta0))
  CHECK(stats.actor_loss == Approx(-std::tanh(pi)).epsilon(1e-5));
  CHECK(stats.actor_updated);
}

TEST_CASE("learner: SPA-MATD3 takes the max of the two twin minima", "[learner][matd3]") {
  HandTwinUpdate h(hand_matd3("spa-matd3"));
  h.update();
  const double pi = std::tanh(kBeta0);
  const auto& y = h.L.trace().target;
  // agent 0: mu(o'_0) thrust 0.5: min(tanh .5, 0.5 tanh .5) = 0.5 tanh .5 beats 0.5 tanh(pi)
  CHECK(y[0] == Approx(1 + 0.95 * 0.5 * std::tanh(0.5)));
  // agent 1: mu thrust -0.5: min = tanh(-0.5) < 0 loses to pi's 0.5 tanh(pi)
  CHECK(y[2] == Approx(2 + 0.95 * 0.5 * std::tanh(pi)));
  CHECK(y[1] == Approx(3));
  CHECK(y[3] == Approx(4));
}

TEST_CASE("learner: MATD3 smooths the target actions with clipped noise", "[learner][matd3]") {
  LearnerConfig cfg = hand_config("matd3");
  cfg.target_noise_sigma = 10.0;  // nearly every draw is clipped
  cfg.target_noise_clip = 0.5;
  HandTwinUpdate h(cfg);
  h.update();
  const auto& eps = h.L.trace().target_noise;
  REQUIRE(eps.size() == 2 * 4 * 2);  // [n_j, n_i B, A]
  int clipped = 0;
  for (float e : eps) {
    CHECK(std::abs(e) <= 0.5f);
    clipped += std::abs(e) == 0.5f;
  }
  CHECK(clipped >= 12);
  // y for agent 0's sample 0 (t0, truncated) from its own noisy thrust: agent j = 0, row 0, u0
  const double u = std::clamp(std::tanh(kBeta0) + eps[0], -1.0, 1.0);
  const double q = std::min(std::tanh(u), 0.5 * std::tanh(u));
  CHECK(h.L.trace().target[0] == Approx(1 + 0.95 * q));
  // agent 1's sample 0 (row 2 of the trace) from agent 1's noise on its row i B + b = 2
  const double u1 = std::clamp(std::tanh(kBeta0) + eps[(1 * 4 + 2) * 2], -1.0, 1.0);
  CHECK(h.L.trace().target[2] == Approx(2 + 0.95 * std::min(std::tanh(u1), 0.5 * std::tanh(u1))));
  // the same generator state gives the same noise
  HandTwinUpdate again(cfg);
  again.update();
  CHECK(again.L.trace().target_noise == eps);
}

TEST_CASE("learner: MATD3 steps the actor and the targets every policy_delay updates",
          "[learner][matd3]") {
  LearnerConfig cfg = hand_matd3("matd3");
  cfg.policy_delay = 2;
  cfg.actor_lr = 0.1;
  cfg.critic_lr = 0.1;
  cfg.tau = 0.5;
  HandTwinUpdate h(cfg);
  auto snapshot = [&] {
    return std::vector<torch::Tensor>{spa::test::values(h.L.actor()).clone(), spa::test::values(h.L.target_actor()).clone(),
                                      spa::test::values(h.L.critic()).clone(), spa::test::values(h.L.critic2()).clone(),
                                      spa::test::values(h.L.target_critic()).clone(),
                                      spa::test::values(h.L.target_critic2()).clone()};
  };
  std::vector<spa::UpdateStats> stats;
  std::vector<std::vector<torch::Tensor>> after;
  auto before = snapshot();
  for (int k = 0; k < 3; ++k) {
    stats.push_back(h.update());
    after.push_back(snapshot());
  }
  auto changed = [](const torch::Tensor& a, const torch::Tensor& b) { return !torch::equal(a, b); };
  // update 0: everything moves; update 1: the critics only; update 2: everything again
  for (int net = 0; net < 6; ++net) CHECK(changed(before[net], after[0][net]));
  CHECK_FALSE(changed(after[0][0], after[1][0]));  // actor
  CHECK_FALSE(changed(after[0][1], after[1][1]));  // target actor
  CHECK_FALSE(changed(after[0][4], after[1][4]));  // target critics
  CHECK_FALSE(changed(after[0][5], after[1][5]));
  CHECK(changed(after[0][2], after[1][2]));        // critics
  CHECK(changed(after[0][3], after[1][3]));
  for (int net = 0; net < 6; ++net) CHECK(changed(after[1][net], after[2][net]));
  CHECK(stats[0].actor_updated);
  CHECK_FALSE(stats[1].actor_updated);
  CHECK(stats[2].actor_updated);
  // an update without an actor step repeats the last actor step's figures
  CHECK(stats[1].actor_loss == stats[0].actor_loss);
  CHECK(stats[1].q_mean == stats[0].q_mean);
  CHECK(stats[1].critic_loss != stats[0].critic_loss);
}

TEST_CASE("learner: MATD3 saves and restores its second critic and delay counter", "[learner][matd3]") {
  LearnerConfig cfg = hand_matd3("spa-matd3");
  cfg.critic_lr = 0.01;
  HandTwinUpdate a(cfg);
  a.update();
  const auto path = std::filesystem::temp_directory_path() / "spa_matd3_learner.ckpt";
  {
    spa::CheckpointWriter out(path, 0);
    a.L.save(out);
    out.commit();
  }
  spa::Rng other(99);
  spa::Learner b(cfg, 2, 1, 2, other);
  b.load(spa::CheckpointReader(path));
  std::filesystem::remove(path);
  CHECK(torch::equal(spa::test::values(a.L.critic2()), spa::test::values(b.critic2())));
  CHECK(torch::equal(spa::test::values(a.L.target_critic2()), spa::test::values(b.target_critic2())));
  // the next update of each is the same critic-only one (delay 2, one update done)
  const auto sa = a.update();
  const auto sb = b.update(*a.buffer, kHandIndices, &a.noise);
  CHECK_FALSE(sa.actor_updated);
  CHECK_FALSE(sb.actor_updated);
  CHECK(sa.actor_loss == sb.actor_loss);
}

// every preset the RL learner runs (bc has its own test file)
// every RL preset of the table, so that a new one cannot escape the autograd check
const std::vector<std::string> kRlPresets = spa::rl_preset_names();

// --- the batched update against reference_update.cpp: n separate networks with autograd -------

namespace {

// agent a's share of a flat array laid out like net's values, in its unbatched Sequential's order
torch::Tensor agent_flat(spa::nn::Network& net, const torch::Tensor& flat, int a) {
  return spa::test::agent_flat(net, flat.data_ptr<float>(), a);
}

torch::Tensor params_of(torch::nn::Sequential& seq) {
  std::vector<torch::Tensor> g;
  for (auto& p : seq->parameters()) g.push_back(p.detach().flatten());
  return torch::cat(g);
}

spa::ReplayBuffer random_buffer(int n, int O, int A, int size, std::uint64_t seed) {
  spa::ReplayBuffer b(size, n, O, A);
  spa::Rng rng(seed);
  for (int t = 0; t < size; ++t) {
    spa::AgentArray obs(n, O), obs2(n, O), act(n, A), mu(n, A), mu2(n, A);
    Eigen::ArrayXd r(n);
    for (auto* m : {&obs, &obs2}) for (Eigen::Index k = 0; k < m->size(); ++k) m->data()[k] = rng.uniform(-1, 1);
    for (auto* m : {&act, &mu, &mu2}) for (Eigen::Index k = 0; k < m->size(); ++k) m->data()[k] = rng.uniform(-1, 1);
    for (int i = 0; i < n; ++i) r[i] = rng.uniform(-2, 2);
    b.add(obs, act, r, obs2, mu, mu2, rng.uniform() < 0.3, rng.uniform() < 0.3);
  }
  return b;
}

// saturate_targets: the target actors' weights scaled up, so that pi' sits near +-1 and the
// smoothing noise pushes it out of the box (the thrust must be clipped, the angle wrapped)
void check_against_reference(LearnerConfig cfg, bool saturate_targets = false) {
  const int n = 3, O = 4, A = 2;
  cfg.actor_hidden = {16, 16};
  cfg.critic_hidden = {16, 16};
  cfg.batch_size = 8;
  cfg.warmup_transitions = 8;
  cfg.buffer_capacity = 64;
  cfg.tau = 0.05;  // large enough for the target update to show
  cfg.angle_component = 1;  // the cloning distance and the smoothed targets wrap u1
  spa::Rng init(21);
  spa::Learner L(cfg, n, O, A, init);
  if (saturate_targets) {
    torch::NoGradGuard no_grad;
    spa::test::values(L.target_actor()).mul_(8.0);
  }
  spa::ReferenceOptions keep;
  keep.keep_gradients = true;
  spa::ReferenceLearner R(L, keep);
  auto buffer = random_buffer(n, O, A, 64, 5);
  // two generators in the same state: both draw the same smoothing noise
  spa::Rng sample(9), noise(13), reference_noise(13);
  std::vector<std::int64_t> idx;
  const bool twin = L.twin_critics();
  for (int step = 0; step < 4; ++step) {
    buffer.sample_indices(sample, cfg.batch_size, idx);
    const auto stats = L.update(buffer, idx, &noise);
    const bool actor_step = !twin || step % cfg.policy_delay == 0;
    CHECK(stats.actor_updated == actor_step);
    const bool smoothed = twin && cfg.target_noise_sigma > 0;
    if (smoothed) {
      const auto& eps = L.trace().target_noise;
      REQUIRE(eps.size() == static_cast<std::size_t>(n * n * cfg.batch_size * A));
      for (float e : eps) CHECK(std::abs(e) <= cfg.target_noise_clip + 1e-6);
    }
    const bool reference_actor_step = R.update(buffer, idx, &reference_noise);
    CHECK(reference_actor_step == actor_step);
    auto& agents = R.agents();
    if (twin) {
      for (int a = 0; a < n; ++a) {
        INFO("update " << step << ", agent " << a << ", second critic");
        CHECK(torch::allclose(agent_flat(L.critic2(), spa::test::grads(L.critic2()), a),
                              agents[a].critic2_grad, 1e-4, 1e-6));
        CHECK(torch::allclose(agent_flat(L.critic2(), spa::test::values(L.critic2()), a),
                              params_of(agents[a].critic2), 1e-4, 1e-5));
        CHECK(torch::allclose(agent_flat(L.target_critic2(), spa::test::values(L.target_critic2()), a),
                              params_of(agents[a].target_critic2), 1e-4, 1e-5));
      }
    }
    if (!actor_step) continue;  // the actor's gradient is the last actor step's
    if (cfg.grad_clip_norm == 0) {  // the reference keeps its gradients after clipping
      double norm = 0.0;
      for (int a = 0; a < n; ++a) norm += agents[a].actor_grad.norm().item<double>() / n;
      CHECK(stats.actor_grad_norm == Approx(norm).epsilon(1e-4));
    }
    for (int a = 0; a < n; ++a) {
      INFO("update " << step << ", agent " << a);
      CHECK(torch::allclose(agent_flat(L.critic(), spa::test::grads(L.critic()), a), agents[a].critic_grad,
                            1e-4, 1e-6));
      CHECK(torch::allclose(agent_flat(L.actor(), spa::test::grads(L.actor()), a), agents[a].actor_grad,
                            1e-4, 1e-6));
      CHECK(torch::allclose(agent_flat(L.critic(), spa::test::values(L.critic()), a), params_of(agents[a].critic),
                            1e-4, 1e-5));
      CHECK(torch::allclose(agent_flat(L.actor(), spa::test::values(L.actor()), a), params_of(agents[a].actor_pre),
                            1e-4, 1e-5));
      CHECK(torch::allclose(agent_flat(L.target_critic(), spa::test::values(L.target_critic()), a),
                            params_of(agents[a].target_critic), 1e-4, 1e-5));
      CHECK(torch::allclose(agent_flat(L.target_actor(), spa::test::values(L.target_actor()), a),
                            params_of(agents[a].target_actor_pre), 1e-4, 1e-5));
    }
  }
}

}  // namespace

TEST_CASE("learner: the batched update equals n separate networks updated one by one",
          "[learner]") {
  for (const std::string& algo : kRlPresets) {
    INFO(algo);
    LearnerConfig cfg;
    spa::apply_algo_preset(algo, cfg);
    check_against_reference(cfg);
  }
  SECTION("mu_reference all, pre-tanh penalty and gradient clipping") {
    LearnerConfig cfg;
    cfg.mu_reference = spa::MuReference::kAll;
    cfg.preact_penalty = 0.01;
    cfg.grad_clip_norm = 0.05;
    check_against_reference(cfg);
  }
  SECTION("spa-matd3 without delay or smoothing, and with a delay of 3 and a tight clip") {
    LearnerConfig cfg;
    spa::apply_algo_preset("spa-matd3", cfg);
    cfg.policy_delay = 1;
    cfg.target_noise_sigma = 0.0;
    check_against_reference(cfg);
    cfg.policy_delay = 3;
    cfg.target_noise_sigma = 0.3;
    cfg.target_noise_clip = 0.1;
    check_against_reference(cfg);
  }
  SECTION("spa-matd3 with saturated target actors: smoothed actions leave the box") {
    LearnerConfig cfg;
    spa::apply_algo_preset("spa-matd3", cfg);
    check_against_reference(cfg, true);
  }
}

TEST_CASE("learner: alpha is detached (no gradient flows through it)", "[learner]") {
  LearnerConfig cfg;
  spa::apply_algo_preset("naive-spa", cfg);
  const int n = 3, O = 4, A = 2;
  cfg.actor_hidden = {16};
  cfg.critic_hidden = {16};
  cfg.batch_size = 8;
  cfg.warmup_transitions = 8;
  cfg.buffer_capacity = 64;
  spa::Rng init(4);
  spa::Learner L(cfg, n, O, A, init);
  spa::ReferenceOptions detach;
  detach.keep_gradients = true;
  auto attach = detach;
  attach.detach_alpha = false;
  spa::ReferenceLearner detached(L, detach), attached(L, attach);
  auto buffer = random_buffer(n, O, A, 64, 8);
  spa::Rng sample(2);
  std::vector<std::int64_t> idx;
  buffer.sample_indices(sample, cfg.batch_size, idx);
  L.update(buffer, idx);
  detached.update(buffer, idx);
  attached.update(buffer, idx);
  const auto ours = agent_flat(L.actor(), spa::test::grads(L.actor()), 0);
  CHECK(torch::allclose(ours, detached.agents()[0].actor_grad, 1e-4, 1e-6));
  CHECK((ours - attached.agents()[0].actor_grad).abs().max().item<float>() > 1e-4);
}

TEST_CASE("learner: acting is deterministic and inside the box", "[learner]") {
  LearnerConfig cfg;
  spa::Rng init(3);
  spa::Learner L(cfg, 3, 15, 2, init);
  spa::AgentArray obs = spa::AgentArray::Random(3, 15), a, b;
  L.act(obs, a);
  L.act(obs, b);
  CHECK(a.rows() == 3);
  CHECK(a.cols() == 2);
  CHECK((a == b).all());
  CHECK((a.abs() <= 1.0).all());
  CHECK_THROWS(L.act(spa::AgentArray::Zero(2, 15), a));
}

// --- learner.network = set against reference_update.cpp's shared torch modules ----------------

namespace {

// n agents whose observation is [target (2), k records of (x, y, presence), velocity (2)];
// record s holds the agent ids[i k + s] (random others, the last record of some rows padding:
// zeros, presence 0, id -1), for o and for o' alike
constexpr int kSetAgents = 4, kSetRecords = 2, kRecord = 3, kSetObs = 2 + kSetRecords * kRecord + 2;

const spa::Slice kSetSlice{"others", 2, kSetRecords * kRecord, kSetRecords};

spa::ReplayBuffer random_set_buffer(int size, std::uint64_t seed) {
  const int n = kSetAgents, O = kSetObs, A = 2, k = kSetRecords;
  spa::ReplayBuffer b(size, n, O, A, k);
  spa::Rng rng(seed);
  auto observe = [&](spa::AgentArray& obs, std::vector<int>& ids) {
    ids.assign(n * k, -1);
    for (Eigen::Index e = 0; e < obs.size(); ++e) obs.data()[e] = rng.uniform(-1, 1);
    for (int i = 0; i < n; ++i) {
      std::vector<int> others;
      for (int j = 0; j < n; ++j)
        if (j != i) others.push_back(j);
      for (int s = 0; s < k; ++s) {
        const int pick = static_cast<int>(rng.below(others.size()));
        double* rec = obs.row(i).data() + 2 + s * kRecord;
        if (s == k - 1 && rng.uniform() < 0.3) {  // padding
          std::fill(rec, rec + kRecord, 0.0);
          continue;
        }
        ids[i * k + s] = others[pick];
        others.erase(others.begin() + pick);
        rec[kRecord - 1] = 1.0;
      }
    }
  };
  for (int t = 0; t < size; ++t) {
    spa::AgentArray obs(n, O), obs2(n, O), act(n, A), mu(n, A), mu2(n, A);
    std::vector<int> ids, ids2;
    observe(obs, ids);
    observe(obs2, ids2);
    Eigen::ArrayXd r(n);
    for (auto* m : {&act, &mu, &mu2}) for (Eigen::Index e = 0; e < m->size(); ++e) m->data()[e] = rng.uniform(-1, 1);
    for (int i = 0; i < n; ++i) r[i] = rng.uniform(-2, 2);
    b.add(obs, act, r, obs2, mu, mu2, rng.uniform() < 0.3, rng.uniform() < 0.3, &ids, &ids2);
  }
  return b;
}

void check_set_against_reference(LearnerConfig cfg) {
  const int n = kSetAgents, O = kSetObs, A = 2;
  cfg.network = spa::NetworkKind::kSet;
  cfg.set_encoder = {8, 6};
  cfg.actor_hidden = {16, 16};
  cfg.critic_hidden = {16};
  cfg.batch_size = 8;
  cfg.warmup_transitions = 8;
  cfg.buffer_capacity = 64;
  cfg.tau = 0.05;
  cfg.angle_component = 1;
  spa::Rng init(21);
  spa::Learner L(cfg, n, O, A, init, kSetSlice);
  REQUIRE(L.shared_networks());
  REQUIRE(L.actor().params().groups() == 1);
  spa::ReferenceOptions keep;
  keep.keep_gradients = true;
  spa::ReferenceSetLearner R(L, keep);
  auto buffer = random_set_buffer(64, 5);
  spa::Rng sample(9), noise(13), reference_noise(13);
  std::vector<std::int64_t> idx;
  const bool twin = L.twin_critics();
  auto flat = [](spa::nn::Network& net, bool grads) {
    return spa::test::all_flat(net, grads ? net.params().grads() : net.params().values(), 0);
  };
  auto params_of = [](std::vector<torch::nn::Sequential*> parts) {
    std::vector<torch::Tensor> g;
    for (auto* seq : parts)
      for (auto& p : (*seq)->parameters()) g.push_back(p.detach().flatten());
    return torch::cat(g);
  };
  auto& s = R.nets();
  for (int step = 0; step < 4; ++step) {
    INFO("update " << step);
    buffer.sample_indices(sample, cfg.batch_size, idx);
    const auto stats = L.update(buffer, idx, &noise);
    const bool actor_step = R.update(buffer, idx, &reference_noise);
    CHECK(stats.actor_updated == actor_step);
    CHECK(torch::allclose(flat(L.critic(), true), s.critic_grad, 1e-4, 1e-6));
    CHECK(torch::allclose(flat(L.critic(), false), params_of({&s.encoder, &s.head}), 1e-4, 1e-5));
    if (twin) {
      CHECK(torch::allclose(flat(L.critic2(), true), s.critic2_grad, 1e-4, 1e-6));
      CHECK(torch::allclose(flat(L.target_critic2(), false),
                            params_of({&s.target_encoder2, &s.target_head2}), 1e-4, 1e-5));
    }
    if (!actor_step) continue;
    CHECK(torch::allclose(flat(L.actor(), true), s.actor_grad, 1e-4, 1e-6));
    CHECK(torch::allclose(flat(L.actor(), false), params_of({&s.actor_pre}), 1e-4, 1e-5));
    CHECK(torch::allclose(flat(L.target_actor(), false), params_of({&s.target_actor_pre}), 1e-4, 1e-5));
    CHECK(torch::allclose(flat(L.target_critic(), false),
                          params_of({&s.target_encoder, &s.target_head}), 1e-4, 1e-5));
  }
}

}  // namespace

TEST_CASE("learner: the set network's update equals shared torch modules with autograd",
          "[learner][set]") {
  for (const std::string& algo : kRlPresets) {
    INFO(algo);
    LearnerConfig cfg;
    spa::apply_algo_preset(algo, cfg);
    check_set_against_reference(cfg);
  }
  SECTION("mu_reference all, pre-tanh penalty and gradient clipping") {
    LearnerConfig cfg;
    cfg.mu_reference = spa::MuReference::kAll;
    cfg.preact_penalty = 0.01;
    cfg.grad_clip_norm = 0.05;
    check_set_against_reference(cfg);
  }
}

TEST_CASE("learner: the set network's size does not depend on n", "[learner][set]") {
  LearnerConfig cfg;
  cfg.network = spa::NetworkKind::kSet;
  spa::Rng a(1), b(1);
  spa::Learner three(cfg, 3, kSetObs, 2, a, kSetSlice), twelve(cfg, 12, kSetObs, 2, b, kSetSlice);
  CHECK(three.actor().params().size() == twelve.actor().params().size());
  CHECK(three.critic().params().size() == twelve.critic().params().size());
  // the same draws: the same weights whatever n
  CHECK(torch::equal(spa::test::values(three.critic()), spa::test::values(twelve.critic())));
  // and one actor acts for every agent: equal observations, equal actions
  spa::AgentArray obs(12, kSetObs), out;
  for (int i = 0; i < 12; ++i) obs.row(i) = spa::AgentArray::Constant(1, kSetObs, 0.1 * (i % 3));
  twelve.act(obs, out);
  CHECK((out.row(0) == out.row(3)).all());
  CHECK((out.row(1) == out.row(10)).all());
}

TEST_CASE("learner: the set network needs a neighbour set", "[learner][set]") {
  LearnerConfig cfg;
  cfg.network = spa::NetworkKind::kSet;
  spa::Rng rng(1);
  CHECK_THROWS_WITH(spa::Learner(cfg, 3, 15, 2, rng),
                    Catch::Contains("learner.network = set") && Catch::Contains("env.neighbours"));
}

// --- learner.backend: the same learner under the native runtime and under torch::nn + autograd ---

namespace {

// ||a - b|| / ||b|| over two networks' values (or gradients)
double relative_difference(spa::nn::Network& a, spa::nn::Network& b, bool grads) {
  const float* x = grads ? a.params().grads() : a.params().values();
  const float* y = grads ? b.params().grads() : b.params().values();
  double d = 0.0, norm = 0.0;
  for (std::int64_t k = 0; k < a.params().size(); ++k) {
    d += (static_cast<double>(x[k]) - y[k]) * (static_cast<double>(x[k]) - y[k]);
    norm += static_cast<double>(y[k]) * y[k];
  }
  return std::sqrt(d / std::max(norm, 1e-30));
}

// both learners from the same initial parameters (the same draws) and the same mini-batches and
// noise, 20 updates: every network, target network and last gradient within 1e-5 relative
void check_backends_agree(LearnerConfig cfg, bool set) {
  spa::register_torch_backend();
  const int n = set ? kSetAgents : 3, O = set ? kSetObs : 4, A = 2;
  if (set) {
    cfg.network = spa::NetworkKind::kSet;
    cfg.set_encoder = {8, 6};
  }
  cfg.actor_hidden = {16, 16};
  cfg.critic_hidden = {16, 16};
  cfg.batch_size = 8;
  cfg.warmup_transitions = 8;
  cfg.buffer_capacity = 64;
  cfg.tau = 0.05;
  cfg.angle_component = 1;
  const spa::Slice slice = set ? kSetSlice : spa::Slice{};
  spa::Rng init_native(21), init_torch(21);
  cfg.backend = spa::Backend::kNative;
  spa::Learner N(cfg, n, O, A, init_native, slice);
  cfg.backend = spa::Backend::kTorch;
  spa::Learner T(cfg, n, O, A, init_torch, slice);
  auto buffer = set ? random_set_buffer(64, 5) : random_buffer(n, O, A, 64, 5);
  spa::Rng sample(9), noise_native(13), noise_torch(13);
  std::vector<std::int64_t> idx;
  auto networks = [](spa::Learner& L) {
    std::vector<spa::nn::Network*> nets = {&L.actor(), &L.target_actor(), &L.critic(), &L.target_critic()};
    if (L.twin_critics()) nets.insert(nets.end(), {&L.critic2(), &L.target_critic2()});
    return nets;
  };
  const auto nn_ = networks(N), tn = networks(T);
  for (std::size_t k = 0; k < nn_.size(); ++k) CHECK(relative_difference(*tn[k], *nn_[k], false) == 0.0);
  double worst = 0.0;
  for (int step = 0; step < 20; ++step) {
    INFO("update " << step);
    buffer.sample_indices(sample, cfg.batch_size, idx);
    const auto sn = N.update(buffer, idx, &noise_native);
    const auto st = T.update(buffer, idx, &noise_torch);
    CHECK(st.actor_updated == sn.actor_updated);
    CHECK(st.critic_loss == Approx(sn.critic_loss).epsilon(1e-4));
    CHECK(st.actor_loss == Approx(sn.actor_loss).epsilon(1e-4).margin(1e-6));
    for (std::size_t k = 0; k < nn_.size(); ++k) {
      INFO("network " << k);
      const double d = relative_difference(*tn[k], *nn_[k], false);
      worst = std::max(worst, d);
      CHECK(d < 1e-5);
    }
    CHECK(relative_difference(T.critic(), N.critic(), true) < 1e-4);
  }
  CHECK(T.actor_adam().steps() == N.actor_adam().steps());
  WARN("largest relative difference of a network over 20 updates: " << worst);
}

}  // namespace

TEST_CASE("learner: the native and the torch backend agree over 20 updates", "[learner][torch]") {
  for (bool set : {false, true})
    for (const std::string& algo : kRlPresets) {
      INFO(algo << (set ? ", set network" : ", mlp"));
      LearnerConfig cfg;
      spa::apply_algo_preset(algo, cfg);
      check_backends_agree(cfg, set);
    }
  SECTION("mu_reference all, pre-tanh penalty and gradient clipping") {
    LearnerConfig cfg;
    cfg.mu_reference = spa::MuReference::kAll;
    cfg.preact_penalty = 0.01;
    cfg.grad_clip_norm = 0.05;
    check_backends_agree(cfg, false);
    check_backends_agree(cfg, true);
  }
}

TEST_CASE("learner: the attention critic is the torch backend's, size-free in n", "[learner][torch]") {
  spa::register_torch_backend();
  LearnerConfig cfg;
  cfg.network = spa::NetworkKind::kAttention;
  cfg.set_encoder = {8};
  cfg.attention_heads = 2;
  cfg.batch_size = 8;
  cfg.warmup_transitions = 8;
  cfg.buffer_capacity = 64;
  // the native backend has none, and validate() names the backend that has
  CHECK_THROWS_WITH(cfg.validate(), Catch::Contains("learner.network") && Catch::Contains("learner.backend = torch"));
  cfg.backend = spa::Backend::kTorch;
  cfg.validate();
  spa::Rng init(4);
  spa::Learner L(cfg, kSetAgents, kSetObs, 2, init, kSetSlice);
  CHECK(L.shared_networks());
  CHECK(L.critic().params().groups() == 1);
  CHECK_NOTHROW(L.critic().params().tensor("attention.query.weight"));
  auto buffer = random_set_buffer(64, 5);
  spa::Rng sample(9);
  const std::vector<float> before(L.critic().params().values(), L.critic().params().values() + L.critic().params().size());
  for (int step = 0; step < 3; ++step) {
    const auto stats = L.update(buffer, sample);
    CHECK(std::isfinite(stats.critic_loss));
    CHECK(std::isfinite(stats.actor_loss));
  }
  // the critic learnt: every tensor moved (the key's bias only by rounding: softmax cancels its
  // exact gradient, and a shift of every key changes no weight)
  const auto& p = L.critic().params();
  for (const auto& t : p.tensors()) {
    INFO(t.name);
    bool moved = false;
    for (std::int64_t k = t.offset; k < t.offset + t.rows * t.cols; ++k) moved = moved || p.values()[k] != before[k];
    if (t.name != "attention.key.bias") CHECK(moved);
  }
  // its parameters do not depend on n
  spa::Rng init2(4);
  spa::Learner big(cfg, 9, kSetObs, 2, init2, kSetSlice);
  CHECK(big.critic().params().size() == L.critic().params().size());
  // heads must divide the encoding
  cfg.attention_heads = 3;
  CHECK_THROWS_WITH(cfg.validate(), Catch::Contains("learner.attention_heads"));
}
