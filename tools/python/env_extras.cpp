#include "env_extras.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <typeinfo>

#include "arrays.hpp"
#include "spa/flocking/flocking_env.hpp"
#include "spa/mpe_spread/mpe_spread_env.hpp"

namespace spa_python {

namespace {

/// state["outcome"] as an outcome code of `spec`; ValueError otherwise.
int outcome_code(const py::dict& d, const spa::EpisodeSpec& spec) {
  const int outcome = d["outcome"].cast<int>();
  if (outcome < 0 || outcome >= static_cast<int>(spec.outcomes.size()))
    throw py::value_error("state['outcome'] = " + std::to_string(outcome) + ": not an outcome code");
  return outcome;
}

// --- flocking -------------------------------------------------------------------------------

class FlockingExtras final : public EnvExtras {
 public:
  /// Bounds of write_state's vector. Alive agents' discs lie in the map, and the move that ends
  /// an episode is at most v_max dt long, so a centre lies within v_max dt of the map (the agent
  /// radius is more than any rounding); speeds are clipped to v_max, as the observation's
  /// velocity is to [-1, 1].
  explicit FlockingExtras(const spa::FlockingModel& m) {
    const auto n = static_cast<std::size_t>(m.num_agents);
    const double reach = m.max_speed * m.dt, speed = m.max_speed;
    state_low_.resize(4 * n);
    state_high_.resize(4 * n);
    for (std::size_t k = 0; k < 2 * n; ++k) {
      state_low_[k] = -reach;
      state_high_[k] = m.map + reach;
      state_low_[2 * n + k] = -speed;
      state_high_[2 * n + k] = speed;
    }
  }

  /// Positions [n, 2] then velocities [n, 2], px and px/step, flattened.
  void write_state(const spa::MultiAgentEnv& env, double* out) const override {
    const spa::FlockingState& s = flocking(env).state();
    const auto n = s.positions.rows();
    for (Eigen::Index i = 0; i < n; ++i)
      for (int k = 0; k < 2; ++k) {
        out[2 * i + k] = s.positions(i, k);
        out[2 * n + 2 * i + k] = s.velocities(i, k);
      }
  }

  /// episode_raster.hpp's picture.
  spa::RgbImage frame(const spa::MultiAgentEnv& env) const override {
    const auto& e = flocking(env);
    return spa::rasterize(e.model(), e.state());
  }

  py::dict snapshot(const spa::MultiAgentEnv& env) const override {
    const spa::FlockingState& s = flocking(env).state();
    py::dict d;
    d["seed"] = s.seed;
    d["t"] = s.t;
    d["outcome"] = static_cast<int>(s.outcome);
    d["positions"] = rows_array(s.positions);
    d["velocities"] = rows_array(s.velocities);
    d["target"] = vector_array(s.target.data(), 2);
    d["spawn_centre"] = vector_array(s.spawn_centre.data(), 2);
    d["disc_centres"] = rows_array(s.disc_centres);
    d["disc_radii"] = vector_array(s.disc_radii.data(), s.disc_radii.size());
    d["square_centres"] = rows_array(s.square_centres);
    d["square_half_sides"] = vector_array(s.square_half_sides.data(), s.square_half_sides.size());
    d["prev_target_distance"] = vector_array(s.prev_target_distance.data(), s.prev_target_distance.size());
    d["prev_flock_distance"] = vector_array(s.prev_flock_distance.data(), s.prev_flock_distance.size());
    return d;
  }

  void restore(spa::MultiAgentEnv& env, const py::dict& d) const override {
    spa::FlockingState s;
    s.seed = d["seed"].cast<std::uint64_t>();
    s.t = d["t"].cast<int>();
    s.outcome = static_cast<spa::Outcome>(outcome_code(d, spa::flocking_episode_spec()));
    read_rows(d, "positions", s.positions);
    read_rows(d, "velocities", s.velocities);
    read_vector(d, "target", s.target, 2);
    read_vector(d, "spawn_centre", s.spawn_centre, 2);
    read_rows(d, "disc_centres", s.disc_centres);
    read_vector(d, "disc_radii", s.disc_radii, -1);
    read_rows(d, "square_centres", s.square_centres);
    read_vector(d, "square_half_sides", s.square_half_sides, -1);
    read_vector(d, "prev_target_distance", s.prev_target_distance, -1);
    read_vector(d, "prev_flock_distance", s.prev_flock_distance, -1);
    dynamic_cast<spa::FlockingEnv&>(env).set_state(s);  // std::invalid_argument on other shapes
  }

 private:
  static const spa::FlockingEnv& flocking(const spa::MultiAgentEnv& env) {
    return dynamic_cast<const spa::FlockingEnv&>(env);
  }
};

// --- MPE spread -----------------------------------------------------------------------------

/// MPE2's picture (simple_env.py's draw): a 700 px white square, the camera reaching the entity
/// farthest from the origin (cam_range), every agent then every landmark a disc of its size
/// times 350 px in its colour times 200, with a black 1 px border. A pixel is in a disc when its
/// integer coordinates lie within the radius (pygame's own rasterisation is not reproduced).
constexpr int kSpreadFramePx = 700;
constexpr double kSpreadLandmarkSize = 0.05;  // MPE2's Entity.size, which simple_spread keeps for landmarks
constexpr std::uint8_t kSpreadAgentColour[3] = {70, 70, 170};     // (0.35, 0.35, 0.85) * 200
constexpr std::uint8_t kSpreadLandmarkColour[3] = {50, 50, 50};   // (0.25, 0.25, 0.25) * 200

class SpreadExtras final : public EnvExtras {
 public:
  /// MPE2's state(): every agent's observation, concatenated; bounded as they are.
  explicit SpreadExtras(const spa::MpeSpreadEnv& env) {
    const spa::BoxSpec& obs = env.observation_spec();
    for (int i = 0; i < env.num_agents(); ++i) {
      state_low_.insert(state_low_.end(), obs.low.begin(), obs.low.end());
      state_high_.insert(state_high_.end(), obs.high.begin(), obs.high.end());
    }
  }

