#include <catch2/catch.hpp>
#include <torch/serialize.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "spa/learn/learner.hpp"
#include "spa/learn/trained_policy.hpp"
#include "spa/learn_torch/torch_backend.hpp"

TEST_CASE("trained policy: acts like the actors, clones are independent", "[trained_policy]") {
  spa::LearnerConfig cfg;
  spa::Rng init(5);
  spa::Learner L(cfg, 3, 15, 2, init);
  spa::ActorWeights w;
  w.num_agents = 3;
  w.obs_dim = 15;
  w.act_dim = 2;
  w.hidden = cfg.actor_hidden;
  const auto& p = L.actor().params();
  w.params.assign(p.values(), p.values() + p.size());
  spa::ActorPolicy policy(w, "test");
  CHECK(policy.name() == "test");
  spa::AgentArray obs = spa::AgentArray::Random(3, 15), a, b, c;
  policy.act(obs, a);
  L.act(obs, b);
  CHECK(a.isApprox(b, 1e-6));
  auto copy = policy.clone();
  copy->act(obs, c);
  CHECK((a == c).all());
  CHECK_THROWS_AS(policy.act(spa::AgentArray::Zero(3, 14), a), std::invalid_argument);
  w.params.pop_back();
  CHECK_THROWS_AS(spa::ActorPolicy(w, "short"), std::invalid_argument);
}

TEST_CASE("trained policy: export_actor_torch writes nn.Linear's layout", "[trained_policy]") {
  // 2 agents, obs 3, hidden {4, 5}, act 2: every width differs, so a swapped axis shows
  spa::ActorWeights w;
  w.num_agents = 2;
  w.obs_dim = 3;
  w.act_dim = 2;
  w.hidden = {4, 5};
  const std::vector<std::int64_t> widths = {3, 4, 5, 2};
  std::int64_t total = 0;
  for (std::size_t k = 0; k + 1 < widths.size(); ++k) total += 2 * (widths[k] + 1) * widths[k + 1];
  spa::Rng rng(11);
  for (std::int64_t i = 0; i < total; ++i) w.params.push_back(static_cast<float>(rng.uniform(-0.8, 0.8)));

  const auto dir = std::filesystem::temp_directory_path() / ("spa_export_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto file = dir / "actor.pt";
  spa::export_actor_torch(w, file);
  std::ifstream in(file, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const c10::IValue doc = torch::pickle_load(bytes);
  std::filesystem::remove_all(dir);

  const auto d = doc.toGenericDict();
  CHECK(d.at("format").toStringRef() == spa::kActorExportFormat);
  CHECK(d.at("num_agents").toInt() == 2);
  CHECK(d.at("obs_dim").toInt() == 3);
  CHECK(d.at("act_dim").toInt() == 2);
  CHECK(d.at("hidden").toList().size() == 2);
  CHECK(d.at("hidden").toList().get(1).toInt() == 5);
  const auto state = d.at("state_dict").toGenericDict();
  // Module.state_dict()'s order: agent by agent, layer by layer, weight before bias
  std::vector<std::string> keys;
  for (const auto& e : state) keys.push_back(e.key().toStringRef());
  CHECK(keys == std::vector<std::string>{"agents.0.0.weight", "agents.0.0.bias", "agents.0.2.weight",
                                         "agents.0.2.bias", "agents.0.4.weight", "agents.0.4.bias",
                                         "agents.1.0.weight", "agents.1.0.bias", "agents.1.2.weight",
                                         "agents.1.2.bias", "agents.1.4.weight", "agents.1.4.bias"});

  // by hand: layer 0's weight block is [2 agents, in 3, out 4], row-major; agent 1's W[i][o] is
  // params[(1 * 3 + i) * 4 + o], exported transposed as weight[o][i]; its bias block follows
  const auto w0 = state.at("agents.1.0.weight").toTensor();
  REQUIRE(w0.sizes() == torch::IntArrayRef({4, 3}));
  CHECK(w0.scalar_type() == torch::kFloat32);
  CHECK(w0[2][1].item<float>() == w.params[(1 * 3 + 1) * 4 + 2]);
  const auto b0 = state.at("agents.1.0.bias").toTensor();
  REQUIRE(b0.sizes() == torch::IntArrayRef({4}));
  CHECK(b0[3].item<float>() == w.params[2 * 3 * 4 + 1 * 4 + 3]);

  // nn.Linear + Tanh on every layer acts like the policy, agent by agent
  spa::ActorPolicy policy(w, "export");
  spa::AgentArray obs = spa::AgentArray::Random(2, 3), actions;
  policy.act(obs, actions);
  for (int a = 0; a < 2; ++a) {
    torch::Tensor h = torch::tensor({float(obs(a, 0)), float(obs(a, 1)), float(obs(a, 2))});
    for (int k = 0; k < 3; ++k) {
      const std::string prefix = "agents." + std::to_string(a) + "." + std::to_string(2 * k) + ".";
      h = torch::tanh(torch::matmul(state.at(prefix + "weight").toTensor(), h) + state.at(prefix + "bias").toTensor());
    }
    // the policy's tanh is fast_tanh (|error| < 1e-6), torch's is exact
    CHECK(std::abs(h[0].item<float>() - actions(a, 0)) < 1e-5);
    CHECK(std::abs(h[1].item<float>() - actions(a, 1)) < 1e-5);
  }

  w.params.pop_back();
  CHECK_THROWS_AS(spa::export_actor_torch(w, file), std::invalid_argument);
  CHECK_FALSE(std::filesystem::exists(file));
}
