// The PPO family's learner (libspa/learn/ppo_learner.cpp): its log-probability by hand, the
// native and the torch backend against the plain LibTorch statement (reference_ppo_update.cpp)
// over 20 updates, the entropy bonus's bound on the log-std, the agent-id actor as per-agent
// actors, checkpoints, and the configs it refuses.

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>

#include "spa/learn/checkpoint_file.hpp"
#include "spa/learn/ppo_learner.hpp"
#include "spa/learn/trained_policy.hpp"
#include "spa/learn_torch/torch_backend.hpp"
#include "nn_torch.hpp"
#include "reference_ppo_update.hpp"
#include "test_files.hpp"

using spa::PpoConfig;
using spa::PpoLearner;
using spa::PpoRollout;
using spa::ValueInput;

namespace {

// a stand-in observation with a set of neighbour records: (target 2, k records of 3 with the
// presence flag last, velocity 2), as learner_test's
constexpr int kAgents = 4, kRecords = 2, kRecord = 3, kObs = 2 + kRecords * kRecord + 2, kAct = 2;
const spa::Slice kSet{"others", 2, kRecords * kRecord, kRecords};

spa::LearnerConfig learner_config(bool set, spa::Backend backend) {
  spa::LearnerConfig lc;
  spa::apply_algo_preset("mappo", lc);
  lc.network = set ? spa::NetworkKind::kSet : spa::NetworkKind::kMlp;
  lc.set_encoder = {8};
  lc.backend = backend;
  return lc;
}

PpoConfig small_ppo() {
  PpoConfig p;
  p.num_envs = 4;
  p.rollout_steps = 6;
  p.epochs = 2;
  p.minibatches = 3;
  p.actor_hidden = {16, 16};
  p.critic_hidden = {16};
  p.max_grad_norm = 0.5;  // binds: the clip is part of what is compared
  return p;
}

// random observations (the records' flags and ids consistent: padding zero with id -1)
void random_observations(PpoRollout& r, std::int64_t slot, spa::Rng& rng) {
  const std::int64_t B = r.envs, n = r.agents, O = r.obs_dim, k = r.records;
  for (std::int64_t b = 0; b < B; ++b)
    for (std::int64_t i = 0; i < n; ++i) {
      float* o = r.obs.data() + r.at(slot, b, i) * O;
      for (std::int64_t c = 0; c < O; ++c) o[c] = static_cast<float>(rng.uniform(-1, 1));
      if (k == 0) continue;
      std::int32_t* ids = r.ids.data() + r.at(slot, b, i) * k;
      std::vector<int> others;
      for (int j = 0; j < n; ++j)
        if (j != i) others.push_back(j);
      for (std::int64_t s = 0; s < k; ++s) {
        float* rec = o + kSet.offset + s * kRecord;
        if (s == k - 1 && rng.uniform() < 0.3) {
          std::fill(rec, rec + kRecord, 0.0f);
          ids[s] = -1;
          continue;
        }
        const auto pick = static_cast<std::size_t>(rng.below(others.size()));
        ids[s] = others[pick];
        others.erase(others.begin() + static_cast<std::ptrdiff_t>(pick));
        rec[kRecord - 1] = 1.0f;
      }
    }
}

// a rollout the learner acts in: random observations, rewards, ends and truncations' values
PpoRollout act_rollout(PpoLearner& L, const PpoConfig& p, int n, bool set, spa::Rng& rng) {
  PpoRollout r;
  r.resize(p.rollout_steps, p.num_envs, n, kObs, kAct, set ? kRecords : 0);
  std::vector<double> actions(static_cast<std::size_t>(p.num_envs * n * kAct));
  for (std::int64_t t = 0; t < r.steps; ++t) {
    random_observations(r, t, rng);
    L.act(r, t, rng, actions.data());
    for (std::int64_t b = 0; b < r.envs; ++b) {
      const auto step = static_cast<std::size_t>(t * r.envs + b);
      const double u = rng.uniform();
      r.terminated[step] = u < 0.1;
      r.truncated[step] = u >= 0.1 && u < 0.2;
      for (int i = 0; i < n; ++i) r.reward[static_cast<std::size_t>(r.at(t, b, i))] = static_cast<float>(rng.uniform(-1, 1));
    }
  }
  random_observations(r, r.steps, rng);
  L.bootstrap_values(r, r.steps);
  for (auto& v : r.final_value) v = static_cast<float>(rng.uniform(-2, 2));
  for (std::size_t s = 0; s < r.truncated.size(); ++s)
    if (!r.truncated[s])
      for (int i = 0; i < n; ++i) r.final_value[s * static_cast<std::size_t>(n) + static_cast<std::size_t>(i)] = 0.0f;
  return r;
}

std::vector<std::vector<std::vector<std::int64_t>>> shuffled(const PpoConfig& p, spa::Rng& rng) {
  const std::int64_t total = static_cast<std::int64_t>(p.num_envs) * p.rollout_steps, R = total / p.minibatches;
  std::vector<std::vector<std::vector<std::int64_t>>> out(static_cast<std::size_t>(p.epochs));
  for (auto& epoch : out) {
    std::vector<std::int64_t> order(static_cast<std::size_t>(total));
    for (std::int64_t s = 0; s < total; ++s) order[static_cast<std::size_t>(s)] = s;
    for (std::int64_t s = total - 1; s > 0; --s)
      std::swap(order[static_cast<std::size_t>(s)], order[static_cast<std::size_t>(rng.below(static_cast<std::uint64_t>(s + 1)))]);
    for (int m = 0; m < p.minibatches; ++m) epoch.emplace_back(order.begin() + m * R, order.begin() + (m + 1) * R);
  }
  return out;
}

double relative(const float* a, const float* b, std::int64_t size) {
  double d = 0, norm = 0;
  for (std::int64_t k = 0; k < size; ++k) {
    d += (static_cast<double>(a[k]) - b[k]) * (static_cast<double>(a[k]) - b[k]);
    norm += static_cast<double>(b[k]) * b[k];
  }
  return std::sqrt(d / std::max(norm, 1e-30));
}

// the reference's parameters of group g in the network's flat layout
double relative_to_reference(spa::nn::Network& net, spa::ReferencePpoGroup& grp, std::int64_t g, bool value) {
  torch::NoGradGuard no_grad;
  const auto ours = spa::test::all_flat(net, net.params().values(), g);
  std::vector<torch::Tensor> parts;
  auto add = [&](torch::nn::Sequential& s) {
    for (auto& p : s->parameters()) parts.push_back(p.flatten());
  };
  if (!value) add(grp.policy_pre);
  else if (grp.encoder->size() == 0) add(grp.value);
  else add(grp.encoder), add(grp.head);
  // torch's Linear weight is [out, in], ours [in, out]: all_flat transposes ours to torch's order
  const auto theirs = torch::cat(parts);
  return ((ours - theirs).norm() / theirs.norm()).item<double>();
}

struct Case {
  const char* name;
  ValueInput value;
  bool set, shared, agent_id;
};

}  // namespace

