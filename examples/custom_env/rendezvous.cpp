#include "rendezvous.hpp"

#include "spa/core/rng.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rendezvous {

using spa::AgentArray;
using spa::Json;
using spa::require;
using spa::require_positive;

void RendezvousConfig::validate() const {
  // the others' offsets make the observation 2n values: the bound keeps it in reach
  require(num_agents >= 2 && num_agents <= 256, "env.num_agents", num_agents, "an integer in [2, 256]");
  require(max_steps >= 1, "env.max_steps", max_steps, "an integer >= 1");
  require_positive(dt, "env.dt");
  require_positive(max_speed, "env.max_speed");
  require_positive(arena, "env.arena");
  require_positive(gather_radius, "env.gather_radius");
  spa::require_non_negative(gather_bonus, "env.gather_bonus");
  spa::require_non_negative(action_cost, "env.action_cost");
}

void to_json(Json& j, const RendezvousConfig& c) {
  j = Json{{"num_agents", c.num_agents}, {"max_steps", c.max_steps},         {"dt", c.dt},
           {"max_speed", c.max_speed},   {"arena", c.arena},                 {"gather_radius", c.gather_radius},
           {"gather_bonus", c.gather_bonus}, {"action_cost", c.action_cost}};
}

void from_json(const Json& j, RendezvousConfig& c) {
  spa::ConfigReader r(j, "env");
  r.field("num_agents", c.num_agents).field("max_steps", c.max_steps).field("dt", c.dt);
  r.field("max_speed", c.max_speed).field("arena", c.arena).field("gather_radius", c.gather_radius);
  r.field("gather_bonus", c.gather_bonus).field("action_cost", c.action_cost);
  r.finish();
}

void CentroidConfig::validate() const {
  require_positive(sense_radius, "centroid.sense_radius");
  require_positive(gain, "centroid.gain");
}

void to_json(Json& j, const CentroidConfig& c) { j = Json{{"sense_radius", c.sense_radius}, {"gain", c.gain}}; }

void from_json(const Json& j, CentroidConfig& c) {
  spa::ConfigReader r(j, "centroid");
  r.field("sense_radius", c.sense_radius).field("gain", c.gain);
  r.finish();
}

namespace {

enum Info : int { kSpread = 0 };

spa::EpisodeSpec make_spec() {
  using spa::MetricSpec;
  spa::EpisodeSpec s;
  s.outcomes = {"running", "gathered", "apart"};
  s.success_outcome = kGathered;
  s.reward_terms = {"distance", "action", "bonus"};
  s.info = {{"spread", spa::InfoSpec::Reduce::kMeanOverAgentSteps}};
  s.metrics = {{"gathered_rate", MetricSpec::Of::kOutcomeRate, kGathered, MetricSpec::Better::kHigher},
               {"return", MetricSpec::Of::kReturn, 0, MetricSpec::Better::kHigher},
               {"time_steps", MetricSpec::Of::kLength, 0, MetricSpec::Better::kNeither},
               {"spread", MetricSpec::Of::kInfo, kSpread, MetricSpec::Better::kLower}};
  s.validate();
  return s;
}

}  // namespace

const spa::EpisodeSpec& episode_spec() {
  static const spa::EpisodeSpec spec = make_spec();
  return spec;
}

RendezvousEnv::RendezvousEnv(RendezvousConfig config) : config_(config) {
  config_.validate();
  const int n = config_.num_agents;
  // the others' offsets over the arena's half size, in index order; no absolute position, so
  // that moving together changes nothing an agent sees (and there are no walls to meet at)
  obs_spec_.low.assign(2 * (n - 1), -4.0);
  obs_spec_.high.assign(2 * (n - 1), 4.0);
  obs_spec_.slices = {{"others", 0, 2 * (n - 1), 0}};
  act_spec_.low.assign(2, -1.0);
  act_spec_.high.assign(2, 1.0);
  act_spec_.slices = {{"velocity", 0, 2, 0}};
  const auto& spec = rendezvous::episode_spec();
  result_.rewards.setZero(n);
  result_.reward_terms.setZero(n, static_cast<Eigen::Index>(spec.reward_terms.size()));
  result_.info.setZero(n, static_cast<Eigen::Index>(spec.info.size()));
}

