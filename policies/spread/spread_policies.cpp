#include "spa/spread/spread_policies.hpp"

#include "spa/core/config_fields.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "spa/mpe_spread/mpe_spread_env.hpp"

namespace spa {

// every field once: its key, unit, help and own check (core/config_fields.hpp)
template <>
struct FieldList<SpreadControllerConfig> {
  template <class C, class Visit>
  static void visit(C& c, Visit&& visit) {
    visit(Field{"pole", "", "closed-loop pole of both axes: smaller is faster",
                {[](double x) { return std::isfinite(x) && x >= 0.0 && x < 1.0; },
                 "a number in [0, 1) (0: deadbeat; towards 1: slower)"}},
          c.pole);
  }
};

void SpreadControllerConfig::validate() const { check_fields(*this, "spread"); }

std::vector<FieldRow> SpreadControllerConfig::fields() const { return field_rows(*this, "spread"); }

void to_json(Json& j, const SpreadControllerConfig& c) { write_fields(c, j); }

void from_json(const Json& j, SpreadControllerConfig& c) { read_fields(j, c, "spread"); }

void spread_force_to_action(double fx, double fy, double sensitivity, double* action) {
  // a component w = f / sensitivity in [-1, 1] is asked as u_plus = w, u_minus = -w: then
  // a_plus - a_minus = (w + 1) / 2 - (1 - w) / 2 = w
  double wx = 0.0, wy = 0.0;
  if (sensitivity > 0.0) {
    wx = std::clamp(fx / sensitivity, -1.0, 1.0);
    wy = std::clamp(fy / sensitivity, -1.0, 1.0);
  }
  action[0] = 0.0;  // no_action
  action[1] = -wx;  // move_left
  action[2] = wx;   // move_right
  action[3] = -wy;  // move_down
  action[4] = wy;   // move_up
}

std::vector<int> min_cost_assignment(const std::vector<double>& cost, int rows, int cols) {
  std::vector<int> row_to_col(static_cast<std::size_t>(std::max(rows, 0)), -1);
  if (rows <= 0 || cols <= 0) return row_to_col;
  // the method assigns every row of an n x m problem with n <= m: transpose when rows > cols
  const bool transposed = rows > cols;
  const int n = transposed ? cols : rows, m = transposed ? rows : cols;
  auto a = [&](int i, int j) {  // 1-based entry of the n x m problem
    return transposed ? cost[static_cast<std::size_t>(j - 1) * cols + (i - 1)]
                      : cost[static_cast<std::size_t>(i - 1) * cols + (j - 1)];
  };
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // potentials u (rows), v (columns); p[j]: the row matched to column j (0: none); way: the path
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0), minv(m + 1);
  std::vector<int> p(m + 1, 0), way(m + 1, 0);
  std::vector<char> used(m + 1);
  for (int i = 1; i <= n; ++i) {
    // grow an alternating tree from row i until it reaches a free column, then flip the path
    p[0] = i;
    int j0 = 0;
    std::fill(minv.begin(), minv.end(), kInf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = kInf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double reduced = a(i0, j) - u[i0] - v[j];
        if (reduced < minv[j]) {
          minv[j] = reduced;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  for (int j = 1; j <= m; ++j) {
    if (p[j] == 0) continue;
    if (transposed)
      row_to_col[static_cast<std::size_t>(j - 1)] = p[j] - 1;
    else
      row_to_col[static_cast<std::size_t>(p[j] - 1)] = j - 1;
  }
  return row_to_col;
}

// --- the shared controller ------------------------------------------------------------------

SpreadPolicyBase::SpreadPolicyBase(const MpeSpreadConfig& env, const SpreadControllerConfig& controller)
    : env_(env.resolved()), controller_(controller) {
  env_.validate();
  controller_.validate();
  const BoxSpec spec = mpe_spread_observation_spec(env_);
  vel_ = spec.slice("self_vel").offset;
  landmarks_ = spec.slice("landmarks").offset;
  others_ = spec.slice("others").offset;
  // records past the real landmarks or agents are the partial observation's zero padding
  num_landmarks_ = std::min(env_.observed_landmarks(), env_.resolved_num_landmarks());
  num_others_ = std::min(env_.observed_agents(), env_.num_agents - 1);
  other_size_ = env_.other_record_size();
  // both closed-loop poles at `pole` (SpreadControllerConfig)
  const double p = controller_.pole;
  kp_ = (1.0 - p) * (1.0 - p) / (env_.dt * env_.dt);
  kd_ = (2.0 - env_.damping - 2.0 * p) / env_.dt;
}

void SpreadPolicyBase::act(const AgentArray& observations, AgentArray& actions) {
  actions.resize(observations.rows(), MpeSpreadConfig::kActionDim);
  for (Eigen::Index i = 0; i < observations.rows(); ++i) act_one(&observations(i, 0), &actions(i, 0));
}

void SpreadPolicyBase::act_one(const double* obs, double* action) const {
  // e: the target's offset (zero to brake where it is); v: own velocity
  const int target = target_record(obs);
  const double ex = target >= 0 ? obs[landmarks_ + 2 * target] : 0.0;
  const double ey = target >= 0 ? obs[landmarks_ + 2 * target + 1] : 0.0;
  const double vx = obs[vel_], vy = obs[vel_ + 1];
  double fx = env_.agent_mass * (kp_ * ex - kd_ * vx);
  double fy = env_.agent_mass * (kp_ * ey - kd_ * vy);
  // saturated: scaled back onto the box, the direction kept
  const double peak = std::max(std::abs(fx), std::abs(fy));
  if (peak > env_.sensitivity && peak > 0.0) {
    fx *= env_.sensitivity / peak;
    fy *= env_.sensitivity / peak;
  }
  spread_force_to_action(fx, fy, env_.sensitivity, action);
}

// --- the two priors -------------------------------------------------------------------------

NearestLandmarkPolicy::NearestLandmarkPolicy(const MpeSpreadConfig& env,
                                             const SpreadControllerConfig& controller)
    : SpreadPolicyBase(env, controller) {}

std::unique_ptr<Policy> NearestLandmarkPolicy::clone() const {
  return std::make_unique<NearestLandmarkPolicy>(*this);
}

int NearestLandmarkPolicy::target_record(const double* obs) const {
  int best = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < num_landmarks_; ++k) {
    const double x = obs[landmarks_ + 2 * k], y = obs[landmarks_ + 2 * k + 1];
    const double d2 = x * x + y * y;
    if (d2 < best_d2) {
      best_d2 = d2;
      best = k;
    }
  }
  return best;
}

AssignmentPolicy::AssignmentPolicy(const MpeSpreadConfig& env, const SpreadControllerConfig& controller)
    : SpreadPolicyBase(env, controller) {}

std::unique_ptr<Policy> AssignmentPolicy::clone() const { return std::make_unique<AssignmentPolicy>(*this); }

int AssignmentPolicy::target_record(const double* obs) const {
  // agents in this agent's frame: itself (row 0) at the origin, then the observed others
  const int agents = 1 + num_others_;
  std::vector<double> cost(static_cast<std::size_t>(agents) * num_landmarks_);
  for (int r = 0; r < agents; ++r) {
    const double ax = r == 0 ? 0.0 : obs[others_ + other_size_ * (r - 1)];
    const double ay = r == 0 ? 0.0 : obs[others_ + other_size_ * (r - 1) + 1];
    for (int k = 0; k < num_landmarks_; ++k)
      cost[static_cast<std::size_t>(r) * num_landmarks_ + k] =
          std::hypot(obs[landmarks_ + 2 * k] - ax, obs[landmarks_ + 2 * k + 1] - ay);
  }
  return min_cost_assignment(cost, agents, num_landmarks_)[0];
}

}  // namespace spa