TEST_CASE("ppo: the Gaussian's log-probability by hand", "[ppo]") {
  // one component: x = 1, mu = 0.5, log sigma = log 2: -((0.25)^2)/2 - log 2 - log(2 pi)/2
  const float x[] = {1.0f}, mu[] = {0.5f}, ls[] = {static_cast<float>(std::log(2.0))};
  CHECK(spa::gaussian_log_prob(x, mu, ls, 1) == Approx(-0.03125 - 0.6931471805599453 - 0.9189385332046727).epsilon(1e-6));
  // two components sum: (0, 0, 0) twice is -log(2 pi)
  const float z[] = {0.0f, 0.0f};
  CHECK(spa::gaussian_log_prob(z, z, z, 2) == Approx(-1.8378770664093453).epsilon(1e-6));
}

TEST_CASE("ppo: native, torch and the LibTorch reference agree over 20 updates", "[ppo][torch]") {
  spa::register_torch_backend();
  const Case cases[] = {{"mappo, shared mlp", ValueInput::kJoint, false, true, false},
                        {"ippo, shared mlp", ValueInput::kOwn, false, true, false},
                        {"mappo, per-agent mlp", ValueInput::kJoint, false, false, false},
                        {"ippo, per-agent mlp", ValueInput::kOwn, false, false, false},
                        {"mappo, shared mlp with agent ids", ValueInput::kJoint, false, true, true},
                        {"mappo, set", ValueInput::kJoint, true, true, false},
                        {"ippo, set", ValueInput::kOwn, true, true, false}};
  for (const auto& c : cases) {
    INFO(c.name);
    PpoConfig p = small_ppo();
    p.share_parameters = c.shared;
    p.agent_id = c.agent_id;
    const int n = kAgents;
    const spa::Slice set = c.set ? kSet : spa::Slice{};
    spa::Rng init_a(11), init_b(11);
    PpoLearner native(p, learner_config(c.set, spa::Backend::kNative), c.value, n, kObs, kAct, init_a, set);
    PpoLearner torch_(p, learner_config(c.set, spa::Backend::kTorch), c.value, n, kObs, kAct, init_b, set);
    spa::ReferencePpo reference(native, p, c.value, n, set);
    spa::Rng data(5), order(6);
    double worst = 0;
    for (int update = 0; update < 20; ++update) {
      PpoRollout r = act_rollout(native, p, n, c.set, data);
      PpoRollout r2 = r;
      const auto minibatches = shuffled(p, order);
      reference.update(r, minibatches);
      const auto sn = native.update(r, minibatches);
      const auto st = torch_.update(r2, minibatches);
      CHECK(std::isfinite(sn.policy_loss));
      CHECK(st.policy_loss == Approx(sn.policy_loss).margin(1e-5));
      CHECK(st.value_loss == Approx(sn.value_loss).epsilon(1e-4));
      for (std::int64_t g = 0; g < native.policy_groups(); ++g) {
        const double da = relative_to_reference(native.actor(), reference.groups()[g], g, false);
        const double dv = relative_to_reference(native.critic(), reference.groups()[g], g, true);
        const auto ls = reference.groups()[g].log_std.detach();
        const double dl = relative(native.log_std().value(0, g), ls.data_ptr<float>(), kAct);
        worst = std::max({worst, da, dv, dl});
        CHECK(da < 1e-5);
        CHECK(dv < 1e-5);
        CHECK(dl < 1e-5);
        const auto [mean, var] = reference.value_norm(static_cast<int>(g));
        CHECK(native.value_norms()[static_cast<std::size_t>(g)].mean() == Approx(mean).epsilon(1e-6));
        CHECK(native.value_norms()[static_cast<std::size_t>(g)].var() == Approx(var).epsilon(1e-6));
      }
      CHECK(relative(torch_.actor().params().values(), native.actor().params().values(), native.actor().params().size()) < 1e-5);
      CHECK(relative(torch_.critic().params().values(), native.critic().params().values(), native.critic().params().size()) < 1e-5);
      CHECK(relative(torch_.log_std().values(), native.log_std().values(), native.log_std().size()) < 1e-5);
    }
    WARN(c.name << ": largest relative difference to the reference over 20 updates " << worst);
  }
}

