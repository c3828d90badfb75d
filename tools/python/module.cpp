// spa_marl._core: the C++ side of the Python package. The package's Python files (spa_marl/*.py)
// give the ecosystem's API (PettingZoo's Parallel API, Gymnasium-style spaces); this file only
// moves data between NumPy and the library, building the per-step dicts here because doing it
// in Python would cost more than the step itself.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/evaluator.hpp"
#include "experiment/experiment.hpp"
#include "flocking/episode_raster.hpp"
#include "flocking/flocking_env.hpp"
#include "flocking/flocking_vec_env.hpp"
#ifdef SPA_HAVE_LEARN
#include "learn/trained_policy.hpp"
#endif

namespace py = pybind11;
using spa::AgentArray;
using spa::Json;
using spa::ExperimentConfig;

namespace {

using DoubleArray = py::array_t<double, py::array::c_style>;

std::string shape_string(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) s += (k ? ", " : "") + std::to_string(a.shape(k));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

/// A floating array of the given trailing shape (-1: any) as C-contiguous doubles. Refuses
/// integer, boolean and object dtypes: an integer action is almost always a mistake.
DoubleArray floating_array(const py::handle& value, const std::string& what,
                           const std::vector<py::ssize_t>& shape, bool leading_dims = false) {
  py::array a = py::array::ensure(value);
  if (!a) throw py::value_error(what + ": expected a NumPy array or a sequence of numbers");
  const char kind = a.dtype().kind();
  if (kind != 'f')
    throw py::value_error(what + " has dtype " + std::string(py::str(a.dtype())) +
                          ": expected a floating dtype (float32 or float64)");
  const auto need = static_cast<py::ssize_t>(shape.size());
  bool ok = leading_dims ? a.ndim() >= need : a.ndim() == need;
  for (py::ssize_t k = 0; ok && k < need; ++k) {
    const py::ssize_t want = shape[static_cast<std::size_t>(k)];
    if (want >= 0 && a.shape(a.ndim() - need + k) != want) ok = false;
  }
  if (!ok) {
    std::string expected = "(";
    if (leading_dims) expected += "..., ";
    for (py::ssize_t k = 0; k < need; ++k) {
      const auto w = shape[static_cast<std::size_t>(k)];
      expected += (k ? ", " : "") + (w >= 0 ? std::to_string(w) : std::string("any"));
    }
    expected += need == 1 && !leading_dims ? ",)" : ")";
    throw py::value_error(what + " has shape " + shape_string(a) + ": expected " + expected);
  }
  return DoubleArray::ensure(a);
}

void check_finite(const double* x, py::ssize_t count, const std::string& what) {
  for (py::ssize_t k = 0; k < count; ++k)
    if (!std::isfinite(x[k]))
      throw py::value_error(what + "[" + std::to_string(k) + "] = " + std::to_string(x[k]) +
                            ": expected a finite number");
}

// --- the global state, snapshots and frames of one env ---------------------------------------

/// The global state (what state() returns): positions [n, 2] then velocities [n, 2], px and
/// px/step, flattened into out[0 .. 4n).
void write_global_state(const spa::FlockingState& s, double* out) {
  const auto n = s.positions.rows();
  for (Eigen::Index i = 0; i < n; ++i)
    for (int k = 0; k < 2; ++k) {
      out[2 * i + k] = s.positions(i, k);
      out[2 * n + 2 * i + k] = s.velocities(i, k);
    }
}

/// Bounds of write_global_state's vector. Alive agents' discs lie in the map, and the move that
/// ends an episode is at most v_max dt long, so a centre lies within v_max dt of the map (the
/// agent radius is more than any rounding); speeds are clipped to v_max, as the observation's
/// velocity is to [-1, 1].
std::pair<std::vector<double>, std::vector<double>> global_state_bounds(const spa::FlockingModel& m) {
  const auto n = static_cast<std::size_t>(m.num_agents);
  const double reach = m.max_speed * m.dt, speed = m.max_speed;
  std::vector<double> low(4 * n), high(4 * n);
  for (std::size_t k = 0; k < 2 * n; ++k) {
    low[k] = -reach;
    high[k] = m.map + reach;
    low[2 * n + k] = -speed;
    high[2 * n + k] = speed;
  }
  return {low, high};
}

py::array_t<std::uint8_t> frame_array(const spa::RgbImage& image) {
  py::array_t<std::uint8_t> out({static_cast<py::ssize_t>(image.height),
                                 static_cast<py::ssize_t>(image.width), py::ssize_t{3}});
  std::memcpy(out.mutable_data(), image.pixels.data(), image.pixels.size());
  return out;
}

template <class Rows>
DoubleArray rows_array(const Rows& a) {
  DoubleArray out({static_cast<py::ssize_t>(a.rows()), static_cast<py::ssize_t>(a.cols())});
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index k = 0; k < a.cols(); ++k) out.mutable_at(i, k) = a(i, k);
  return out;
}

