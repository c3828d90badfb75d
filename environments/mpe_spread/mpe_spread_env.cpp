#include "spa/mpe_spread/mpe_spread_env.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "spa/core/rng.hpp"

namespace spa {

// Every formula below keeps MPE2's order of floating-point operations (the trace test compares
// with MPE2 to 1e-9 and in practice agrees to the last bit); the comments name the Python each
// line follows.

namespace {

/// numpy's logaddexp(0, z) (npy_logaddexp): the softplus log(1 + e^z) without overflow.
double softplus(double z) {
  if (z == 0.0) return 0.693147180559945309417232121458176568;  // NPY_LOGE2
  const double tmp = 0.0 - z;
  if (tmp > 0.0) return 0.0 + std::log1p(std::exp(-tmp));
  return z + std::log1p(std::exp(tmp));
}

/// np.sqrt(np.sum(np.square(p - q))) of two 2-vectors.
double distance(double px, double py, double qx, double qy) {
  const double dx = px - qx, dy = py - qy;
  return std::sqrt(dx * dx + dy * dy);
}

/// MPE2's continuous rule for one agent: u clipped to [-1, 1], a = (u + 1) / 2 in [0, 1] (what
/// MPE2's ClipOutOfBoundsWrapper would pass on), force = sensitivity (a[2] - a[1], a[4] - a[3]).
void action_force(const MpeSpreadConfig& c, const double* u, double& fx, double& fy) {
  double a[MpeSpreadConfig::kActionDim];
  for (int k = 0; k < MpeSpreadConfig::kActionDim; ++k) a[k] = (std::clamp(u[k], -1.0, 1.0) + 1.0) / 2.0;
  // agent.action.u[0] += action[2] - action[1]; agent.action.u *= sensitivity
  fx = (0.0 + (a[2] - a[1])) * c.sensitivity;
  fy = (0.0 + (a[4] - a[3])) * c.sensitivity;
}

void check_actions(const MpeSpreadConfig& c, const AgentArray& actions) {
  if (actions.rows() != c.num_agents || actions.cols() != MpeSpreadConfig::kActionDim) {
    std::ostringstream msg;
    msg << "invalid actions of shape [" << actions.rows() << ", " << actions.cols()
        << "]: expected [" << c.num_agents << ", " << MpeSpreadConfig::kActionDim << "]";
    throw std::invalid_argument(msg.str());
  }
  for (int i = 0; i < c.num_agents; ++i) {
    if (actions.row(i).allFinite()) continue;
    std::ostringstream msg;
    msg << "invalid action of agent " << i << " = (";
    for (int k = 0; k < MpeSpreadConfig::kActionDim; ++k) msg << (k ? ", " : "") << actions(i, k);
    msg << "): expected finite numbers";
    throw std::invalid_argument(msg.str());
  }
}

void size_result(const MpeSpreadConfig& c, StepResult& out) {
  const int n = c.num_agents;
  if (out.observations.rows() != n || out.observations.cols() != c.observation_dim())
    out.observations.resize(n, c.observation_dim());
  if (out.rewards.size() != n) out.rewards.resize(n);
  if (out.reward_terms.rows() != n || out.reward_terms.cols() != kNumSpreadRewardTerms)
    out.reward_terms.resize(n, kNumSpreadRewardTerms);
  if (out.info.rows() != n || out.info.cols() != kNumSpreadInfoColumns)
    out.info.resize(n, kNumSpreadInfoColumns);
}

/// Indices of the `k` entities of `pos` nearest to (x, y), nearest first, ties by index; fewer
/// when there are fewer (`skip`, if >= 0, is left out). MPE2's nearest_entities sorts by
/// np.linalg.norm with np.argsort; the squared distance orders the same (exact ties aside,
/// which a continuous state never has).
void nearest(const Eigen::ArrayX2d& pos, double x, double y, int skip, int k,
             std::vector<std::pair<double, int>>& order) {
  order.clear();
  for (int j = 0; j < pos.rows(); ++j) {
    if (j == skip) continue;
    const double dx = pos(j, 0) - x, dy = pos(j, 1) - y;
    order.emplace_back(dx * dx + dy * dy, j);
  }
  const auto keep = std::min<std::size_t>(order.size(), static_cast<std::size_t>(k));
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(keep), order.end());
  order.resize(keep);
}

/// Agent i's observation into row[0 .. observation_dim); its others' ids into ids[0 .. k) under
/// others_as_set (nullable).
void observe_agent(const MpeSpreadConfig& c, const MpeSpreadState& s, int i, double* row, int* ids,
                   std::vector<std::pair<double, int>>& order) {
  const double x = s.agent_pos(i, 0), y = s.agent_pos(i, 1);
  int col = 0;
  // [agent.state.p_vel] + [agent.state.p_pos]
  row[col++] = s.agent_vel(i, 0);
  row[col++] = s.agent_vel(i, 1);
  row[col++] = x;
  row[col++] = y;
  // entity_pos: e.state.p_pos - agent.state.p_pos per landmark, all in order or the k nearest
  const int n_landmarks = static_cast<int>(s.landmark_pos.rows());
  if (c.num_landmark_neighbors == 0) {
    for (int l = 0; l < n_landmarks; ++l) {
      row[col++] = s.landmark_pos(l, 0) - x;
      row[col++] = s.landmark_pos(l, 1) - y;
    }
  } else {
    nearest(s.landmark_pos, x, y, -1, c.num_landmark_neighbors, order);
    for (const auto& [d2, l] : order) {
      row[col++] = s.landmark_pos(l, 0) - x;
      row[col++] = s.landmark_pos(l, 1) - y;
    }
    for (auto r = order.size(); r < static_cast<std::size_t>(c.num_landmark_neighbors); ++r) {
      row[col++] = 0.0;
      row[col++] = 0.0;
    }
  }
  // other_pos: o.state.p_pos - agent.state.p_pos, all others in order or the k nearest
  if (c.num_agent_neighbors == 0) {
    for (int j = 0; j < c.num_agents; ++j) {
      if (j == i) continue;
      row[col++] = s.agent_pos(j, 0) - x;
      row[col++] = s.agent_pos(j, 1) - y;
    }
  } else {
    nearest(s.agent_pos, x, y, i, c.num_agent_neighbors, order);
    for (int r = 0; r < c.num_agent_neighbors; ++r) {
      const bool present = r < static_cast<int>(order.size());
      const int j = present ? order[static_cast<std::size_t>(r)].second : -1;
      row[col++] = present ? s.agent_pos(j, 0) - x : 0.0;
      row[col++] = present ? s.agent_pos(j, 1) - y : 0.0;
      if (c.others_as_set) row[col++] = present ? 1.0 : 0.0;
      if (ids) ids[r] = j;
    }
  }
  // comm: o.state.c of the same others, zeros (every agent is silent)
  for (int r = 0; r < MpeSpreadConfig::kCommDim * c.observed_agents(); ++r) row[col++] = 0.0;
}

}  // namespace