  void write_state(const spa::MultiAgentEnv& env, double* out) const override {
    const spa::AgentArray& obs = spread(env).last_result().observations;  // row-major: agent by agent
    std::copy(obs.data(), obs.data() + obs.size(), out);
  }

  spa::RgbImage frame(const spa::MultiAgentEnv& env) const override {
    const auto& e = spread(env);
    const spa::MpeSpreadState& s = e.state();
    spa::RgbImage image;
    image.width = image.height = kSpreadFramePx;
    image.pixels.assign(static_cast<std::size_t>(kSpreadFramePx) * kSpreadFramePx * 3, 255);
    // cam_range = np.max(np.abs(all entity positions))
    double cam = std::max(s.agent_pos.abs().maxCoeff(), s.landmark_pos.rows() ? s.landmark_pos.abs().maxCoeff() : 0.0);
    if (!(cam > 0.0)) cam = 1.0;
    const auto disc = [&](double px, double py, double size, const std::uint8_t (&colour)[3]) {
      // x = (x / cam_range) * width // 2 * 0.9 + width // 2, y likewise with y flipped
      const double half = kSpreadFramePx / 2;
      const double x = std::floor(px / cam * kSpreadFramePx / 2.0) * 0.9 + half;
      const double y = std::floor(-py / cam * kSpreadFramePx / 2.0) * 0.9 + half;
      const double r = size * 350.0;
      const int row0 = std::max(0, static_cast<int>(std::floor(y - r))), row1 = std::min(kSpreadFramePx - 1, static_cast<int>(std::ceil(y + r)));
      const int col0 = std::max(0, static_cast<int>(std::floor(x - r))), col1 = std::min(kSpreadFramePx - 1, static_cast<int>(std::ceil(x + r)));
      for (int row = row0; row <= row1; ++row)
        for (int col = col0; col <= col1; ++col) {
          const double d = std::hypot(col - x, row - y);
          if (d > r) continue;
          std::uint8_t* p = image.pixels.data() + (static_cast<std::size_t>(row) * kSpreadFramePx + col) * 3;
          for (int c = 0; c < 3; ++c) p[c] = d > r - 1.0 ? 0 : colour[c];
        }
    };
    for (Eigen::Index i = 0; i < s.agent_pos.rows(); ++i)
      disc(s.agent_pos(i, 0), s.agent_pos(i, 1), e.config().agent_size, kSpreadAgentColour);
    for (Eigen::Index l = 0; l < s.landmark_pos.rows(); ++l)
      disc(s.landmark_pos(l, 0), s.landmark_pos(l, 1), kSpreadLandmarkSize, kSpreadLandmarkColour);
    return image;
  }

  py::dict snapshot(const spa::MultiAgentEnv& env) const override {
    const spa::MpeSpreadState& s = spread(env).state();
    py::dict d;
    d["seed"] = s.seed;
    d["t"] = s.t;
    d["outcome"] = static_cast<int>(s.outcome);
    d["agent_pos"] = rows_array(s.agent_pos);
    d["agent_vel"] = rows_array(s.agent_vel);
    d["landmark_pos"] = rows_array(s.landmark_pos);
    return d;
  }

  void restore(spa::MultiAgentEnv& env, const py::dict& d) const override {
    spa::MpeSpreadState s;
    s.seed = d["seed"].cast<std::uint64_t>();
    s.t = d["t"].cast<int>();
    s.outcome = static_cast<spa::SpreadOutcome>(outcome_code(d, spa::mpe_spread_episode_spec()));
    read_rows(d, "agent_pos", s.agent_pos);
    read_rows(d, "agent_vel", s.agent_vel);
    read_rows(d, "landmark_pos", s.landmark_pos);
    dynamic_cast<spa::MpeSpreadEnv&>(env).set_state(s);  // std::invalid_argument via check_state
  }

 private:
  static const spa::MpeSpreadEnv& spread(const spa::MultiAgentEnv& env) {
    return dynamic_cast<const spa::MpeSpreadEnv&>(env);
  }
};

}  // namespace

std::unique_ptr<EnvExtras> extras_for(const spa::MultiAgentEnv& env) {
  if (const auto* f = dynamic_cast<const spa::FlockingEnv*>(&env)) return std::make_unique<FlockingExtras>(f->model());
  if (const auto* s = dynamic_cast<const spa::MpeSpreadEnv*>(&env)) return std::make_unique<SpreadExtras>(*s);
  throw std::invalid_argument(std::string("spa_marl has no Python view of the env type ") + typeid(env).name() +
                              ": only FlockingEnv and MpeSpreadEnv");
}

}  // namespace spa_python
