#include "spa/flocking/flocking_env.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "spa/core/rng.hpp"
#include "spa/flocking/cell_grid.hpp"
#include "spa/flocking/flocking_layout.hpp"
#include "spa/flocking/geometry.hpp"

namespace spa {

namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector2d row2(const Eigen::ArrayX2d& a, int i) { return {a(i, 0), a(i, 1)}; }

double relu(double x) { return x > 0.0 ? x : 0.0; }

// what the pair searches reuse from step to step, per thread (the vec env steps envs on a pool):
// no allocation per step
struct PairScratch {
  CellGrid grid;
  std::vector<std::pair<int, int>> pairs;
  std::vector<std::pair<double, int>> by_distance;
  struct Close {
    int i, j;
    double d;
  };
  std::vector<Close> close;
};

PairScratch& pair_scratch() {
  thread_local PairScratch scratch;
  return scratch;
}

// the grid of the current positions when the model searches pairs with one, else nullptr
const CellGrid* grid_of(const FlockingModel& m, const FlockingState& s) {
  if (!m.cell_grid) return nullptr;
  CellGrid& grid = pair_scratch().grid;
  grid.build(s.positions, m.pair_reach);
  return &grid;
}

// grid_of, and in `pairs` its candidate pairs (empty without a grid): what the crossing test
// and r_cross read
const CellGrid* grid_and_pairs(const FlockingModel& m, const FlockingState& s,
                               std::vector<std::pair<int, int>>& pairs) {
  const CellGrid* grid = grid_of(m, s);
  pairs.clear();
  if (grid) grid->candidate_pairs(pairs);
  return grid;
}

// agent i's neighbour ids: the first `seen` of its distance ranking, then -1 for padding
void put_ids(const std::vector<std::pair<double, int>>& by_distance, int seen, int k, int* ids) {
  for (int e = 0; e < k; ++e) ids[e] = e < seen ? by_distance[static_cast<std::size_t>(e)].second : -1;
}

}  // namespace

// --- model ----------------------------------------------------------------------------------

FlockingModel FlockingModel::from_config(const FlockingConfig& c) {
  c.validate();
  return from_checked_config(c);
}

FlockingModel FlockingModel::from_checked_config(const FlockingConfig& c) {
  FlockingModel m;
  const double u = c.unit_px;
  m.num_agents = c.num_agents;
  m.num_discs = (c.num_obstacles + 1) / 2;
  m.num_squares = c.num_obstacles / 2;
  m.unit = u;
  const double map_size = c.resolved_map_size();
  m.map = map_size * u;
  m.agent_radius = c.agent_radius * u;
  m.agent_mass = c.agent_mass;
  m.target_half = 0.5 * c.target_size * u;
  m.target_inset = c.target_inset * u;
  m.spawn_radius = c.resolved_spawn_radius() * u;
  m.spawn_body_radius = (c.resolved_spawn_radius() + c.agent_radius) * u;
  m.min_agent_spacing = c.min_agent_spacing * u;
  m.obstacle_size_min = c.obstacle_size_min * u;
  m.obstacle_size_max = c.obstacle_size_max * u;
  m.obstacle_spawn_clearance = c.obstacle_spawn_clearance * u;
  m.obstacle_max_draws = c.obstacle_max_draws;
  m.obstacle_max_restarts = c.obstacle_max_restarts;
  m.spawn_max_draws = c.spawn_max_draws;
  m.spawn_sequential = c.resolved_spawn() == SpawnMethod::kSequential;

  m.max_force = c.agent_mass * c.max_accel * u;
  m.max_speed = c.max_speed * u;
  m.dt = c.dt;

  m.num_rays = c.num_rays;
  m.ray_cos.resize(c.num_rays);
  m.ray_sin.resize(c.num_rays);
  for (int k = 0; k < c.num_rays; ++k) {
    // symmetric about the heading, clockwise-most first: -90, -60, ..., 90 by default
    const double deg = (k - 0.5 * (c.num_rays - 1)) * c.ray_spacing_deg;
    m.ray_cos[k] = std::cos(deg * kPi / 180.0);
    m.ray_sin[k] = std::sin(deg * kPi / 180.0);
  }
  m.detect_range = c.detect_range * u;
  m.heading_min_speed = c.heading_min_speed_px;
  m.flock_centre = c.flock_centre;

  m.arrival_distance = c.resolved_arrival_distance() * u;
  m.episode_steps = c.episode_steps;
  m.action_mode = c.action_mode;
  m.action_dim = c.action_dim();

  m.weight[kTrans] = c.rho_trans / map_size;
  m.weight[kFlock] = c.rho_flock / map_size;
  m.weight[kCol] = c.rho_col / map_size;
  m.weight[kCross] = c.rho_cross / map_size;
  m.weight[kStep] = c.rho_step / map_size;
  m.weight[kStab] = c.rho_stab / map_size;
  m.flock_threshold = c.resolved_flock_threshold() * u;
  m.collision_threshold = c.collision_threshold * u;
  m.crossing_threshold = c.crossing_threshold * u;
  m.proximity_scale = c.proximity_unit == ProximityUnit::kPx ? 1.0 : 1.0 / u;
  m.proximity_penalty = c.proximity_penalty;

  const FlockingLayout layout(c);
  m.obs_dim = layout.observation_dim();
  m.obs_others = layout.others();
  m.neighbours = c.neighbours;
  m.obs_rays = layout.rays();
  m.obs_velocity = layout.velocity();
  m.cell_grid = c.uses_cell_grid();
  m.pair_reach = std::max(m.crossing_threshold, 2.0 * m.agent_radius) * (1.0 + 1e-9);
  return m;
}

