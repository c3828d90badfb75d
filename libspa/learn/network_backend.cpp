#include "spa/learn/network_backend.hpp"

#include <stdexcept>
#include <string>

#include "spa/nn/mlp.hpp"

namespace spa {

namespace {

class NativeBackend final : public NetworkBackend {
 public:
  Backend kind() const override { return Backend::kNative; }
  std::unique_ptr<nn::Network> network(const nn::MlpShape& shape) const override {
    return std::make_unique<nn::Mlp>(shape);
  }
  std::unique_ptr<Optimizer> adam(nn::Network& net, const AdamOptions& options) const override {
    return std::make_unique<FlatAdam>(net.params().size(), options);
  }
};

const NativeBackend kNative;
const NetworkBackend* registered[2] = {&kNative, nullptr};

}  // namespace

const NetworkBackend& network_backend(Backend kind) {
  const NetworkBackend* b = registered[static_cast<int>(kind)];
  if (!b)
    throw std::invalid_argument(std::string("invalid learner.backend = ") + backend_name(kind) +
                                ": this build has no LibTorch (configure it with -DSPA_WITH_TORCH=ON); "
                                "expected native");
  return *b;
}

bool has_network_backend(Backend kind) { return registered[static_cast<int>(kind)] != nullptr; }

void register_network_backend(const NetworkBackend& backend) {
  registered[static_cast<int>(backend.kind())] = &backend;
}

}  // namespace spa
