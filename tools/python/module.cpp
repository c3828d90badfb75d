// spa_marl._core: the C++ side of the Python package. The package's Python files (spa_marl/*.py)
// give the ecosystem's API (PettingZoo's Parallel API, Gymnasium's vector API and spaces); this
// file only moves data between NumPy and the library, building the per-step dicts here because
// doing it in Python would cost more than the step itself. Every env of the registry is reached
// through MultiAgentEnv (spa::make_env); what a Python class shows beyond it (global state,
// frames, snapshots) is the env's EnvExtras (env_extras.hpp).

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "arrays.hpp"
#include "spa/core/evaluator.hpp"
#include "spa/core/vec_env.hpp"
#include "env_extras.hpp"
#include "spa/experiment/best_checkpoint.hpp"
#include "spa/experiment/experiment.hpp"
#ifdef SPA_HAVE_LEARN
#include "spa/learn/trained_policy.hpp"
#endif

namespace py = pybind11;
using spa::AgentArray;
using spa::ExperimentConfig;
using spa::Json;
using spa_python::check_finite;
using spa_python::DoubleArray;
using spa_python::floating_array;
using spa_python::frame_array;

namespace {

// --- config ---------------------------------------------------------------------------------

/// The experiment document, as spa-cli builds it: defaults (or a run's config), a preset, a
/// patch. Unknown keys are caught on the Python side first, so that they raise KeyError.
struct Config {
  ExperimentConfig c;

  static Config make(const std::string& patch_json, const std::string& preset,
                     const Config* base) {
    Config out;
    const Json patch = Json::parse(patch_json);
    // a patch naming another env starts from that env's defaults (a base keeps its own env)
    if (base) out.c = base->c;
    else out.c = ExperimentConfig(spa::env_name_of(patch));
    if (!preset.empty()) spa::apply_patch(spa::preset_patch(preset, out.c.env_name()), out.c);
    spa::apply_patch(patch, out.c);
    spa::validate(out.c);
    return out;
  }
  std::string json() const { return spa::to_json(c).dump(); }
};

/// The names of an env's spec as Python strings, made once (the per-step dicts reuse them).
struct SpecKeys {
  explicit SpecKeys(const spa::EpisodeSpec& spec) {
    for (const auto& o : spec.outcomes) outcomes.push_back(py::str(o));
    for (const auto& t : spec.reward_terms) terms.push_back(py::str(t));
    for (const auto& c : spec.info) info.push_back(py::str(c.name));
  }
  std::vector<py::str> outcomes, terms, info;
  py::str outcome{"outcome"}, t{"t"}, reward_terms{"reward_terms"}, seed{"seed"}, length{"length"};
};

// --- one env, PettingZoo's Parallel API -----------------------------------------------------

class ParallelEnv {
 public:
  explicit ParallelEnv(const Config& config)
      : env_(spa::make_env(config.c)),
        extras_(spa_python::extras_for(*env_)),
        keys_(env_->episode_spec()),
        actions_(AgentArray::Zero(env_->num_agents(), env_->action_spec().dim())),
        action_(static_cast<std::size_t>(env_->action_spec().dim())) {
    for (int i = 0; i < num_agents(); ++i) names_.push_back(py::str("agent_" + std::to_string(i)));
  }

  int num_agents() const { return env_->num_agents(); }
  bool running() const { return running_; }
  const spa::MultiAgentEnv& env() const { return *env_; }
  const spa_python::EnvExtras& extras() const { return *extras_; }
  /// "agent_0" .. "agent_{n-1}" (PettingZoo's and MPE2's names)
  std::vector<py::str> agent_names() const { return names_; }

  /// (observations, infos), each keyed by agent name.
  py::tuple reset(std::uint64_t seed) {
    const AgentArray& obs = env_->reset(seed);
    running_ = true;
    started_ = true;
    py::dict observations, infos;
    for (int i = 0; i < num_agents(); ++i) {
      observations[names_[i]] = row(obs, i);
      py::dict info;
      info[keys_.outcome] = keys_.outcomes[0];
      info[keys_.t] = 0;
      info[keys_.seed] = seed;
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
    const spa::StepResult& r = env_->step(actions_);  // throws before moving on bad input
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
      for (std::size_t k = 0; k < keys_.terms.size(); ++k)
        terms[keys_.terms[k]] = py::float_(r.reward_terms(i, static_cast<Eigen::Index>(k)));
      py::dict info;
      info[keys_.outcome] = keys_.outcomes[static_cast<std::size_t>(r.outcome)];
      info[keys_.t] = py::int_(r.t);
      for (std::size_t c = 0; c < keys_.info.size(); ++c)
        info[keys_.info[c]] = py::float_(r.info(i, static_cast<Eigen::Index>(c)));
      info[keys_.reward_terms] = terms;
      infos[name] = info;
    }
    return py::make_tuple(observations, rewards, terminations, truncations, infos);
  }