TEST_CASE("ppo: the entropy bonus holds an ignored component's log-std at a finite value", "[ppo]") {
  // no advantage, no value to learn: only the entropy bonus moves the policy. For a Gaussian
  // sampled and clipped it would raise log sigma without bound (H = sum log sigma + c); for the
  // squashed one it climbs to the maximum of H(tanh(N(mu, sigma^2))) and stays there
  PpoConfig p = small_ppo();
  p.entropy_coef = 0.5;
  p.actor_lr = 0.05;
  p.log_std_init = -2.0;
  p.log_std_max = 3.0;  // far above: the bound is not what stops it
  p.max_grad_norm = 0;
  p.advantage_norm = false;
  spa::Rng init(3), data(4), order(5);
  PpoLearner L(p, learner_config(false, spa::Backend::kNative), ValueInput::kOwn, 2, kObs, kAct, init);
  double last = -2.0;
  for (int update = 0; update < 150; ++update) {
    PpoRollout r = act_rollout(L, p, 2, false, data);
    std::fill(r.reward.begin(), r.reward.end(), 0.0f);
    std::fill(r.value.begin(), r.value.end(), 0.0f);
    std::fill(r.final_value.begin(), r.final_value.end(), 0.0f);
    L.update(r, shuffled(p, order));
    last = L.log_std().values()[0];
  }
  // tanh(N(0, sigma^2))'s entropy peaks near sigma = 0.87 (log -0.14), where it is almost flat
  for (std::int64_t k = 0; k < L.log_std().size(); ++k) {
    INFO("component " << k << ", log-std " << L.log_std().values()[k]);
    CHECK(L.log_std().values()[k] > -0.8);
    CHECK(L.log_std().values()[k] < 0.5);
  }
  CHECK(std::isfinite(last));
}