// --- state ----------------------------------------------------------------------------------

void reset_state(const MpeSpreadConfig& c, std::uint64_t seed, MpeSpreadState& s) {
  Rng rng(seed);
  const double h = c.spawn_half_size;
  s.seed = seed;
  s.agent_pos.resize(c.num_agents, 2);
  s.agent_vel.setZero(c.num_agents, 2);
  s.landmark_pos.resize(c.resolved_num_landmarks(), 2);
  // np_random.uniform(-1, +1, dim_p) per agent, then per landmark
  for (int i = 0; i < c.num_agents; ++i)
    for (int d = 0; d < 2; ++d) s.agent_pos(i, d) = rng.uniform(-h, h);
  for (int l = 0; l < s.landmark_pos.rows(); ++l)
    for (int d = 0; d < 2; ++d) s.landmark_pos(l, d) = rng.uniform(-h, h);
  s.t = 0;
  s.outcome = SpreadOutcome::kRunning;
}

void check_state(const MpeSpreadConfig& c, const MpeSpreadState& s) {
  auto check = [](bool ok, const char* what, const std::string& got, const std::string& expected) {
    if (!ok)
      throw std::invalid_argument(std::string("invalid state.") + what + " = " + got + ": expected " +
                                  expected);
  };
  auto rows = [](const Eigen::ArrayX2d& a) { return std::to_string(a.rows()) + " rows"; };
  const int n = c.num_agents, n_landmarks = c.resolved_num_landmarks();
  check(s.agent_pos.rows() == n, "agent_pos", rows(s.agent_pos), std::to_string(n) + " (env.num_agents)");
  check(s.agent_vel.rows() == n, "agent_vel", rows(s.agent_vel), std::to_string(n) + " (env.num_agents)");
  check(s.landmark_pos.rows() == n_landmarks, "landmark_pos", rows(s.landmark_pos),
        std::to_string(n_landmarks) + " (env.num_landmarks)");
  check(s.agent_pos.allFinite(), "agent_pos", "a non-finite value", "finite numbers");
  check(s.agent_vel.allFinite(), "agent_vel", "a non-finite value", "finite numbers");
  check(s.landmark_pos.allFinite(), "landmark_pos", "a non-finite value", "finite numbers");
  check(s.t >= 0 && s.t <= c.max_cycles, "t", std::to_string(s.t),
        "in [0, " + std::to_string(c.max_cycles) + "] (env.max_cycles)");
  const auto o = static_cast<int>(s.outcome);
  check(o <= static_cast<int>(SpreadOutcome::kUncovered), "outcome", std::to_string(o),
        "running, covered or uncovered");
  check(s.outcome != SpreadOutcome::kRunning || s.t < c.max_cycles, "outcome", "running",
        "covered or uncovered at t = env.max_cycles");
}

