// The torch backend (libspa/learn_torch/torch_backend.cpp): its Adam is torch::optim::Adam with
// FlatAdam's state, its networks keep their values and gradients in nn::Parameters, and a
// learner's checkpoint moves between the backends.

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>

#include "spa/learn/checkpoint_file.hpp"
#include "spa/learn/learner.hpp"
#include "spa/learn/network_backend.hpp"
#include "spa/learn_torch/torch_backend.hpp"
#include "nn_torch.hpp"

using spa::nn::MlpShape;

namespace {

const spa::NetworkBackend& torch_backend() {
  spa::register_torch_backend();
  return spa::network_backend(spa::Backend::kTorch);
}

}  // namespace

TEST_CASE("torch backend: its Adam steps as FlatAdam does, with FlatAdam's state", "[torch]") {
  const MlpShape s{2, 3, {4}, 2, true, {}};
  auto net = torch_backend().network(s);
  spa::Rng rng(2);
  net->reset_parameters(rng);
  auto& p = net->params();
  std::vector<float> flat_values(p.values(), p.values() + p.size());
  const spa::AdamOptions o{1e-2, 0.8, 0.99, 1e-6};
  auto adam = torch_backend().adam(*net, o);
  spa::FlatAdam flat(p.size(), o);
  spa::Rng g(4);
  for (int step = 0; step < 5; ++step) {
    for (std::int64_t k = 0; k < p.size(); ++k) p.grads()[k] = static_cast<float>(g.uniform(-1, 1));
    std::vector<float> grads(p.grads(), p.grads() + p.size());
    adam->step(p.values(), p.grads());
    flat.step(flat_values.data(), grads.data());
  }
  CHECK(adam->steps() == 5);
  for (std::int64_t k = 0; k < p.size(); ++k) {
    CHECK(p.values()[k] == Approx(flat_values[k]).margin(1e-6));
    // the moments are the flat arrays a checkpoint writes
    CHECK(adam->first_moment()[k] == Approx(flat.first_moment()[k]).margin(1e-6));
    CHECK(adam->second_moment()[k] == Approx(flat.second_moment()[k]).margin(1e-7));
  }
  // a restored state (set_steps, the moments) is the one the next step uses
  auto restored_net = torch_backend().network(s);
  restored_net->params().copy_values_from(p);
  auto restored = torch_backend().adam(*restored_net, o);
  // written in place, as load_network does: the moments' views see them
  std::copy(adam->first_moment().begin(), adam->first_moment().end(), restored->first_moment().begin());
  std::copy(adam->second_moment().begin(), adam->second_moment().end(), restored->second_moment().begin());
  restored->set_steps(5);
  for (std::int64_t k = 0; k < p.size(); ++k) p.grads()[k] = restored_net->params().grads()[k] = 0.3f;
  adam->step(p.values(), p.grads());
  restored->step(restored_net->params().values(), restored_net->params().grads());
  for (std::int64_t k = 0; k < p.size(); ++k) CHECK(restored_net->params().values()[k] == p.values()[k]);
}

TEST_CASE("torch backend: a clone owns its parameters; evaluate records no pass", "[torch]") {
  const MlpShape s{1, 3, {4}, 1, false, {}};
  auto net = torch_backend().network(s);
  spa::Rng rng(1);
  net->reset_parameters(rng);
  auto copy = net->clone();
  CHECK(std::equal(net->params().values(), net->params().values() + net->params().size(), copy->params().values()));
  copy->params().values()[0] += 1.0f;
  CHECK(copy->params().values()[0] != net->params().values()[0]);
  spa::nn::Tensor3 x(2, 3, 3);
  for (auto& v : x.data) v = 0.1f;
  auto tape = net->make_tape();
  const std::vector<float> y = net->evaluate(x, *tape).data;
  CHECK(net->forward(x, *tape).data == y);
  net->evaluate(x, *tape);
  spa::nn::Tensor3 g(2, 3, 1);
  CHECK_THROWS_WITH(net->backward(*tape, g, true, false), Catch::Contains("no forward pass"));
}

TEST_CASE("torch backend: a learner's checkpoint moves between the backends", "[torch]") {
  torch_backend();
  for (const char* algo : {"spa-marl", "spa-matd3"}) {
    INFO(algo);
    spa::LearnerConfig cfg;
    spa::apply_algo_preset(algo, cfg);
    cfg.actor_hidden = {8};
    cfg.critic_hidden = {8};
    cfg.batch_size = 4;
    cfg.warmup_transitions = 4;
    cfg.buffer_capacity = 16;
    spa::Rng a(3), b(5);
    cfg.backend = spa::Backend::kTorch;
    spa::Learner torch_learner(cfg, 2, 3, 2, a);
    cfg.backend = spa::Backend::kNative;
    spa::Learner native(cfg, 2, 3, 2, b);
    const auto file = std::filesystem::temp_directory_path() / "spa_torch_backend_test.ckpt";
    {
      spa::CheckpointWriter out(file);
      torch_learner.save(out);
      out.commit();
    }
    spa::CheckpointReader in(file);
    native.load(in);
    auto same = [](spa::nn::Network& x, spa::nn::Network& y) {
      return std::equal(x.params().values(), x.params().values() + x.params().size(), y.params().values());
    };
    CHECK(same(native.actor(), torch_learner.actor()));
    CHECK(same(native.target_critic(), torch_learner.target_critic()));
    if (native.twin_critics()) CHECK(same(native.critic2(), torch_learner.critic2()));
    // a network that does not fit is refused by tensor name and both shapes
    cfg.actor_hidden = {6};
    spa::Rng c(1);
    spa::Learner other(cfg, 2, 3, 2, c);
    CHECK_THROWS_WITH(other.load(in), Catch::Contains("learner.actor") && Catch::Contains("layer0.weight"));
    std::filesystem::remove(file);
  }
}
