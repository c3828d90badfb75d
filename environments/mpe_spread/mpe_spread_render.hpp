#pragma once
// One simple_spread episode recorded and drawn (spa-cli render --env mpe-spread): the landmarks,
// each agent's path with its disc at the end, and the outcome.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spa/core/config_io.hpp"
#include "spa/core/policy.hpp"
#include "spa/mpe_spread/mpe_spread_env.hpp"

namespace spa {

struct SpreadTrace {
  std::uint64_t seed = 0;
  std::string policy;
  double agent_size = 0.0;                 ///< units
  double coverage_threshold = 0.0;         ///< units
  Eigen::ArrayX2d landmarks;               ///< [landmarks, 2]
  std::vector<Eigen::ArrayX2d> positions;  ///< per step (the first: the reset), [n, 2]
  std::vector<double> team_return;         ///< per step after the first: mean over agents of the reward
  SpreadOutcome outcome = SpreadOutcome::kRunning;
  std::size_t steps() const { return positions.empty() ? 0 : positions.size() - 1; }
};

/// Plays one episode of `policy` on `env` from `seed` to its end.
SpreadTrace record_spread_episode(MpeSpreadEnv& env, Policy& policy, std::uint64_t seed);
/// Everything in the trace (world units).
Json to_json(const SpreadTrace& trace);
/// The episode as a standalone SVG: world [-extent, extent]^2 with extent covering every point.
std::string render_spread_svg(const SpreadTrace& trace, const std::string& title);

}  // namespace spa