double spread_global_reward(const MpeSpreadState& s) {
  // rew = 0; for lm: rew -= min(dist(a, lm) for a in agents)
  double rew = 0.0;
  for (int l = 0; l < s.landmark_pos.rows(); ++l) {
    double nearest_d = std::numeric_limits<double>::infinity();
    for (int i = 0; i < s.agent_pos.rows(); ++i)
      nearest_d = std::min(nearest_d, distance(s.agent_pos(i, 0), s.agent_pos(i, 1),
                                               s.landmark_pos(l, 0), s.landmark_pos(l, 1)));
    rew -= nearest_d;
  }
  return rew;
}

int spread_collisions(const MpeSpreadConfig& c, const MpeSpreadState& s, int i) {
  // is_collision(a, agent) and a != agent: dist < size_a + size_b
  const double dist_min = c.agent_size + c.agent_size;
  int count = 0;
  for (int j = 0; j < c.num_agents; ++j)
    if (j != i &&
        distance(s.agent_pos(j, 0), s.agent_pos(j, 1), s.agent_pos(i, 0), s.agent_pos(i, 1)) < dist_min)
      ++count;
  return count;
}

bool spread_all_covered(const MpeSpreadConfig& c, const MpeSpreadState& s) {
  for (int l = 0; l < s.landmark_pos.rows(); ++l) {
    bool covered = false;
    for (int i = 0; i < s.agent_pos.rows() && !covered; ++i)
      covered = distance(s.agent_pos(i, 0), s.agent_pos(i, 1), s.landmark_pos(l, 0),
                         s.landmark_pos(l, 1)) < c.coverage_threshold;
    if (!covered) return false;
  }
  return true;
}

// --- observation ----------------------------------------------------------------------------

void observe(const MpeSpreadConfig& c, const MpeSpreadState& s, AgentArray& obs, std::vector<int>* ids) {
  const int n = c.num_agents, k = c.others_as_set ? c.num_agent_neighbors : 0;
  if (obs.rows() != n || obs.cols() != c.observation_dim()) obs.resize(n, c.observation_dim());
  if (ids) ids->assign(static_cast<std::size_t>(n) * k, -1);
  std::vector<std::pair<double, int>> order;
  for (int i = 0; i < n; ++i)
    observe_agent(c, s, i, &obs(i, 0), ids && k > 0 ? ids->data() + static_cast<std::size_t>(i) * k : nullptr,
                  order);
}

