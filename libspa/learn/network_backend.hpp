#pragma once
// The runtimes that can run the learners' networks (learner.backend). The learner, behaviour
// cloning and the checkpoints are written once over nn::Network and Optimizer; a backend makes
// them. The native backend (libspa/nn) is always there; the torch backend lives in
// spa::learn_torch, which a program links and registers (register_torch_backend), so that
// spa::learn itself builds and trains without LibTorch.

#include <memory>

#include "spa/learn/learn_config.hpp"
#include "spa/nn/flat_adam.hpp"
#include "spa/nn/network.hpp"

namespace spa {

class NetworkBackend {
 public:
  virtual ~NetworkBackend() = default;
  virtual Backend kind() const = 0;
  /// A network of `shape` with zero parameters (reset_parameters draws them); std::invalid_argument
  /// when this runtime has no such network.
  virtual std::unique_ptr<nn::Network> network(const nn::MlpShape& shape) const = 0;
  /// Adam over `net`'s parameters (its params() arrays), with the flat state of Optimizer.
  virtual std::unique_ptr<Optimizer> adam(nn::Network& net, const AdamOptions& options) const = 0;
  /// The runtime's own threads (train.threads); the native runtime has none of its own.
  virtual void set_threads(int /*threads*/) const {}
};

/// The backend `kind`: std::invalid_argument naming learner.backend when this program has not
/// registered it (a build without LibTorch has no torch backend).
const NetworkBackend& network_backend(Backend kind);
/// Whether network_backend(kind) would return one.
bool has_network_backend(Backend kind);
/// Makes `backend` the one of its kind (it must outlive every learner made with it).
void register_network_backend(const NetworkBackend& backend);

}  // namespace spa
