#pragma once
// The trained actors as an ONNX model (spa-cli export --format onnx; docs/deploy.md), written
// as ONNX's protobuf encoding directly: no ONNX or protobuf library, no torch.

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "spa/learn/trained_policy.hpp"

namespace spa {

/// The model's fixed names: its input, float32 [agents, obs_dim], and output, float32
/// [agents, act_dim] in [-1, 1] (row i is agent i, as spa::Policy::act). For per-agent actors
/// `agents` is their number; for a shared actor (learner.network = set) it is a free dimension.
inline constexpr const char* kOnnxInput = "observations";
inline constexpr const char* kOnnxOutput = "actions";
/// ONNX's operator set the graph uses (MatMul, Add, Tanh, Reshape) and the IR version it
/// declares: ONNX Runtime 1.14 and later, onnx 1.12 and later read both.
inline constexpr int kOnnxOpset = 13;
inline constexpr int kOnnxIrVersion = 8;

/// The model's bytes: the actors' layers as MatMul, Add and Tanh nodes (per-agent actors as
/// one batched MatMul over a [agents, 1, in] view, weights [agents, in, out]), the weights as
/// float32 initializers, and `metadata` (key, value) besides the keys written here: format,
/// num_agents, obs_dim, act_dim, hidden, shared. Throws std::invalid_argument when params do
/// not match the shapes.
std::string actor_onnx_model(const ActorWeights& weights,
                             const std::vector<std::pair<std::string, std::string>>& metadata);

/// Writes actor_onnx_model() to `out`, atomically (nothing is left at `out` on failure).
void export_actor_onnx(const ActorWeights& weights,
                       const std::vector<std::pair<std::string, std::string>>& metadata,
                       const std::filesystem::path& out);

/// Protobuf's wire format, as much of it as the model needs: varints, and fields of the
/// varint and length-delimited kinds. Public for its tests.
class ProtoWriter {
 public:
  /// Field `field` as a varint (int32, int64, enum, bool).
  ProtoWriter& varint(int field, unsigned long long value);
  /// Field `field` as length-delimited bytes (a string, bytes, or an encoded message).
  ProtoWriter& bytes(int field, const std::string& value);
  ProtoWriter& message(int field, const ProtoWriter& m) { return bytes(field, m.str()); }
  const std::string& str() const { return out_; }
  /// value's base-128 varint encoding.
  static std::string encode_varint(unsigned long long value);

 private:
  std::string out_;
};

}  // namespace spa
