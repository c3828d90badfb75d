#pragma once
// What the MPE spread tests share: hand-built states (and, through test_files.hpp, message_of).

#include <string>
#include <vector>

#include "spa/mpe_spread/mpe_spread_env.hpp"
#include "test_files.hpp"  // message_of, which the files including this one use

namespace spa::test {

/// A state at t = 0 with the given agent positions, velocities (none given: at rest) and
/// landmark positions, each a list of (x, y).
inline MpeSpreadState spread_state(const std::vector<std::vector<double>>& agents,
                                   const std::vector<std::vector<double>>& velocities,
                                   const std::vector<std::vector<double>>& landmarks) {
  MpeSpreadState s;
  const auto n = static_cast<Eigen::Index>(agents.size());
  s.agent_pos.resize(n, 2);
  s.agent_vel.setZero(velocities.empty() ? n : static_cast<Eigen::Index>(velocities.size()), 2);
  s.landmark_pos.resize(static_cast<Eigen::Index>(landmarks.size()), 2);
  for (Eigen::Index i = 0; i < n; ++i) s.agent_pos.row(i) << agents[i][0], agents[i][1];
  for (std::size_t i = 0; i < velocities.size(); ++i)
    s.agent_vel.row(static_cast<Eigen::Index>(i)) << velocities[i][0], velocities[i][1];
  for (Eigen::Index l = 0; l < s.landmark_pos.rows(); ++l)
    s.landmark_pos.row(l) << landmarks[l][0], landmarks[l][1];
  return s;
}

}  // namespace spa::test