  /// The env's global state (EnvExtras::write_state).
  DoubleArray state() const {
    if (!started_) throw std::runtime_error("state() before reset(): call reset() first");
    DoubleArray out(std::vector<py::ssize_t>{extras_->state_dim()});
    extras_->write_state(*env_, out.mutable_data());
    return out;
  }

  /// The current state as an RGB frame [H, W, 3].
  py::array_t<std::uint8_t> render_rgb() const {
    if (!started_) throw std::runtime_error("render() before reset(): call reset() first");
    return frame_array(extras_->frame(*env_));
  }

  /// The episode in progress (None before the first reset), for pickling.
  py::object snapshot() const {
    if (!started_) return py::none();
    py::dict d = extras_->snapshot(*env_);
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
    extras_->restore(*env_, d);  // std::invalid_argument on shapes of another config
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
    const auto dim = static_cast<int>(actions_.cols());
    // the common case, a float64 or float32 array of shape (dim,), read without a conversion
    if (py::isinstance<py::array>(value)) {
      auto a = py::reinterpret_borrow<py::array>(value);
      if (a.ndim() == 1 && a.shape(0) == dim && a.dtype().kind() == 'f' &&
          (a.itemsize() == 8 || a.itemsize() == 4)) {
        for (int k = 0; k < dim; ++k)
          action_[static_cast<std::size_t>(k)] = a.itemsize() == 8 ? *static_cast<const double*>(a.data(k))
                                                                   : *static_cast<const float*>(a.data(k));
        set_action(i, action_.data(), what);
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

  std::unique_ptr<spa::MultiAgentEnv> env_;
  std::unique_ptr<spa_python::EnvExtras> extras_;
  SpecKeys keys_;
  AgentArray actions_;
  std::vector<double> action_;  ///< one agent's action, read from a float32 or float64 array
  bool running_ = false;
  bool started_ = false;  ///< reset() was called: there is a state to draw
  std::vector<py::str> names_;
};

// --- B envs ---------------------------------------------------------------------------------

class VecEnv {
 public:
  /// `class_name`: the Python class, for messages.
  VecEnv(const Config& config, int num_envs, int threads, bool float32, const std::string& autoreset_mode,
         std::string class_name)
      : vec_(*spa::make_env(config.c), num_envs, threads, spa::autoreset_mode_from_name(autoreset_mode)),
        extras_(spa_python::extras_for(vec_.env(0))),
        keys_(vec_.env(0).episode_spec()),
        float32_(float32),
        class_name_(std::move(class_name)) {}

  /// Held by every call that reads or moves the envs: the GIL is released while they run, and
  /// a second thread must not step the same envs meanwhile.
  class Guard {
   public:
    Guard(const VecEnv& owner, const char* call) : lock_(owner.mutex_, std::try_to_lock) {
      if (!lock_.owns_lock())
        throw std::runtime_error(owner.class_name_ + "." + call + "() while another thread is in a call of the same " +
                                 owner.class_name_ + ": use one " + owner.class_name_ +
                                 " per thread, or a lock of your own");
    }

   private:
    std::unique_lock<std::mutex> lock_;
  };

  int num_envs() const { return vec_.num_envs(); }
  int num_agents() const { return vec_.num_agents(); }
  int obs_dim() const { return vec_.obs_dim(); }
  int threads() const { return vec_.threads(); }
  std::uint64_t next_seed() const { return vec_.next_seed(); }
  std::string autoreset_mode() const { return spa::autoreset_mode_name(vec_.autoreset_mode()); }
  const spa::MultiAgentEnv& env() const { return vec_.env(0); }
  const spa_python::EnvExtras& extras() const { return *extras_; }

  /// (observations [B, n, d], seeds [B]): env i starts episode seed + i.
  py::tuple reset(std::uint64_t seed) {
    const Guard guard(*this, "reset");
    return float32_ ? reset_as<float>(nullptr, seed) : reset_as<double>(nullptr, seed);
  }

  /// (observations [B, n, d], seeds [B]): the envs where mask [B] is true start an episode
  /// (seed + i with a seed, else the counter's next seeds); the others keep theirs.
  py::tuple reset_masked(const py::array_t<bool, py::array::c_style | py::array::forcecast>& mask,
                         std::optional<std::uint64_t> seed) {
    if (mask.ndim() != 1 || mask.shape(0) != num_envs())
      throw py::value_error("reset_mask has shape " + spa_python::shape_string(mask) + ": expected (" +
                            std::to_string(num_envs()) + ",)");
    const Guard guard(*this, "reset");
    return float32_ ? reset_as<float>(mask.data(), seed) : reset_as<double>(mask.data(), seed);
  }

  /// (observations, rewards, terminated, truncated, infos): arrays [B, n, d], [B, n], [B], [B],
  /// and a dict of arrays (same_step: final_obs, _final_obs, final_info, _final_info; then
  /// outcome, length, seed, reward_terms and the env's info columns).
  py::tuple step(const py::handle& actions) {
    const DoubleArray a = floating_array(actions, "actions", {num_envs(), num_agents(), env().action_spec().dim()});
    const Guard guard(*this, "step");
    if (!vec_.has_reset()) throw std::runtime_error("step() before reset(): call reset() first");
    return float32_ ? step_as<float>(a) : step_as<double>(a);
  }

  /// Every env's global state [B, state_dim] (ParallelEnv::state() of each).
  DoubleArray states() {
    const Guard guard(*this, "state");
    check_reset("state");
    const py::ssize_t b = num_envs(), dim = extras_->state_dim();
    DoubleArray out({b, dim});
    for (py::ssize_t i = 0; i < b; ++i) extras_->write_state(vec_.env(static_cast<int>(i)), out.mutable_data() + i * dim);
    return out;
  }

  /// Every env's current state as an RGB frame [H, W, 3].
  py::list render_rgb() {
    const Guard guard(*this, "render");
    check_reset("render");
    std::vector<spa::RgbImage> images(static_cast<std::size_t>(num_envs()));
    {
      py::gil_scoped_release release;
      for (int i = 0; i < num_envs(); ++i) images[static_cast<std::size_t>(i)] = extras_->frame(vec_.env(i));
    }
    py::list frames;
    for (const auto& image : images) frames.append(frame_array(image));
    return frames;
  }

 private:
  template <class T>
  py::tuple reset_as(const bool* mask, std::optional<std::uint64_t> seed) {
    py::array_t<T> obs(std::vector<py::ssize_t>{num_envs(), num_agents(), obs_dim()});
    py::array_t<std::uint64_t> seeds(num_envs());
    spa::VecEnvOutputs<T> out;
    out.obs = obs.mutable_data();
    out.seed = seeds.mutable_data();
    {
      py::gil_scoped_release release;
      if (mask) vec_.reset(mask, seed, out);
      else vec_.reset(*seed, out);
    }
    return py::make_tuple(obs, seeds);
  }

  template <class T>
  py::tuple step_as(const DoubleArray& actions) {
    const py::ssize_t b = num_envs(), n = num_agents(), d = obs_dim();
    const bool same_step = vec_.autoreset_mode() == spa::AutoresetMode::kSameStep;
    py::array_t<T> obs({b, n, d}), rewards({b, n}),
        terms({b, n, static_cast<py::ssize_t>(keys_.terms.size())});
    std::vector<py::array_t<T>> info;
    py::array_t<bool> terminated(b), truncated(b);
    py::array_t<std::int8_t> outcome(b);
    py::array_t<std::int32_t> length(b);
    py::array_t<std::uint64_t> seed(b);
    spa::VecEnvOutputs<T> out;
    for (std::size_t c = 0; c < keys_.info.size(); ++c) {
      info.emplace_back(std::vector<py::ssize_t>{b, n});
      out.info.push_back(info.back().mutable_data());
    }
    py::array_t<T> final_obs;
    if (same_step) {
      final_obs = py::array_t<T>({b, n, d});
      out.final_obs = final_obs.mutable_data();
    }
    out.obs = obs.mutable_data();
    out.rewards = rewards.mutable_data();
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
    py::dict infos;
    if (same_step) {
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
      infos["final_obs"] = final_obs;
      infos["_final_obs"] = ended;
      infos["final_info"] = final_info;
      infos["_final_info"] = ended;
    }
    infos[keys_.outcome] = outcome;
    infos[keys_.length] = length;
    infos[keys_.seed] = seed;
    infos[keys_.reward_terms] = terms;
    for (std::size_t c = 0; c < keys_.info.size(); ++c) infos[keys_.info[c]] = info[c];
    return py::make_tuple(obs, rewards, terminated, truncated, infos);
  }

  void check_reset(const char* call) const {
    if (!vec_.has_reset())
      throw std::runtime_error(std::string(call) + "() before reset(): call reset() first");
  }

  spa::VecEnv vec_;
  std::unique_ptr<spa_python::EnvExtras> extras_;
  SpecKeys keys_;
  bool float32_;
  std::string class_name_;
  mutable std::mutex mutex_;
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
    d["shared"] = w.shared;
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
  const auto env = spa::make_env(config.c);
  return PolicyHandle(spa::make_policy(name, config.c), env->num_agents(), env->observation_spec().dim(),
                      env->action_spec().dim());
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

/// (metrics JSON as spa-cli's metrics.json holds it, per-episode arrays: seed, outcome, length,
/// return and the env's info columns, each reduced as its spec says).
py::tuple evaluate(const py::object& policy, const Config& config) {
  const auto env_ptr = spa::make_env(config.c);
  const spa::MultiAgentEnv& env = *env_ptr;
  spa::EvalConfig eval = config.c.eval;
  spa::EvalResult result;
  if (py::isinstance<PolicyHandle>(policy)) {
    const auto& handle = policy.cast<const PolicyHandle&>();
    py::gil_scoped_release release;
    result = spa::evaluate(env, handle.policy(), eval);
  } else {
    eval.threads = 1;  // the GIL serialises a Python policy anyway
    const CallablePolicy p(policy, env.num_agents(), env.action_spec().dim());
    py::gil_scoped_release release;
    result = spa::evaluate(env, p, eval);
  }
  const auto count = static_cast<py::ssize_t>(result.episodes.size());
  const auto& columns = env.episode_spec().info;
  py::array_t<std::uint64_t> seed(count);
  py::array_t<std::int8_t> outcome(count);
  py::array_t<std::int32_t> length(count);
  DoubleArray ret(count);
  std::vector<DoubleArray> info;  // one new array per column
  for (std::size_t c = 0; c < columns.size(); ++c) info.emplace_back(count);
  for (py::ssize_t k = 0; k < count; ++k) {
    const auto& e = result.episodes[static_cast<std::size_t>(k)];
    seed.mutable_data()[k] = e.seed;
    outcome.mutable_data()[k] = static_cast<std::int8_t>(e.outcome);
    length.mutable_data()[k] = e.length;
    ret.mutable_data()[k] = e.ret;
    for (std::size_t c = 0; c < columns.size(); ++c) info[c].mutable_data()[k] = e.info[c];
  }
  py::dict episodes;
  episodes["seed"] = seed;
  episodes["outcome"] = outcome;
  episodes["length"] = length;
  episodes["return"] = ret;
  for (std::size_t c = 0; c < columns.size(); ++c) episodes[py::str(columns[c].name)] = info[c];
  return py::make_tuple(spa::to_json(result.metrics).dump(), episodes);
}

/// What both env classes tell of their env: the per-agent spaces' bounds, the state's, sizes and
/// the names of the spec (a class with env() and extras()).
template <class Class>
void bind_env_members(Class& c) {
  using T = typename Class::type;
  c.def_property_readonly("num_agents", [](const T& e) { return e.env().num_agents(); })
      .def_property_readonly("obs_dim", [](const T& e) { return e.env().observation_spec().dim(); })
      .def_property_readonly("max_episode_steps", [](const T& e) { return e.env().max_episode_steps(); })
      .def_property_readonly("observation_low", [](const T& e) { return e.env().observation_spec().low; })
      .def_property_readonly("observation_high", [](const T& e) { return e.env().observation_spec().high; })
      .def_property_readonly("action_low", [](const T& e) { return e.env().action_spec().low; })
      .def_property_readonly("action_high", [](const T& e) { return e.env().action_spec().high; })
      .def_property_readonly("state_low", [](const T& e) { return e.extras().state_low(); })
      .def_property_readonly("state_high", [](const T& e) { return e.extras().state_high(); })
      .def_property_readonly("outcome_names", [](const T& e) { return e.env().episode_spec().outcomes; })
      .def_property_readonly("reward_term_names", [](const T& e) { return e.env().episode_spec().reward_terms; });
}

const spa::EpisodeSpec& spec_of(const std::string& env) { return spa::env_entry(env).episode_spec(); }

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "C++ core of spa_marl (use the spa_marl package, not this module)";
  m.attr("has_learn") =
#ifdef SPA_HAVE_LEARN
      true;
#else
      false;
#endif

  m.def("defaults_json", [](const std::string& env) { return spa::to_json(ExperimentConfig(env)).dump(); },
        py::arg("env") = "flocking");
  m.def("env_names", [] { return spa::env_names(); });
  m.def("preset_names", [](const std::string& env) { return spa::preset_names(env); }, py::arg("env") = "flocking");
  m.def("outcome_names", [](const std::string& env) { return spec_of(env).outcomes; }, py::arg("env") = "flocking");
  m.def("reward_term_names", [](const std::string& env) { return spec_of(env).reward_terms; },
        py::arg("env") = "flocking");
  m.def("metric_names", [](const std::string& env) { return spec_of(env).metric_names(); },
        py::arg("env") = "flocking");

  // load_policy(run, checkpoint="best"): spa-cli's --checkpoint best
  m.def("best_checkpoint", [](const std::string& run) {
    const spa::BestCheckpoint b = spa::best_checkpoint(run);
    py::dict d;
    d["file"] = b.file.string();
    d["success_metric"] = b.success_metric;
    d["success"] = b.success;
    d["return_metric"] = b.return_metric;
    d["return"] = b.ret;
    d["compared"] = b.compared;
    return d;
  }, py::arg("run"));

  // a run directory's config.json as the base of another: the fields that followed n there follow
  // a new num_agents, as `spa-cli evaluate --run R --set env.num_agents=N` has them
  m.def("run_config", [](const std::string& config_json) {
    Config out;
    try {
      out.c = spa::run_config_from_json(Json::parse(config_json));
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
  bind_env_members(parallel);
  bind_env_members(vec);
  parallel.def(py::init<const Config&>(), py::arg("config"))
      .def_property_readonly("agent_names", &ParallelEnv::agent_names)
      .def_property_readonly("running", &ParallelEnv::running)
      .def("reset", &ParallelEnv::reset, py::arg("seed"))
      .def("step", &ParallelEnv::step, py::arg("actions"))
      .def("state", &ParallelEnv::state)
      .def("render_rgb", &ParallelEnv::render_rgb)
      .def("snapshot", &ParallelEnv::snapshot)
      .def("restore", &ParallelEnv::restore, py::arg("snapshot"));

  vec.def(py::init<const Config&, int, int, bool, const std::string&, std::string>(), py::arg("config"),
          py::arg("num_envs"), py::arg("threads"), py::arg("float32"), py::arg("autoreset_mode"),
          py::arg("class_name"))
      .def_property_readonly("num_envs", &VecEnv::num_envs)
      .def_property_readonly("threads", &VecEnv::threads)
      .def_property_readonly("next_seed", &VecEnv::next_seed)
      .def_property_readonly("autoreset_mode", &VecEnv::autoreset_mode)
      .def("reset", &VecEnv::reset, py::arg("seed"))
      .def("reset_masked", &VecEnv::reset_masked, py::arg("mask"), py::arg("seed"))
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
        const auto env = spa::make_env(config.c);
        std::unique_ptr<spa::Policy> p = spa::load_trained_policy(checkpoint, env.get());
        return PolicyHandle(std::move(p), env->num_agents(), env->observation_spec().dim(),
                            env->action_spec().dim());
      },
      py::arg("checkpoint"), py::arg("config"));
#endif
  m.def("evaluate", &evaluate, py::arg("policy"), py::arg("config"));
}
