#pragma once
// A trained policy for evaluation: the actors of a checkpoint behind spa::Policy. Deterministic
// (no exploration noise), run by the native runtime whichever backend trained them: evaluation
// needs no LibTorch. (The state-dict export is spa::learn_torch's, torch_backend.hpp.)

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "spa/core/multi_agent_env.hpp"
#include "spa/core/policy.hpp"

namespace spa {

/// The actors' shapes and parameters as plain data: params is the actors' nn::Mlp values array,
/// agent-major, as Parameters lays it out.
struct ActorWeights {
  int num_agents = 0;
  int obs_dim = 0;
  int act_dim = 0;
  std::vector<int> hidden;
  std::vector<float> params;
  /// One actor for every agent (learner.network = set): num_agents is 1, params hold that one
  /// network, and the policy acts for any number of agents.
  bool shared = false;
};

/// The actors' layer widths (obs_dim, hidden..., act_dim), once their shapes and parameter
/// count are checked: std::invalid_argument "<who>: N parameters for agents ...: expected ..."
/// when a size is < 1, a shared actor has more than one agent, or params do not fit. The exports
/// (export_actor_torch, export_actor_onnx) read the flat array layer by layer with them.
std::vector<std::int64_t> checked_actor_widths(const ActorWeights& weights, const char* who);

class ActorPolicy final : public Policy {
 public:
  /// Throws std::invalid_argument when params do not match the shapes.
  ActorPolicy(ActorWeights weights, std::string name);
  ~ActorPolicy() override;

  std::string name() const override { return name_; }
  /// observations [n, obs_dim] -> actions [n, act_dim] in [-1, 1] (n the actors' agents, or any
  /// for a shared actor); std::invalid_argument on a wrong shape.
  void act(const AgentArray& observations, AgentArray& actions) override;
  std::unique_ptr<Policy> clone() const override;

  const ActorWeights& weights() const { return weights_; }

 private:
  struct Impl;
  ActorWeights weights_;
  std::string name_;
  std::unique_ptr<Impl> impl_;
};

/// Loads the actors of a checkpoint file, or of a run directory's checkpoints/latest.ckpt.
/// With `env`, checks that its agent count and spaces match the actors'. Throws
/// std::invalid_argument on a missing, corrupted or mismatched checkpoint.
std::unique_ptr<ActorPolicy> load_trained_policy(const std::filesystem::path& checkpoint_or_run_dir,
                                                 const MultiAgentEnv* env = nullptr);

/// The format tag the actor exports write (export_actor_torch, export_actor_onnx); a reader that sees another one must refuse.
inline constexpr const char* kActorExportFormat = "spa-marl-actor/1";

}  // namespace spa