BoxSpec mpe_spread_observation_spec(const MpeSpreadConfig& c) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  BoxSpec spec;
  const int dim = c.observation_dim();
  spec.low.assign(dim, -inf);
  spec.high.assign(dim, inf);
  const int landmarks = 4, others = landmarks + 2 * c.observed_landmarks();
  const int comm = others + c.other_record_size() * c.observed_agents();
  spec.slices = {{"self_vel", 0, 2},
                 {"self_pos", 2, 2},
                 {"landmarks", landmarks, others - landmarks},
                 {"others", others, comm - others, c.others_as_set ? c.num_agent_neighbors : 0},
                 {"comm", comm, dim - comm}};
  if (c.others_as_set)
    for (int r = 0; r < c.num_agent_neighbors; ++r) {
      const int flag = others + 3 * r + 2;
      spec.low[flag] = 0.0;
      spec.high[flag] = 1.0;
    }
  return spec;
}

BoxSpec mpe_spread_action_spec() {
  BoxSpec spec;
  spec.low.assign(MpeSpreadConfig::kActionDim, -1.0);
  spec.high.assign(MpeSpreadConfig::kActionDim, 1.0);
  spec.periodic.assign(MpeSpreadConfig::kActionDim, false);
  spec.slices = {{"no_action", 0, 1}, {"move_left", 1, 1}, {"move_right", 2, 1},
                 {"move_down", 3, 1}, {"move_up", 4, 1}};
  return spec;
}

// --- step -----------------------------------------------------------------------------------

void step_state(const MpeSpreadConfig& c, MpeSpreadState& s, const AgentArray& actions,
                StepResult& out, std::vector<int>* ids) {
  if (s.outcome != SpreadOutcome::kRunning)
    throw std::logic_error(std::string("step() after the episode ended (outcome ") +
                           spread_outcome_name(s.outcome) + "): call reset() first");
  check_actions(c, actions);
  size_result(c, out);
  const int n = c.num_agents;

  // apply_action_force: p_force[i] = agent.action.u (+ no noise: u_noise is None)
  Eigen::ArrayX2d force(n, 2);
  for (int i = 0; i < n; ++i) action_force(c, &actions(i, 0), force(i, 0), force(i, 1));

  // apply_environment_force: every pair a < b of colliding entities (the agents; landmarks do not
  // collide) pushes both apart with the softplus penetration; p_force[a] = f_a + p_force[a]
  const double dist_min = c.agent_size + c.agent_size, k = c.contact_margin;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b) {
      const double dx = s.agent_pos(a, 0) - s.agent_pos(b, 0), dy = s.agent_pos(a, 1) - s.agent_pos(b, 1);
      const double dist = std::sqrt(dx * dx + dy * dy);
      // coincident centres have no direction to push along (MPE2 would divide by zero)
      if (dist == 0.0) continue;
      // penetration = logaddexp(0, -(dist - dist_min) / k) * k
      const double penetration = softplus(-(dist - dist_min) / k) * k;
      // force = contact_force * delta_pos / dist * penetration
      const double fx = c.contact_force * dx / dist * penetration;
      const double fy = c.contact_force * dy / dist * penetration;
      force(a, 0) = fx + force(a, 0);
      force(a, 1) = fy + force(a, 1);
      force(b, 0) = -fx + force(b, 0);
      force(b, 1) = -fy + force(b, 1);
    }

  // integrate_state: position with the old velocity, then damping, then the force
  for (int i = 0; i < n; ++i) {
    for (int d = 0; d < 2; ++d) {
      s.agent_pos(i, d) += s.agent_vel(i, d) * c.dt;
      s.agent_vel(i, d) = s.agent_vel(i, d) * (1.0 - c.damping);
      s.agent_vel(i, d) += (force(i, d) / c.agent_mass) * c.dt;
    }
    if (c.max_speed > 0.0) {
      const double vx = s.agent_vel(i, 0), vy = s.agent_vel(i, 1);
      const double speed = std::sqrt(vx * vx + vy * vy);
      if (speed > c.max_speed) {
        s.agent_vel(i, 0) = vx / speed * c.max_speed;
        s.agent_vel(i, 1) = vy / speed * c.max_speed;
      }
    }
  }
  s.t += 1;

  // _execute_world_step's rewards: the global reward once, then per agent
  // global_reward * (1 - local_ratio) + agent_reward * local_ratio
  const double global = spread_global_reward(s);
  const double global_weight = 1.0 - c.local_ratio;
  for (int i = 0; i < n; ++i) {
    const int collisions = spread_collisions(c, s, i);
    const double local = c.collision_penalty ? 0.0 - collisions : 0.0;
    out.rewards[i] = global * global_weight + local * c.local_ratio;
    out.reward_terms(i, kSpreadGlobal) = global;
    out.reward_terms(i, kSpreadLocal) = local;
    out.info(i, kSpreadCollisions) = 0.5 * collisions;
    // benchmark_data's min_dists sums the same distances in the same order from 0: -global exactly
    out.info(i, kSpreadMinDistanceSum) = -global;
  }

  // SimpleEnv.step: truncated at max_cycles, else terminated when is_terminal
  const bool covered = spread_all_covered(c, s);
  if (s.t >= c.max_cycles)
    s.outcome = covered ? SpreadOutcome::kCovered : SpreadOutcome::kUncovered;
  else if (c.terminate_on_success && covered)
    s.outcome = SpreadOutcome::kCovered;
  out.outcome = static_cast<int>(s.outcome);
  out.truncated = s.t >= c.max_cycles;
  out.terminated = !out.truncated && s.outcome != SpreadOutcome::kRunning;
  out.t = s.t;
  observe(c, s, out.observations, ids);
}

