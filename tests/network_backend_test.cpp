// learner.backend's registry (libspa/learn/network_backend.cpp): the native backend is always
// there and makes the native networks and FlatAdam; another kind is there once registered.

#include <catch2/catch.hpp>

#include "spa/learn/network_backend.hpp"
#include "spa/learn_torch/torch_backend.hpp"
#include "spa/nn/mlp.hpp"

TEST_CASE("network backend: the native one makes nn::Mlp and FlatAdam", "[backend]") {
  const spa::NetworkBackend& native = spa::network_backend(spa::Backend::kNative);
  CHECK(native.kind() == spa::Backend::kNative);
  CHECK(spa::has_network_backend(spa::Backend::kNative));
  auto net = native.network(spa::nn::MlpShape{2, 3, {4}, 1, false, {}});
  CHECK(dynamic_cast<spa::nn::Mlp*>(net.get()) != nullptr);
  auto adam = native.adam(*net, {});
  CHECK(dynamic_cast<spa::FlatAdam*>(adam.get()) != nullptr);
  CHECK(adam->size() == net->params().size());
}

TEST_CASE("network backend: the torch one once registered", "[backend][torch]") {
  spa::register_torch_backend();
  spa::register_torch_backend();  // idempotent
  CHECK(spa::has_network_backend(spa::Backend::kTorch));
  const spa::NetworkBackend& torch = spa::network_backend(spa::Backend::kTorch);
  CHECK(torch.kind() == spa::Backend::kTorch);
  auto net = torch.network(spa::nn::MlpShape{2, 3, {4}, 1, false, {}});
  CHECK(dynamic_cast<spa::nn::Mlp*>(net.get()) == nullptr);
  // its Adam needs its own networks
  auto native_net = spa::network_backend(spa::Backend::kNative).network(spa::nn::MlpShape{1, 3, {}, 1, false, {}});
  CHECK_THROWS_WITH(torch.adam(*native_net, {}), Catch::Contains("torch network"));
}