void RendezvousEnv::observe(AgentArray& obs) const {
  const int n = config_.num_agents;
  const double s = 1.0 / config_.arena;
  obs.resize(n, 2 * (n - 1));
  for (int i = 0; i < n; ++i) {
    int col = 0;
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      obs(i, col++) = (state_.x[j] - state_.x[i]) * s;
      obs(i, col++) = (state_.y[j] - state_.y[i]) * s;
    }
  }
}

const AgentArray& RendezvousEnv::reset(std::uint64_t seed) {
  spa::Rng rng(seed);
  const int n = config_.num_agents;
  state_ = State{};
  state_.x.resize(n);
  state_.y.resize(n);
  for (int i = 0; i < n; ++i) {
    state_.x[i] = rng.uniform(-config_.arena, config_.arena);
    state_.y[i] = rng.uniform(-config_.arena, config_.arena);
  }
  observe(reset_obs_);
  return reset_obs_;
}

const spa::StepResult& RendezvousEnv::step(const AgentArray& actions) {
  const int n = config_.num_agents;
  if (state_.done || state_.x.empty()) throw std::logic_error("RendezvousEnv::step: the episode is over (reset first)");
  if (actions.rows() != n || actions.cols() != 2)
    throw std::invalid_argument("RendezvousEnv::step: actions have shape [" + std::to_string(actions.rows()) + ", " +
                                std::to_string(actions.cols()) + "], expected [" + std::to_string(n) + ", 2]");
  if (!actions.allFinite()) throw std::invalid_argument("RendezvousEnv::step: a non-finite action");

  const double a = config_.arena, v = config_.max_speed * config_.dt;
  for (int i = 0; i < n; ++i) {
    const double ux = std::clamp(actions(i, 0), -1.0, 1.0), uy = std::clamp(actions(i, 1), -1.0, 1.0);
    state_.x[i] += v * ux;
    state_.y[i] += v * uy;
    result_.reward_terms(i, 1) = ux * ux + uy * uy;
  }
  double cx = 0.0, cy = 0.0;
  for (int i = 0; i < n; ++i) cx += state_.x[i], cy += state_.y[i];
  cx /= n, cy /= n;
  bool gathered = true;
  for (int i = 0; i < n; ++i) {
    const double d = std::hypot(state_.x[i] - cx, state_.y[i] - cy);
    gathered = gathered && d <= config_.gather_radius;
    result_.reward_terms(i, 0) = d / a;
    result_.info(i, kSpread) = d;
  }
  state_.t += 1;
  for (int i = 0; i < n; ++i) {
    result_.reward_terms(i, 2) = gathered ? 1.0 : 0.0;
    result_.rewards[i] = -result_.reward_terms(i, 0) - config_.action_cost * result_.reward_terms(i, 1) +
                         config_.gather_bonus * result_.reward_terms(i, 2);
  }
  result_.terminated = gathered;
  result_.truncated = !gathered && state_.t >= config_.max_steps;
  result_.outcome = gathered ? kGathered : result_.truncated ? kApart : kRunning;
  result_.t = state_.t;
  state_.done = result_.terminated || result_.truncated;
  observe(result_.observations);
  return result_;
}

CentroidPolicy::CentroidPolicy(const RendezvousConfig& env, CentroidConfig config)
    : arena_(env.arena), config_(config) {
  config_.validate();
}

void CentroidPolicy::act(const AgentArray& obs, AgentArray& actions) {
  const Eigen::Index n = obs.rows(), others = obs.cols() / 2;
  actions.resize(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    // offsets in world units; the agent itself is the offset (0, 0)
    double sx = 0.0, sy = 0.0;
    int members = 1;
    for (Eigen::Index j = 0; j < others; ++j) {
      const double dx = obs(i, 2 * j) * arena_, dy = obs(i, 2 * j + 1) * arena_;
      if (std::hypot(dx, dy) > config_.sense_radius) continue;
      sx += dx, sy += dy, ++members;
    }
    actions(i, 0) = std::clamp(config_.gain * sx / members, -1.0, 1.0);
    actions(i, 1) = std::clamp(config_.gain * sy / members, -1.0, 1.0);
  }
}

}  // namespace rendezvous