// --- the env --------------------------------------------------------------------------------

namespace {

MpeSpreadConfig validated(const MpeSpreadConfig& c) {
  c.validate();
  return c.resolved();
}

}  // namespace

MpeSpreadEnv::MpeSpreadEnv(const MpeSpreadConfig& config)
    : config_(validated(config)),
      observation_spec_(mpe_spread_observation_spec(config_)),
      action_spec_(mpe_spread_action_spec()) {
  size_result(config_, result_);
  result_.observations.setZero();
  result_.rewards.setZero();
  result_.reward_terms.setZero();
  result_.info.setZero();
}

const AgentArray& MpeSpreadEnv::reset(std::uint64_t seed) {
  reset_state(config_, seed, state_);
  start_from_state();
  return result_.observations;
}

const AgentArray& MpeSpreadEnv::set_state(const MpeSpreadState& state) {
  check_state(config_, state);
  state_ = state;
  start_from_state();
  return result_.observations;
}

void MpeSpreadEnv::start_from_state() {
  observe(config_, state_, result_.observations, &neighbour_ids_);
  result_.rewards.setZero();
  result_.reward_terms.setZero();
  result_.info.setZero();
  result_.outcome = static_cast<int>(state_.outcome);
  result_.truncated = state_.outcome != SpreadOutcome::kRunning && state_.t >= config_.max_cycles;
  result_.terminated = state_.outcome != SpreadOutcome::kRunning && !result_.truncated;
  result_.t = state_.t;
  has_episode_ = true;
}

const StepResult& MpeSpreadEnv::step(const AgentArray& actions) {
  if (!has_episode_) throw std::logic_error("step() before reset()");
  step_state(config_, state_, actions, result_, &neighbour_ids_);
  return result_;
}

std::unique_ptr<MultiAgentEnv> MpeSpreadEnv::clone() const {
  return std::make_unique<MpeSpreadEnv>(*this);
}

}  // namespace spa