DoubleArray vector_array(const double* x, py::ssize_t size) {
  DoubleArray out(size);
  std::copy(x, x + size, out.mutable_data());
  return out;
}

/// A FlockingState as a dict of plain values and float64 arrays (what pickling an env stores).
py::dict state_dict(const spa::FlockingState& s) {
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

spa::FlockingState state_from_dict(const py::dict& d) {
  auto rows = [&](const char* key, Eigen::ArrayX2d& out) {
    const DoubleArray a = floating_array(d[key], std::string("state[") + key + "]", {-1, 2});
    out.resize(a.shape(0), 2);
    for (py::ssize_t i = 0; i < a.shape(0); ++i)
      for (int k = 0; k < 2; ++k) out(i, k) = a.at(i, k);
  };
  auto vector = [&](const char* key, auto& out, py::ssize_t size) {
    const DoubleArray a = floating_array(d[key], std::string("state[") + key + "]", {size});
    out.resize(a.shape(0));
    std::copy(a.data(), a.data() + a.shape(0), out.data());
  };
  spa::FlockingState s;
  s.seed = d["seed"].cast<std::uint64_t>();
  s.t = d["t"].cast<int>();
  const int outcome = d["outcome"].cast<int>();
  if (outcome < 0 || outcome >= static_cast<int>(spa::flocking_episode_spec().outcomes.size()))
    throw py::value_error("state['outcome'] = " + std::to_string(outcome) + ": not an outcome code");
  s.outcome = static_cast<spa::Outcome>(outcome);
  rows("positions", s.positions);
  rows("velocities", s.velocities);
  vector("target", s.target, 2);
  vector("spawn_centre", s.spawn_centre, 2);
  rows("disc_centres", s.disc_centres);
  vector("disc_radii", s.disc_radii, -1);
  rows("square_centres", s.square_centres);
  vector("square_half_sides", s.square_half_sides, -1);
  vector("prev_target_distance", s.prev_target_distance, -1);
  vector("prev_flock_distance", s.prev_flock_distance, -1);
  return s;
}

// --- config ---------------------------------------------------------------------------------

/// The experiment document, as spa-cli builds it: defaults (or a run's config), a preset, a
/// patch. Unknown keys are caught on the Python side first, so that they raise KeyError.
struct Config {
  ExperimentConfig c;

  static Config make(const std::string& patch_json, const std::string& preset,
                     const Config* base) {
    Config out;
    if (base) out.c = base->c;
    if (!preset.empty()) spa::apply_patch(spa::preset_patch(preset), out.c);
    spa::apply_patch(Json::parse(patch_json), out.c);
    spa::validate(out.c);
    return out;
  }
  std::string json() const { return spa::to_json(c).dump(); }
};

// --- one env, PettingZoo's Parallel API -----------------------------------------------------

class ParallelEnv {
 public:
  ParallelEnv(const Config& config, std::vector<std::string> names)
      : env_(config.c.env),
        actions_(AgentArray::Zero(config.c.env.num_agents, env_.action_spec().dim())) {
    if (static_cast<int>(names.size()) != env_.num_agents())
      throw py::value_error("ParallelEnv: " + std::to_string(names.size()) + " agent names for " +
                            std::to_string(env_.num_agents()) + " agents");
    for (auto& n : names) names_.push_back(py::str(n));
    for (const auto& n : env_.episode_spec().reward_terms) term_names_.push_back(py::str(n));
    for (const auto& o : env_.episode_spec().outcomes) outcome_names_.push_back(py::str(o));
    key_outcome_ = py::str("outcome");
    key_t_ = py::str("t");
    for (const auto& c : env_.episode_spec().info) info_keys_.push_back(py::str(c.name));
    key_terms_ = py::str("reward_terms");
    key_seed_ = py::str("seed");
  }

  int num_agents() const { return env_.num_agents(); }
  int obs_dim() const { return env_.observation_spec().dim(); }
  int max_episode_steps() const { return env_.max_episode_steps(); }
  bool running() const { return running_; }
  const spa::FlockingEnv& env() const { return env_; }

  /// (observations, infos), each keyed by agent name.
  py::tuple reset(std::uint64_t seed) {
    const AgentArray& obs = env_.reset(seed);
    running_ = true;
    started_ = true;
    py::dict observations, infos;
    for (int i = 0; i < num_agents(); ++i) {
      observations[names_[i]] = row(obs, i);
      py::dict info;
      info[key_outcome_] = outcome_names_[0];
      info[key_t_] = 0;
      info[key_seed_] = seed;
      infos[names_[i]] = info;
    }
    return py::make_tuple(observations, infos);
  }

  /// (observations, rewards, terminations, truncations, infos), each keyed by agent name.
  py::tuple step(const py::dict& actions) {
    if (!running_)
      throw std::runtime_error(
          "step() on a finished episode (or before reset()): call reset() first");
    const int n = num_agents();
    if (static_cast<int>(py::len(actions)) != n) {
      for (auto item : actions) {
        bool known = false;
        for (const auto& name : names_) known = known || name.equal(item.first);
        if (!known)
          throw py::key_error("actions has key " + std::string(py::repr(item.first)) +
                              ": expected only the agents " + agent_list());
      }
    }
    for (int i = 0; i < n; ++i) {
      PyObject* value = PyDict_GetItemWithError(actions.ptr(), names_[i].ptr());
      if (!value) {
        if (PyErr_Occurred()) throw py::error_already_set();
        throw py::key_error("actions has no entry for " + std::string(py::str(names_[i])) +
                            ": expected one for each of " + agent_list());
      }
      read_action(py::handle(value), i);
    }
    const spa::StepResult& r = env_.step(actions_);  // throws before moving on bad input
    running_ = !(r.terminated || r.truncated);

    py::dict observations, rewards, terminations, truncations, infos;
    const py::bool_ terminated(r.terminated), truncated(r.truncated);
    for (int i = 0; i < n; ++i) {
      const py::str& name = names_[i];
      observations[name] = row(r.observations, i);
      rewards[name] = py::float_(r.rewards[i]);
      terminations[name] = terminated;
      truncations[name] = truncated;
      py::dict terms;
      for (std::size_t k = 0; k < term_names_.size(); ++k)
        terms[term_names_[k]] = py::float_(r.reward_terms(i, static_cast<Eigen::Index>(k)));
      py::dict info;
      info[key_outcome_] = outcome_names_[static_cast<std::size_t>(r.outcome)];
      info[key_t_] = py::int_(r.t);
      for (std::size_t c = 0; c < info_keys_.size(); ++c)
        info[info_keys_[c]] = py::float_(r.info(i, static_cast<Eigen::Index>(c)));
      info[key_terms_] = terms;
      infos[name] = info;
    }
    return py::make_tuple(observations, rewards, terminations, truncations, infos);
  }

  /// The global state: positions [n, 2] then velocities [n, 2], px and px/step, flattened.
  DoubleArray state() const {
    if (!started_) throw std::runtime_error("state() before reset(): call reset() first");
    DoubleArray out(std::vector<py::ssize_t>{4 * num_agents()});
    write_global_state(env_.state(), out.mutable_data());
    return out;
  }

  /// The current state as an RGB frame [H, W, 3] (episode_raster.hpp).
  py::array_t<std::uint8_t> render_rgb() const {
    if (!started_) throw std::runtime_error("render() before reset(): call reset() first");
    return frame_array(spa::rasterize(env_.model(), env_.state()));
  }

  /// The episode in progress (None before the first reset), for pickling.
  py::object snapshot() const {
    if (!started_) return py::none();
    py::dict d = state_dict(env_.state());
    d["running"] = running_;
    return std::move(d);
  }
  /// Continues from a snapshot() of an env with the same config; None: as never reset.
  void restore(const py::object& snapshot) {
    if (snapshot.is_none()) {
      started_ = running_ = false;
      return;
    }
    const auto d = snapshot.cast<py::dict>();
    env_.set_state(state_from_dict(d));  // std::invalid_argument on shapes of another config
    running_ = d["running"].cast<bool>();
    started_ = true;
  }

 private:
  DoubleArray row(const AgentArray& a, int i) const {
    DoubleArray out(std::vector<py::ssize_t>{a.cols()});
    std::copy(a.data() + i * a.cols(), a.data() + (i + 1) * a.cols(), out.mutable_data());
    return out;
  }

  void read_action(const py::handle& value, int i) {
    const std::string what = "actions[" + std::string(py::repr(names_[i])) + "]";
    const int dim = static_cast<int>(actions_.cols());  // 2, or 3 under polar_vector
    // the common case, a float64 or float32 array of shape (dim,), read without a conversion
    if (py::isinstance<py::array>(value)) {
      auto a = py::reinterpret_borrow<py::array>(value);
      if (a.ndim() == 1 && a.shape(0) == dim && a.dtype().kind() == 'f' &&
          (a.itemsize() == 8 || a.itemsize() == 4)) {
        double x[3];
        for (int k = 0; k < dim; ++k)
          x[k] = a.itemsize() == 8 ? *static_cast<const double*>(a.data(k))
                                   : *static_cast<const float*>(a.data(k));
        set_action(i, x, what);
        return;
      }
    }
    const DoubleArray d = floating_array(value, what, {dim});
    set_action(i, d.data(), what);
  }

  void set_action(int i, const double* x, const std::string& what) {
    const int dim = static_cast<int>(actions_.cols());
    check_finite(x, dim, what);
    for (int k = 0; k < dim; ++k) actions_(i, k) = x[k];
  }

  std::string agent_list() const {
    std::string s;
    for (const auto& n : names_) s += (s.empty() ? "" : ", ") + std::string(n);
    return s;
  }

  spa::FlockingEnv env_;
  AgentArray actions_;
  bool running_ = false;
  bool started_ = false;  ///< reset() was called: there is a state to draw
  std::vector<py::str> names_, term_names_, outcome_names_;
  std::vector<py::str> info_keys_;  ///< the env's info columns ("flock_distance", "force")
  py::str key_outcome_, key_t_, key_terms_, key_seed_;
};

// --- B envs ---------------------------------------------------------------------------------

class VecEnv {
 public:
  VecEnv(const Config& config, int num_envs, int threads, bool float32)
      : vec_(config.c.env, num_envs, threads), float32_(float32) {}

  /// Held by every call that reads or moves the envs: the GIL is released while they run, and
  /// a second thread must not step the same envs meanwhile.
  class Guard {
   public:
    Guard(std::mutex& mutex, const char* call) : lock_(mutex, std::try_to_lock) {
      if (!lock_.owns_lock())
        throw std::runtime_error(std::string("FlockingVecEnv.") + call +
                                 "() while another thread is in a call of the same FlockingVecEnv: "
                                 "use one FlockingVecEnv per thread, or a lock of your own");
    }

   private:
    std::unique_lock<std::mutex> lock_;
  };

  int num_envs() const { return vec_.num_envs(); }
  int num_agents() const { return vec_.num_agents(); }
  int obs_dim() const { return vec_.obs_dim(); }
  int threads() const { return vec_.threads(); }
  std::uint64_t next_seed() const { return vec_.next_seed(); }
  const spa::FlockingEnv& env() const { return vec_.env(0); }

  py::array reset(std::uint64_t seed) {
    const Guard guard(mutex_, "reset");
    py::array obs = float32_ ? reset_as<float>(seed) : reset_as<double>(seed);
    has_reset_ = true;
    return obs;
  }

  /// (observations, rewards, terminated, truncated, infos): arrays [B, n, d], [B, n], [B], [B],
  /// and a dict of arrays (final_obs, _final_obs, final_info, _final_info, outcome, length,
  /// seed, reward_terms, force, flock_distance).
  py::tuple step(const py::handle& actions) {
    const std::string what = "actions";
    const DoubleArray a = floating_array(actions, what,
                                         {num_envs(), num_agents(), env().action_spec().dim()});
    const Guard guard(mutex_, "step");
    return float32_ ? step_as<float>(a) : step_as<double>(a);
  }

  /// Every env's global state [B, 4n] (ParallelEnv::state() of each).
  DoubleArray states() {
    const Guard guard(mutex_, "state");
    check_reset("state");
    const py::ssize_t b = num_envs(), n = num_agents();
    DoubleArray out({b, 4 * n});
    for (py::ssize_t i = 0; i < b; ++i)
      write_global_state(vec_.env(static_cast<int>(i)).state(), out.mutable_data() + i * 4 * n);
    return out;
  }

  /// Every env's current state as an RGB frame [H, W, 3].
  py::list render_rgb() {
    const Guard guard(mutex_, "render");
    check_reset("render");
    std::vector<spa::RgbImage> images(static_cast<std::size_t>(num_envs()));
    {
      py::gil_scoped_release release;
      for (int i = 0; i < num_envs(); ++i)
        images[static_cast<std::size_t>(i)] = spa::rasterize(vec_.env(i).model(), vec_.env(i).state());
    }
    py::list frames;
    for (const auto& image : images) frames.append(frame_array(image));
    return frames;
  }

 private:
  template <class T>
  py::array reset_as(std::uint64_t seed) {
    py::array_t<T> obs(std::vector<py::ssize_t>{num_envs(), num_agents(), obs_dim()});
    spa::VecOutputs<T> out;
    out.obs = obs.mutable_data();
    {
      py::gil_scoped_release release;
      vec_.reset(seed, out);
    }
    return std::move(obs);
  }

  template <class T>
  py::tuple step_as(const DoubleArray& actions) {
    const py::ssize_t b = num_envs(), n = num_agents(), d = obs_dim();
    py::array_t<T> obs({b, n, d}), final_obs({b, n, d}), rewards({b, n}), force({b, n}),
        flock({b, n}), terms({b, n, static_cast<py::ssize_t>(spa::kNumRewardTerms)});
    py::array_t<bool> terminated(b), truncated(b);
    py::array_t<std::int8_t> outcome(b);
    py::array_t<std::int32_t> length(b);
    py::array_t<std::uint64_t> seed(b);
    spa::VecOutputs<T> out;
    out.obs = obs.mutable_data();
    out.final_obs = final_obs.mutable_data();
    out.rewards = rewards.mutable_data();
    out.force = force.mutable_data();
    out.flock_distance = flock.mutable_data();
    out.reward_terms = terms.mutable_data();
    out.terminated = terminated.mutable_data();
    out.truncated = truncated.mutable_data();
    out.outcome = outcome.mutable_data();
    out.length = length.mutable_data();
    out.seed = seed.mutable_data();
    {
      py::gil_scoped_release release;
      vec_.step(actions.data(), out);
    }
    // Gymnasium 1.x's same-step autoreset keys: the ended episodes' last observations and
    // their outcome, length and seed, each with a mask of the envs that ended
    py::array_t<bool> ended(b);
    for (py::ssize_t i = 0; i < b; ++i)
      ended.mutable_data()[i] = terminated.data()[i] || truncated.data()[i];
    py::dict final_info;
    for (const auto& [key, value] : {std::pair<const char*, py::array>{"outcome", outcome},
                                     {"length", length}, {"seed", seed}}) {
      final_info[key] = value;
      final_info[py::str(std::string("_") + key)] = ended;
    }
    py::dict infos;
    infos["final_obs"] = final_obs;
    infos["_final_obs"] = ended;
    infos["final_info"] = final_info;
    infos["_final_info"] = ended;
    infos["outcome"] = outcome;
    infos["length"] = length;
    infos["seed"] = seed;
    infos["reward_terms"] = terms;
    infos["force"] = force;
    infos["flock_distance"] = flock;
    return py::make_tuple(obs, rewards, terminated, truncated, infos);
  }

  void check_reset(const char* call) const {
    if (!has_reset_)
      throw std::runtime_error(std::string(call) + "() before reset(): call reset() first");
  }

  spa::FlockingVecEnv vec_;
  bool float32_;
  bool has_reset_ = false;
  std::mutex mutex_;
};

// --- policies -------------------------------------------------------------------------------

/// Any spa::Policy, acting on [..., n, obs_dim] arrays.
class PolicyHandle {
 public:
  PolicyHandle(std::unique_ptr<spa::Policy> policy, int num_agents, int obs_dim, int act_dim)
      : policy_(std::move(policy)), num_agents_(num_agents), obs_dim_(obs_dim), act_dim_(act_dim) {}

  std::string name() const { return policy_->name(); }
  int num_agents() const { return num_agents_; }
  int obs_dim() const { return obs_dim_; }
  const spa::Policy& policy() const { return *policy_; }

  DoubleArray act(const py::handle& observations) {
    const DoubleArray obs = floating_array(observations, "observations", {num_agents_, obs_dim_},
                                           /*leading_dims=*/true);
    check_finite(obs.data(), obs.size(), "observations");
    std::vector<py::ssize_t> shape(obs.shape(), obs.shape() + obs.ndim());
    shape.back() = act_dim_;
    DoubleArray actions(shape);
    const py::ssize_t block = static_cast<py::ssize_t>(num_agents_) * obs_dim_;
    const py::ssize_t count = obs.size() / block;
    {
      py::gil_scoped_release release;
      AgentArray in(num_agents_, obs_dim_), out;
      for (py::ssize_t b = 0; b < count; ++b) {
        std::copy(obs.data() + b * block, obs.data() + (b + 1) * block, in.data());
        policy_->act(in, out);
        std::copy(out.data(), out.data() + out.size(), actions.mutable_data() + b * num_agents_ * act_dim_);
      }
    }
    return actions;
  }

#ifdef SPA_HAVE_LEARN
  /// The actors' shapes and flat parameters (trained policies only).
  py::dict weights() const {
    const auto* actor = dynamic_cast<const spa::ActorPolicy*>(policy_.get());
    if (!actor) throw py::type_error("policy '" + name() + "' has no network weights");
    const auto& w = actor->weights();
    py::dict d;
    d["num_agents"] = w.num_agents;
    d["obs_dim"] = w.obs_dim;
    d["act_dim"] = w.act_dim;
    d["hidden"] = w.hidden;
    py::array_t<float> params(static_cast<py::ssize_t>(w.params.size()));
    std::copy(w.params.begin(), w.params.end(), params.mutable_data());
    d["params"] = params;
    return d;
  }
#endif

 private:
  std::unique_ptr<spa::Policy> policy_;
  int num_agents_, obs_dim_, act_dim_;
};

PolicyHandle builtin_policy(const std::string& name, const Config& config) {
  const auto& c = config.c;
  return PolicyHandle(spa::make_policy(name, c), c.env.num_agents, c.env.observation_dim(),
                      c.env.action_dim());
}

/// A Python callable behind spa::Policy, for evaluate(): obs [n, d] -> actions [n, act_dim].
class CallablePolicy final : public spa::Policy {
 public:
  CallablePolicy(py::object fn, int num_agents, int act_dim)
      : fn_(std::move(fn)), num_agents_(num_agents), act_dim_(act_dim) {}
  ~CallablePolicy() override {
    py::gil_scoped_acquire gil;
    fn_ = py::object();
  }
  std::string name() const override { return "python"; }
  void act(const AgentArray& observations, AgentArray& actions) override {
    py::gil_scoped_acquire gil;
    DoubleArray obs({observations.rows(), observations.cols()});
    std::copy(observations.data(), observations.data() + observations.size(), obs.mutable_data());
    const DoubleArray a = floating_array(fn_(obs), "the policy's actions", {num_agents_, act_dim_});
    actions.resize(num_agents_, act_dim_);
    std::copy(a.data(), a.data() + a.size(), actions.data());
  }
  std::unique_ptr<spa::Policy> clone() const override {
    py::gil_scoped_acquire gil;
    return std::make_unique<CallablePolicy>(fn_, num_agents_, act_dim_);
  }

 private:
  py::object fn_;
  int num_agents_, act_dim_;
};

/// (metrics JSON as spa-cli's metrics.json holds it, per-episode arrays).
py::tuple evaluate(const py::object& policy, const Config& config) {
  const spa::FlockingEnv env(config.c.env);
  spa::EvalConfig eval = config.c.eval;
  spa::EvalResult result;
  if (py::isinstance<PolicyHandle>(policy)) {
    const auto& handle = policy.cast<const PolicyHandle&>();
    py::gil_scoped_release release;
    result = spa::evaluate(env, handle.policy(), eval);
  } else {
    eval.threads = 1;  // the GIL serialises a Python policy anyway
    const CallablePolicy p(policy, config.c.env.num_agents, config.c.env.action_dim());
    py::gil_scoped_release release;
    result = spa::evaluate(env, p, eval);
  }
  const auto count = static_cast<py::ssize_t>(result.episodes.size());
  py::array_t<std::uint64_t> seed(count);
  py::array_t<std::int8_t> outcome(count);
  py::array_t<std::int32_t> length(count);
  DoubleArray ret(count), flock(count), force(count);
  for (py::ssize_t k = 0; k < count; ++k) {
    const auto& e = result.episodes[static_cast<std::size_t>(k)];
    seed.mutable_data()[k] = e.seed;
    outcome.mutable_data()[k] = static_cast<std::int8_t>(e.outcome);
    length.mutable_data()[k] = e.length;
    ret.mutable_data()[k] = e.ret;
    flock.mutable_data()[k] = e.info[spa::kInfoFlockDistance];
    force.mutable_data()[k] = e.info[spa::kInfoForce];
  }
  py::dict episodes;
  episodes["seed"] = seed;
  episodes["outcome"] = outcome;
  episodes["length"] = length;
  episodes["return"] = ret;
  episodes["flock_distance"] = flock;
  episodes["force"] = force;
  return py::make_tuple(spa::to_json(result.metrics).dump(), episodes);
}

/// The per-agent spaces' bounds of a class with env(): observation_low, _high, action_low, _high.
template <class Class>
void bind_spaces(Class& c) {
  using T = typename Class::type;
  c.def_property_readonly("observation_low", [](const T& e) { return e.env().observation_spec().low; })
      .def_property_readonly("observation_high", [](const T& e) { return e.env().observation_spec().high; })
      .def_property_readonly("action_low", [](const T& e) { return e.env().action_spec().low; })
      .def_property_readonly("action_high", [](const T& e) { return e.env().action_spec().high; });
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "C++ core of spa_marl (use the spa_marl package, not this module)";
  m.attr("has_learn") =
#ifdef SPA_HAVE_LEARN
      true;
#else
      false;
#endif

  m.def("defaults_json", [] { return spa::to_json(ExperimentConfig{}).dump(); });
  m.def("preset_names", [] { return spa::preset_names(); });
  m.def("outcome_names", [] { return spa::flocking_episode_spec().outcomes; });
  m.def("reward_term_names", [] { return spa::flocking_episode_spec().reward_terms; });
  m.def("metric_names", [] { return spa::flocking_episode_spec().metric_names(); });

  // a run directory's config.json as the base of another: the fields that followed n there follow
  // a new num_agents, as `spa-cli evaluate --run R --set env.num_agents=N` has them
  m.def("run_config", [](const std::string& config_json) {
    Config out;
    try {
      out.c = spa::with_n_rules_restored(spa::experiment_from_json(Json::parse(config_json)));
    } catch (const nlohmann::json::exception& e) {
      throw std::invalid_argument(std::string("a run's config.json: ") + e.what());
    }
    spa::validate(out.c);
    return out;
  });

  py::class_<Config>(m, "Config")
      .def(py::init([](const std::string& patch_json, const std::string& preset, const Config* base) {
             return Config::make(patch_json, preset, base);
           }),
           py::arg("patch_json"), py::arg("preset") = "", py::arg("base") = nullptr)
      .def("json", &Config::json)
      .def("resolved_json", [](const Config& c) { return spa::to_json(spa::resolved(c.c)).dump(); })
      .def(py::pickle([](const Config& c) { return c.json(); },
                      [](const std::string& json) { return Config::make(json, "", nullptr); }));

  py::class_<ParallelEnv> parallel(m, "ParallelEnv");
  py::class_<VecEnv> vec(m, "VecEnv");
  bind_spaces(parallel);
  bind_spaces(vec);
  parallel
      .def(py::init<const Config&, std::vector<std::string>>())
      .def_property_readonly("num_agents", &ParallelEnv::num_agents)
      .def_property_readonly("obs_dim", &ParallelEnv::obs_dim)
      .def_property_readonly("max_episode_steps", &ParallelEnv::max_episode_steps)
      .def_property_readonly("running", &ParallelEnv::running)
      .def("reset", &ParallelEnv::reset, py::arg("seed"))
      .def("step", &ParallelEnv::step, py::arg("actions"))
      .def("state", &ParallelEnv::state)
      .def_property_readonly("state_low", [](const ParallelEnv& e) { return global_state_bounds(e.env().model()).first; })
      .def_property_readonly("state_high", [](const ParallelEnv& e) { return global_state_bounds(e.env().model()).second; })
      .def("render_rgb", &ParallelEnv::render_rgb)
      .def("snapshot", &ParallelEnv::snapshot)
      .def("restore", &ParallelEnv::restore, py::arg("snapshot"));

  vec.def(py::init<const Config&, int, int, bool>(), py::arg("config"), py::arg("num_envs"),
           py::arg("threads"), py::arg("float32"))
      .def_property_readonly("num_envs", &VecEnv::num_envs)
      .def_property_readonly("num_agents", &VecEnv::num_agents)
      .def_property_readonly("obs_dim", &VecEnv::obs_dim)
      .def_property_readonly("threads", &VecEnv::threads)
      .def_property_readonly("next_seed", &VecEnv::next_seed)
      .def("reset", &VecEnv::reset, py::arg("seed"))
      .def("step", &VecEnv::step, py::arg("actions"))
      .def("states", &VecEnv::states)
      .def("render_rgb", &VecEnv::render_rgb);

  py::class_<PolicyHandle>(m, "Policy")
      .def_property_readonly("name", &PolicyHandle::name)
      .def_property_readonly("num_agents", &PolicyHandle::num_agents)
      .def_property_readonly("obs_dim", &PolicyHandle::obs_dim)
      .def("act", &PolicyHandle::act, py::arg("observations"))
#ifdef SPA_HAVE_LEARN
      .def("weights", &PolicyHandle::weights)
#endif
      ;
  m.def("builtin_policy", &builtin_policy, py::arg("name"), py::arg("config"));
#ifdef SPA_HAVE_LEARN
  m.def(
      "trained_policy",
      [](const std::string& checkpoint, const Config& config) {
        const spa::FlockingEnv env(config.c.env);
        std::unique_ptr<spa::Policy> p = spa::load_trained_policy(checkpoint, &env);
        return PolicyHandle(std::move(p), config.c.env.num_agents, config.c.env.observation_dim(),
                            config.c.env.action_dim());
      },
      py::arg("checkpoint"), py::arg("config"));
#endif
  m.def("evaluate", &evaluate, py::arg("policy"), py::arg("config"));
}