// --- reset ----------------------------------------------------------------------------------

namespace {

// obstacles drawn in SPEC 1 order: each size, then its centre until it fits; false = restart
bool place_obstacles(const FlockingModel& m, Rng& rng, FlockingState& s) {
  const Eigen::Vector2d spawn = s.spawn_centre;
  const double spawn_reach = m.spawn_body_radius + m.obstacle_spawn_clearance;
  for (int k = 0; k < m.num_discs; ++k) {
    const double r = 0.5 * rng.uniform(m.obstacle_size_min, m.obstacle_size_max);
    bool placed = false;
    for (int draw = 0; draw < m.obstacle_max_draws && !placed; ++draw) {
      const Eigen::Vector2d c(rng.uniform(r, m.map - r), rng.uniform(r, m.map - r));
      if ((c - spawn).norm() - r < spawn_reach) continue;
      // touching the target counts, hence <=
      if (geometry::point_square_distance(c, s.target, m.target_half) <= r) continue;
      bool free = true;
      for (int j = 0; j < k && free; ++j)
        free = !geometry::discs_overlap(c, r, row2(s.disc_centres, j), s.disc_radii[j]);
      if (!free) continue;
      s.disc_centres.row(k) << c.x(), c.y();
      s.disc_radii[k] = r;
      placed = true;
    }
    if (!placed) return false;
  }
  for (int k = 0; k < m.num_squares; ++k) {
    const double h = 0.5 * rng.uniform(m.obstacle_size_min, m.obstacle_size_max);
    bool placed = false;
    for (int draw = 0; draw < m.obstacle_max_draws && !placed; ++draw) {
      const Eigen::Vector2d c(rng.uniform(h, m.map - h), rng.uniform(h, m.map - h));
      if (geometry::point_square_distance(spawn, c, h) < spawn_reach) continue;
      const Eigen::Vector2d to_target = (c - s.target).cwiseAbs();
      if (to_target.x() <= h + m.target_half && to_target.y() <= h + m.target_half) continue;
      bool free = true;
      for (int j = 0; j < m.num_discs && free; ++j)
        free = !geometry::disc_square_overlap(row2(s.disc_centres, j), s.disc_radii[j], c, h);
      for (int j = 0; j < k && free; ++j)
        free = !geometry::squares_overlap(c, h, row2(s.square_centres, j), s.square_half_sides[j]);
      if (!free) continue;
      s.square_centres.row(k) << c.x(), c.y();
      s.square_half_sides[k] = h;
      placed = true;
    }
    if (!placed) return false;
  }
  return true;
}

// row i of positions: a point uniform by area in the disc, from two uniforms (radius, angle)
void draw_point_in_disc(Rng& rng, const Eigen::Vector2d& centre, double radius, Eigen::ArrayX2d& positions,
                        Eigen::Index i) {
  const double r = radius * std::sqrt(rng.uniform());
  const double a = 2.0 * kPi * rng.uniform();
  positions(i, 0) = centre.x() + r * std::cos(a);
  positions(i, 1) = centre.y() + r * std::sin(a);
}

}  // namespace

