#pragma once
// The torch backend (learner.backend = torch) and the state-dict export: spa::learn_torch, the one
// library of the learners that links LibTorch. No torch in this header.
//
// A program that links it calls register_torch_backend() once (spa::cli::run does); then every
// learner and behaviour cloning with learner.backend = torch runs its networks as torch::nn
// modules, differentiated by autograd and stepped by torch::optim::Adam, batched across agents:
// one product per layer for the n agents (torch::baddbmm over [agents, rows, features]).

#include <filesystem>

#include "spa/learn/trained_policy.hpp"

namespace spa {

/// Registers the torch backend (network_backend.hpp); idempotent.
void register_torch_backend();

/// Writes the actors as a file Python's `torch.load(path)` reads (torch::pickle_save's zip
/// format) into a dict: "format" (kActorExportFormat), "num_agents", "obs_dim", "act_dim",
/// "hidden" (list of int), "shared" (one actor for every agent: then num_agents is 1) and "state_dict": str -> float32 tensor, the parameters of a
/// torch.nn.ModuleList "agents" of one nn.Sequential(Linear, Tanh, ..., Linear, Tanh) per agent:
/// "agents.{a}.{2k}.weight" [out, in] (nn.Linear's y = x W^T + b) and "agents.{a}.{2k}.bias"
/// [out]. Written atomically. Throws std::invalid_argument when params do not match the shapes,
/// std::runtime_error when the file cannot be written.
void export_actor_torch(const ActorWeights& weights, const std::filesystem::path& out);

}  // namespace spa