TEST_CASE("ppo: an agent-id actor deploys as per-agent actors with the id in their biases", "[ppo]") {
  PpoConfig p = small_ppo();
  p.agent_id = true;
  spa::Rng init(8), data(9);
  PpoLearner L(p, learner_config(false, spa::Backend::kNative), ValueInput::kJoint, 3, kObs, kAct, init);
  const spa::ActorWeights w = L.actor_weights();
  CHECK_FALSE(w.shared);
  CHECK(w.num_agents == 3);
  CHECK(w.obs_dim == kObs);
  spa::ActorPolicy policy(w, "mappo actor");
  // the network's own deterministic action tanh(mu(o_i, onehot(i)))
  spa::AgentArray obs(3, kObs), actions;
  for (Eigen::Index e = 0; e < obs.size(); ++e) obs.data()[e] = data.uniform(-1, 1);
  policy.act(obs, actions);
  spa::nn::Tensor3 in(3, 1, kObs + 3);
  for (int i = 0; i < 3; ++i) {
    for (int c = 0; c < kObs; ++c) in.at(i, 0, c) = static_cast<float>(obs(i, c));
    in.at(i, 0, kObs + i) = 1.0f;
  }
  auto tape = L.actor().make_tape();
  const auto& out = L.actor().evaluate(in, *tape);
  for (int i = 0; i < 3; ++i)
    for (int c = 0; c < kAct; ++c) CHECK(actions(i, c) == Approx(out.at(i, 0, c)).margin(1e-6));
}

TEST_CASE("ppo: a checkpoint restores the learner to the same next update", "[ppo]") {
  const auto dir = spa::test::fresh_dir("ppo_checkpoint");
  PpoConfig p = small_ppo();
  spa::Rng init(1), data(2), order(3);
  PpoLearner a(p, learner_config(false, spa::Backend::kNative), ValueInput::kJoint, 3, kObs, kAct, init);
  for (int u = 0; u < 2; ++u) {
    PpoRollout r = act_rollout(a, p, 3, false, data);
    a.update(r, shuffled(p, order));
  }
  {
    spa::CheckpointWriter out(dir / "ppo.ckpt", spa::kResumable);
    a.save(out);
    out.commit();
  }
  spa::Rng other(99);
  PpoLearner b(p, learner_config(false, spa::Backend::kNative), ValueInput::kJoint, 3, kObs, kAct, other);
  b.load(spa::CheckpointReader(dir / "ppo.ckpt"));
  PpoRollout r = act_rollout(a, p, 3, false, data), r2 = r;
  const auto m = shuffled(p, order);
  a.update(r, m);
  b.update(r2, m);
  const auto& pa = a.actor().params();
  CHECK(std::equal(pa.values(), pa.values() + pa.size(), b.actor().params().values()));
  CHECK(std::equal(a.critic().params().values(), a.critic().params().values() + a.critic().params().size(),
                   b.critic().params().values()));
  CHECK(a.value_norms()[0].state() == b.value_norms()[0].state());
  // --init-from takes the networks, not another shape
  PpoConfig wider = p;
  wider.actor_hidden = {32, 16};
  spa::Rng init3(1);
  PpoLearner c(wider, learner_config(false, spa::Backend::kNative), ValueInput::kJoint, 3, kObs, kAct, init3);
  CHECK_THROWS_WITH(c.load_weights(spa::CheckpointReader(dir / "ppo.ckpt")), Catch::Contains("ppo.actor"));
}

TEST_CASE("ppo: bad configs are refused naming the field", "[ppo]") {
  PpoConfig p;
  p.minibatches = 7;  // 128 x 25 = 3200 is not a multiple of 7
  CHECK_THROWS_WITH(p.validate(), Catch::Contains("ppo.minibatches") && Catch::Contains("3200"));
  p = PpoConfig{};
  p.gae_lambda = 0;
  CHECK_THROWS_WITH(p.validate(), Catch::Contains("ppo.gae_lambda"));
  p = PpoConfig{};
  p.clip = -0.1;
  CHECK_THROWS_WITH(p.validate(), Catch::Contains("ppo.clip"));
  p = PpoConfig{};
  p.share_parameters = false;
  p.agent_id = true;
  CHECK_THROWS_WITH(p.validate(), Catch::Contains("ppo.agent_id"));
  p = PpoConfig{};
  p.log_std_init = 2.0;
  CHECK_THROWS_WITH(p.validate(), Catch::Contains("ppo.log_std_init"));
  // the set network with agent ids, or without a set of records
  p = PpoConfig{};
  p.agent_id = true;
  spa::Rng rng(0);
  CHECK_THROWS_WITH(PpoLearner(p, learner_config(true, spa::Backend::kNative), ValueInput::kJoint, 3, kObs, kAct, rng, kSet),
                    Catch::Contains("ppo.agent_id"));
  CHECK_THROWS_WITH(PpoLearner(PpoConfig{}, learner_config(true, spa::Backend::kNative), ValueInput::kJoint, 3, kObs, kAct, rng),
                    Catch::Contains("env.neighbours"));
}