bool draw_agent_set(Rng& rng, const Eigen::Vector2d& centre, double radius, double min_spacing2,
                    Eigen::ArrayX2d& positions) {
  const auto n = positions.rows();
  for (Eigen::Index i = 0; i < n; ++i) draw_point_in_disc(rng, centre, radius, positions, i);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i + 1; j < n; ++j)
      if ((positions.row(i) - positions.row(j)).matrix().squaredNorm() < min_spacing2) return false;
  return true;
}

bool place_agents_sequentially(Rng& rng, const Eigen::Vector2d& centre, double radius, double min_spacing2,
                               int max_draws, Eigen::ArrayX2d& positions) {
  const auto n = positions.rows();
  for (Eigen::Index i = 0; i < n; ++i) {
    bool spaced = false;
    for (int draw = 0; draw < max_draws && !spaced; ++draw) {
      draw_point_in_disc(rng, centre, radius, positions, i);
      spaced = true;
      for (Eigen::Index j = 0; j < i && spaced; ++j)
        spaced = (positions.row(i) - positions.row(j)).matrix().squaredNorm() >= min_spacing2;
    }
    if (!spaced) return false;
  }
  return true;
}

void reset_state(const FlockingModel& m, std::uint64_t seed, FlockingState& s) {
  const int n = m.num_agents;
  Rng rng(seed);
  s.seed = seed;
  s.t = 0;
  s.outcome = Outcome::kRunning;
  s.positions.resize(n, 2);
  s.velocities.setZero(n, 2);
  s.disc_centres.setZero(m.num_discs, 2);
  s.disc_radii.setZero(m.num_discs);
  s.square_centres.setZero(m.num_squares, 2);
  s.square_half_sides.setZero(m.num_squares);

  // 1. target: an edge (0 bottom, 1 right, 2 top, 3 left), then the coordinate along it
  const auto edge = rng.below(4);
  const double along = rng.uniform(m.target_inset, m.map - m.target_inset);
  switch (edge) {
    case 0: s.target = {along, m.target_inset}; break;
    case 1: s.target = {m.map - m.target_inset, along}; break;
    case 2: s.target = {along, m.map - m.target_inset}; break;
    default: s.target = {m.target_inset, along}; break;
  }

  // 2. spawn centre: the agents' bodies stay inside the map
  const double R = m.spawn_body_radius;
  s.spawn_centre.x() = rng.uniform(R, m.map - R);
  s.spawn_centre.y() = rng.uniform(R, m.map - R);

  // 3. agents uniform by area in the spawn disc, spaced: redraw the whole set until every pair is
  // (whole_set), or place them one by one (sequential, beyond area_scaling_from agents by default)
  const double spacing2 = m.min_agent_spacing * m.min_agent_spacing;
  bool spaced = false;
  if (m.spawn_sequential) {
    spaced = place_agents_sequentially(rng, s.spawn_centre, m.spawn_radius, spacing2, m.spawn_max_draws, s.positions);
  } else {
    for (int draw = 0; draw < m.spawn_max_draws && !spaced; ++draw)
      spaced = draw_agent_set(rng, s.spawn_centre, m.spawn_radius, spacing2, s.positions);
  }
  if (!spaced)
    throw std::runtime_error("reset(seed " + std::to_string(seed) + "): no agent set with spacing " +
                             std::to_string(m.min_agent_spacing / m.unit) + " units in " +
                             std::to_string(m.spawn_max_draws) + " draws (env.spawn_max_draws, env.spawn = " +
                             (m.spawn_sequential ? "sequential: draws per agent)" : "whole_set)"));

  // 4. obstacles, restarting the whole set when one cannot be placed
  bool placed = false;
  for (int restart = 0; restart < m.obstacle_max_restarts && !placed; ++restart)
    placed = place_obstacles(m, rng, s);
  if (!placed)
    throw std::runtime_error("reset(seed " + std::to_string(seed) + "): obstacles could not be " +
                             "placed in " + std::to_string(m.obstacle_max_restarts) +
                             " restarts (env.obstacle_max_restarts)");

  update_previous_distances(m, s);
}

FlockingState reset_state(const FlockingModel& model, std::uint64_t seed) {
  FlockingState s;
  reset_state(model, seed, s);
  return s;
}

// --- queries --------------------------------------------------------------------------------

