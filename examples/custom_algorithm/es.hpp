#pragma once
// A learner family from outside the tree: the (1+1) evolution strategy (Rechenberg; the
// random-search baseline of Mania et al. 2018 in its simplest form) over the actors' parameters.
// Each iteration perturbs every parameter by sigma N(0, 1) and keeps the candidate when its return
// on an episode beats the current actors' return on the same episode (same seed). No gradients,
// no critic: a family that shares nothing with the DDPG or PPO ones but the run around it
// (spa::TrainingRun: episodes' rows, evaluations, checkpoints, resume, results.json).

namespace es {

/// Registers `--algo es` (family "es") in spa-marl's algorithm registry.
void register_es();

}  // namespace es