double target_distance(const FlockingState& s, int i) {
  return std::hypot(s.positions(i, 0) - s.target.x(), s.positions(i, 1) - s.target.y());
}

double flock_distance(const FlockingModel& m, const FlockingState& s, int i) {
  const int n = m.num_agents;
  const bool all = m.flock_centre == FlockCentre::kAll;
  const int count = all ? n : n - 1;
  if (count == 0) return 0.0;
  double cx = 0.0, cy = 0.0;
  for (int j = 0; j < n; ++j) {
    if (j == i && !all) continue;
    cx += s.positions(j, 0);
    cy += s.positions(j, 1);
  }
  return std::hypot(cx / count - s.positions(i, 0), cy / count - s.positions(i, 1));
}

void update_previous_distances(const FlockingModel& m, FlockingState& s) {
  s.prev_target_distance.resize(m.num_agents);
  s.prev_flock_distance.resize(m.num_agents);
  for (int i = 0; i < m.num_agents; ++i) {
    s.prev_target_distance[i] = target_distance(s, i);
    s.prev_flock_distance[i] = flock_distance(m, s, i);
  }
}

Eigen::Vector2d heading(const FlockingModel& m, const FlockingState& s, int i) {
  const Eigen::Vector2d v = row2(s.velocities, i);
  const double speed = v.norm();
  if (speed >= m.heading_min_speed && speed > 0.0) return v / speed;
  const Eigen::Vector2d to_target = s.target - row2(s.positions, i);
  const double d = to_target.norm();
  return d > 0.0 ? Eigen::Vector2d(to_target / d) : Eigen::Vector2d(1.0, 0.0);
}

bool agent_collides(const FlockingModel& m, const FlockingState& s, int i) {
  const Eigen::Vector2d p = row2(s.positions, i);
  const double r = m.agent_radius;
  if (p.x() - r < 0.0 || p.y() - r < 0.0 || p.x() + r > m.map || p.y() + r > m.map) return true;
  for (int k = 0; k < m.num_discs; ++k)
    if (geometry::discs_overlap(p, r, row2(s.disc_centres, k), s.disc_radii[k])) return true;
  for (int k = 0; k < m.num_squares; ++k)
    if (geometry::disc_square_overlap(p, r, row2(s.square_centres, k), s.square_half_sides[k]))
      return true;
  return false;
}

namespace {

// SPEC 4's crossing: some pair of agents' discs overlap
// (under the grid, `pairs` holds its candidate pairs of the current positions)
bool any_crossing(const FlockingModel& m, const FlockingState& s, const CellGrid* grid,
                  const std::vector<std::pair<int, int>>& pairs) {
  const double cross2 = 4.0 * m.agent_radius * m.agent_radius;
  auto overlap = [&](int i, int j) { return squared_distance(s.positions, i, j) < cross2; };
  if (grid)
    return std::any_of(pairs.begin(), pairs.end(), [&](const auto& p) { return overlap(p.first, p.second); });
  const int n = m.num_agents;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (overlap(i, j)) return true;
  return false;
}

Outcome classify(const FlockingModel& m, const FlockingState& s, const CellGrid* grid,
                 const std::vector<std::pair<int, int>>& pairs) {
  const int n = m.num_agents;
  for (int i = 0; i < n; ++i)
    if (agent_collides(m, s, i)) return Outcome::kCollision;
  if (any_crossing(m, s, grid, pairs)) return Outcome::kCrossing;
  bool arrived = true;
  for (int i = 0; i < n && arrived; ++i) arrived = target_distance(s, i) <= m.arrival_distance;
  if (arrived) return Outcome::kSuccess;
  if (s.t >= m.episode_steps) return Outcome::kTimeout;
  return Outcome::kRunning;
}

}  // namespace

Outcome classify_outcome(const FlockingModel& m, const FlockingState& s) {
  auto& pairs = pair_scratch().pairs;
  const CellGrid* grid = grid_and_pairs(m, s, pairs);
  return classify(m, s, grid, pairs);
}

void check_state_shapes(const FlockingModel& m, const FlockingState& s) {
  auto check = [](bool ok, const char* what, long rows, long expected) {
    if (!ok)
      throw std::invalid_argument(std::string("invalid state.") + what + ": " +
                                  std::to_string(rows) + " rows, expected " +
                                  std::to_string(expected));
  };
  const int n = m.num_agents;
  check(s.positions.rows() == n, "positions", s.positions.rows(), n);
  check(s.velocities.rows() == n, "velocities", s.velocities.rows(), n);
  check(s.prev_target_distance.size() == n, "prev_target_distance", s.prev_target_distance.size(), n);
  check(s.prev_flock_distance.size() == n, "prev_flock_distance", s.prev_flock_distance.size(), n);
  check(s.disc_centres.rows() == m.num_discs, "disc_centres", s.disc_centres.rows(), m.num_discs);
  check(s.disc_radii.size() == m.num_discs, "disc_radii", s.disc_radii.size(), m.num_discs);
  check(s.square_centres.rows() == m.num_squares, "square_centres", s.square_centres.rows(),
        m.num_squares);
  check(s.square_half_sides.size() == m.num_squares, "square_half_sides",
        s.square_half_sides.size(), m.num_squares);
}

// --- observation ----------------------------------------------------------------------------

namespace {

// env.neighbours = k: the k nearest others of agent i, nearest first (ties: lower index first),
// as (squared distance, index) in by_distance[0 .. returned count)
int nearest_others(const FlockingModel& m, const FlockingState& s, int i, const CellGrid* grid,
                   std::vector<std::pair<double, int>>& by_distance) {
  if (grid) return grid->nearest(s.positions, i, m.neighbours, by_distance);
  const int n = m.num_agents;
  by_distance.clear();
  for (int j = 0; j < n; ++j)
    if (j != i) by_distance.emplace_back(squared_distance(s.positions, i, j), j);
  const int seen = std::min(m.neighbours, n - 1);
  std::partial_sort(by_distance.begin(), by_distance.begin() + seen, by_distance.end());
  return seen;
}

// each neighbour as (offset over G, relative velocity over 2 v_max, 1); zeros after the last
// when n - 1 < k
void observe_neighbours(const FlockingModel& m, const FlockingState& s, int i, const CellGrid* grid,
                        double* out, int* ids) {
  const double inv_map = 1.0 / m.map, inv_speed = 0.5 / m.max_speed;
  const Eigen::Vector2d p = row2(s.positions, i);
  auto& by_distance = pair_scratch().by_distance;
  const int seen = nearest_others(m, s, i, grid, by_distance);
  std::fill(out, out + 5 * m.neighbours, 0.0);
  for (int e = 0; e < seen; ++e) {
    const int j = by_distance[static_cast<std::size_t>(e)].second;
    double* f = out + 5 * e;
    f[0] = (s.positions(j, 0) - p.x()) * inv_map;
    f[1] = (s.positions(j, 1) - p.y()) * inv_map;
    f[2] = (s.velocities(j, 0) - s.velocities(i, 0)) * inv_speed;
    f[3] = (s.velocities(j, 1) - s.velocities(i, 1)) * inv_speed;
    f[4] = 1.0;
  }
  if (ids) put_ids(by_distance, seen, m.neighbours, ids);
}

// under env.neighbours, ids (nullable) receives who is in each neighbour record
double observe_agent(const FlockingModel& m, const FlockingState& s, int i, const CellGrid* grid,
                     double* row, int* ids) {
  const int n = m.num_agents;
  const double inv_map = 1.0 / m.map;
  const Eigen::Vector2d p = row2(s.positions, i);

  // relative positions, world frame
  row[0] = (s.target.x() - p.x()) * inv_map;
  row[1] = (s.target.y() - p.y()) * inv_map;
  if (m.neighbours == 0) {
    for (int j = 0, col = m.obs_others; j < n; ++j) {
      if (j == i) continue;
      row[col++] = (s.positions(j, 0) - p.x()) * inv_map;
      row[col++] = (s.positions(j, 1) - p.y()) * inv_map;
    }
  } else {
    observe_neighbours(m, s, i, grid, row + m.obs_others, ids);
  }

  // rangefinders: hit distances from the centre, first held in the ray slots of the row; shapes
  // farther than `reach` cannot change a capped reading, so they are skipped before any ray
  const Eigen::Vector2d h = heading(m, s, i);
  const double reach = m.detect_range + m.agent_radius;
  double* t = row + m.obs_rays;
  const int K = m.num_rays;
  for (int k = 0; k < K; ++k) t[k] = reach;
  auto dir = [&](int k) {
    return Eigen::Vector2d(h.x() * m.ray_cos[k] - h.y() * m.ray_sin[k],
                           h.x() * m.ray_sin[k] + h.y() * m.ray_cos[k]);
  };
  bool inside = geometry::point_wall_distance(p, m.map) <= 0.0;
  if (!inside && geometry::point_wall_distance(p, m.map) < reach)
    for (int k = 0; k < K; ++k) t[k] = std::min(t[k], geometry::ray_walls(p, dir(k), m.map));
  for (int d = 0; d < m.num_discs && !inside; ++d) {
    const Eigen::Vector2d c = row2(s.disc_centres, d);
    const double r = s.disc_radii[d];
    const double dist = (p - c).norm();
    if (dist - r >= reach) continue;
    if (dist <= r) {
      inside = true;
      break;
    }
    for (int k = 0; k < K; ++k) t[k] = std::min(t[k], geometry::ray_disc(p, dir(k), c, r));
  }
  const double reach2 = reach * reach;
  for (int q = 0; q < m.num_squares && !inside; ++q) {
    const Eigen::Vector2d c = row2(s.square_centres, q);
    const double half = s.square_half_sides[q];
    // the squared gap, not point_square_distance: the cull and the inside test need no root,
    // and hypot was the largest single cost of a step
    const double dx = std::max(std::abs(p.x() - c.x()) - half, 0.0);
    const double dy = std::max(std::abs(p.y() - c.y()) - half, 0.0);
    if (dx * dx + dy * dy >= reach2) continue;
    if (dx == 0.0 && dy == 0.0) {
      inside = true;
      break;
    }
    for (int k = 0; k < K; ++k) t[k] = std::min(t[k], geometry::ray_square(p, dir(k), c, half));
  }
  double min_reading = m.detect_range;
  const double inv_detect = 1.0 / m.detect_range;
  for (int k = 0; k < K; ++k) {
    const double reading = inside ? 0.0 : std::clamp(t[k] - m.agent_radius, 0.0, m.detect_range);
    min_reading = std::min(min_reading, reading);
    t[k] = reading * inv_detect;
  }

  const double inv_speed = 1.0 / m.max_speed;
  row[m.obs_velocity] = s.velocities(i, 0) * inv_speed;
  row[m.obs_velocity + 1] = s.velocities(i, 1) * inv_speed;
  return min_reading;
}

}  // namespace

double observe_agent(const FlockingModel& m, const FlockingState& s, int i, double* row) {
  return observe_agent(m, s, i, m.neighbours ? grid_of(m, s) : nullptr, row, nullptr);
}

void observed_neighbours(const FlockingModel& m, const FlockingState& s, std::vector<int>& ids) {
  ids.clear();
  if (m.neighbours == 0) return;
  const int k = m.neighbours;
  ids.resize(static_cast<std::size_t>(m.num_agents) * k);
  const CellGrid* grid = grid_of(m, s);
  auto& by_distance = pair_scratch().by_distance;
  for (int i = 0; i < m.num_agents; ++i)
    put_ids(by_distance, nearest_others(m, s, i, grid, by_distance), k, ids.data() + i * k);
}

namespace {

int* ids_of(const FlockingModel& m, std::vector<int>* ids) {
  if (!ids) return nullptr;
  ids->resize(static_cast<std::size_t>(m.num_agents) * m.neighbours);
  return m.neighbours ? ids->data() : nullptr;
}

}  // namespace

void observe(const FlockingModel& m, const FlockingState& s, AgentArray& obs, std::vector<int>* ids) {
  if (obs.rows() != m.num_agents || obs.cols() != m.obs_dim) obs.resize(m.num_agents, m.obs_dim);
  const CellGrid* grid = m.neighbours ? grid_of(m, s) : nullptr;
  int* id = ids_of(m, ids);
  for (int i = 0; i < m.num_agents; ++i)
    observe_agent(m, s, i, grid, obs.row(i).data(), id ? id + i * m.neighbours : nullptr);
}

// --- step -----------------------------------------------------------------------------------

namespace {

void check_actions(const FlockingModel& m, const AgentArray& actions) {
  if (actions.rows() != m.num_agents || actions.cols() != m.action_dim) {
    std::ostringstream msg;
    msg << "invalid actions of shape [" << actions.rows() << ", " << actions.cols()
        << "]: expected [" << m.num_agents << ", " << m.action_dim << "]";
    throw std::invalid_argument(msg.str());
  }
  for (int i = 0; i < m.num_agents; ++i) {
    if (actions.row(i).allFinite()) continue;
    std::ostringstream msg;
    msg << "invalid action of agent " << i << " = (";
    for (int k = 0; k < m.action_dim; ++k) msg << (k ? ", " : "") << actions(i, k);
    msg << "): expected finite numbers";
    throw std::invalid_argument(msg.str());
  }
}

void size_result(const FlockingModel& m, StepResult& out) {
  const int n = m.num_agents;
  if (out.observations.rows() != n || out.observations.cols() != m.obs_dim)
    out.observations.resize(n, m.obs_dim);
  if (out.rewards.size() != n) out.rewards.resize(n);
  if (out.reward_terms.rows() != n || out.reward_terms.cols() != kNumRewardTerms)
    out.reward_terms.resize(n, kNumRewardTerms);
  if (out.info.rows() != n || out.info.cols() != kNumInfoColumns) out.info.resize(n, kNumInfoColumns);
}

}  // namespace

void step_state(const FlockingModel& m, FlockingState& s, const AgentArray& actions,
                StepResult& out, std::vector<int>* ids) {
  if (s.outcome != Outcome::kRunning)
    throw std::logic_error(std::string("step() after the episode ended (outcome ") +
                           outcome_name(s.outcome) + "): call reset() first");
  check_actions(m, actions);
  size_result(m, out);
  const int n = m.num_agents;

  // semi-implicit Euler: velocity first, clipped to v_max, then position
  const double inv_mass = 1.0 / m.agent_mass;
  const double max_speed2 = m.max_speed * m.max_speed;
  for (int i = 0; i < n; ++i) {
    double force = 0.0, fx = 0.0, fy = 0.0;  // |F| and F, mass px/step^2
    action_to_force(m.action_mode, &actions(i, 0), m.max_force, fx, fy, force);
    double vx = s.velocities(i, 0) + fx * inv_mass * m.dt;
    double vy = s.velocities(i, 1) + fy * inv_mass * m.dt;
    const double speed2 = vx * vx + vy * vy;
    if (speed2 > max_speed2) {
      const double scale = m.max_speed / std::sqrt(speed2);
      vx *= scale;
      vy *= scale;
    }
    s.velocities(i, 0) = vx;
    s.velocities(i, 1) = vy;
    s.positions(i, 0) += vx * m.dt;
    s.positions(i, 1) += vy * m.dt;
    out.info(i, kInfoForce) = force / m.unit;
  }
  s.t += 1;

  auto& pairs = pair_scratch().pairs;
  const CellGrid* grid = grid_and_pairs(m, s, pairs);
  s.outcome = classify(m, s, grid, pairs);
  out.outcome = static_cast<int>(s.outcome);
  out.terminated = s.outcome == Outcome::kCollision || s.outcome == Outcome::kCrossing ||
                   s.outcome == Outcome::kSuccess;
  out.truncated = s.outcome == Outcome::kTimeout;
  out.t = s.t;

  const bool pay_proximity =
      m.proximity_penalty == ProximityPenalty::kEveryStep || out.terminated;
  // r_cross of every agent, summed in the kCross column: each close pair's distance once (hypot
  // is symmetric to the bit), added to both agents in increasing partner order, as a per-agent
  // loop over j would add them. A pair whose squared distance clears th_cross^2 by more than the
  // rounding of either is skipped before the hypot: it cannot pass the test
  auto& close = pair_scratch().close;
  close.clear();
  const double cull2 = m.crossing_threshold * m.crossing_threshold * (1.0 + 1e-9);
  auto consider = [&](int i, int j) {
    if (squared_distance(s.positions, i, j) >= cull2) return;
    const double d_ij = std::hypot(s.positions(i, 0) - s.positions(j, 0),
                                   s.positions(i, 1) - s.positions(j, 1));
    if (d_ij < m.crossing_threshold) close.push_back({i, j, d_ij});
  };
  if (grid) {
    for (const auto& [i, j] : pairs) consider(i, j);
    // the all-pairs loop's order: by i, then j
    std::sort(close.begin(), close.end(), [](const auto& a, const auto& b) {
      return a.i != b.i ? a.i < b.i : a.j < b.j;
    });
  } else {
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) consider(i, j);
  }
  for (int i = 0; i < n; ++i) out.reward_terms(i, kCross) = 0.0;
  for (const auto& c : close) {
    out.reward_terms(c.i, kCross) += c.d - m.crossing_threshold;
    out.reward_terms(c.j, kCross) += c.d - m.crossing_threshold;
  }
  int* id = ids_of(m, ids);
  for (int i = 0; i < n; ++i) {
    const double d_obs = observe_agent(m, s, i, m.neighbours ? grid : nullptr,
                                       out.observations.row(i).data(),
                                       id ? id + i * m.neighbours : nullptr);
    const double d_tar = target_distance(s, i);
    const double d_f = flock_distance(m, s, i);
    const double r_cross = out.reward_terms(i, kCross);
    const double r_col = d_obs < m.collision_threshold ? d_obs - m.collision_threshold : 0.0;

    double* terms = out.reward_terms.row(i).data();
    terms[kTrans] = s.prev_target_distance[i] - d_tar;
    terms[kFlock] = relu(s.prev_flock_distance[i] - m.flock_threshold) - relu(d_f - m.flock_threshold);
    terms[kCol] = pay_proximity ? r_col * m.proximity_scale : 0.0;
    terms[kCross] = pay_proximity ? r_cross * m.proximity_scale : 0.0;
    terms[kStep] = -1.0;
    terms[kStab] = -out.info(i, kInfoForce);
    double r = 0.0;
    for (int k = 0; k < kNumRewardTerms; ++k) r += m.weight[k] * terms[k];
    out.rewards[i] = r;
    out.info(i, kInfoFlockDistance) = d_f / m.unit;

    s.prev_target_distance[i] = d_tar;
    s.prev_flock_distance[i] = d_f;
  }
}

// --- env ------------------------------------------------------------------------------------

FlockingEnv::FlockingEnv(const FlockingConfig& config)
    : config_(config), model_(FlockingModel::from_config(config)) {
  observation_spec_.low.assign(model_.obs_dim, -1.0);
  observation_spec_.high.assign(model_.obs_dim, 1.0);
  for (int k = 0; k < model_.num_rays; ++k) observation_spec_.low[model_.obs_rays + k] = 0.0;
  action_spec_.low.assign(model_.action_dim, -1.0);
  action_spec_.high.assign(model_.action_dim, 1.0);
  action_spec_.periodic.assign(model_.action_dim, false);
  if (config.angle_component() >= 0) action_spec_.periodic[config.angle_component()] = true;
  const FlockingLayout layout(config);
  observation_spec_.slices = layout.observation_slices();
  action_spec_.slices = layout.action_slices();
  size_result(model_, result_);
  result_.observations.setZero();
  result_.rewards.setZero();
  result_.reward_terms.setZero();
  result_.info.setZero();
}

const AgentArray& FlockingEnv::reset(std::uint64_t seed) {
  reset_state(model_, seed, state_);
  observe(model_, state_, result_.observations, &neighbour_ids_);
  result_.rewards.setZero();
  result_.reward_terms.setZero();
  for (int i = 0; i < model_.num_agents; ++i) {
    result_.info(i, kInfoForce) = 0.0;
    result_.info(i, kInfoFlockDistance) = state_.prev_flock_distance[i] / model_.unit;
  }
  result_.terminated = false;
  result_.truncated = false;
  result_.outcome = static_cast<int>(Outcome::kRunning);
  result_.t = 0;
  has_episode_ = true;
  return result_.observations;
}

const StepResult& FlockingEnv::step(const AgentArray& actions) {
  if (!has_episode_) throw std::logic_error("step() before reset()");
  step_state(model_, state_, actions, result_, &neighbour_ids_);
  return result_;
}

std::unique_ptr<MultiAgentEnv> FlockingEnv::clone() const {
  return std::make_unique<FlockingEnv>(*this);
}

const AgentArray& FlockingEnv::set_state(const FlockingState& state) {
  check_state_shapes(model_, state);
  state_ = state;
  observe(model_, state_, result_.observations, &neighbour_ids_);
  result_.outcome = static_cast<int>(state_.outcome);
  result_.terminated = state_.outcome == Outcome::kCollision ||
                       state_.outcome == Outcome::kCrossing || state_.outcome == Outcome::kSuccess;
  result_.truncated = state_.outcome == Outcome::kTimeout;
  result_.t = state_.t;
  has_episode_ = true;
  return result_.observations;
}

}  // namespace spa
