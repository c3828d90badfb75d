"""The registry's environments from Python: each with PettingZoo's Parallel API (one environment)
and with Gymnasium's vector API (B of them stepped in C++ from one action array), by class
(FlockingEnv, MpeSpreadEnv, FlockingVecEnv, MpeSpreadVecEnv) or by registry name (make_env,
make_vec_env). Where pettingzoo / gymnasium are importable the classes derive from
pettingzoo.ParallelEnv and gymnasium.vector.VectorEnv and hand out gymnasium.spaces.Box; where
they are not, they have the same members alone."""

import warnings

import numpy as np

from . import _core
from ._config import env_names, make_config
from ._render import HumanWindow, check_render_mode
from ._spaces import AutoresetMode, ParallelEnvBase, VectorEnvBase, box

OUTCOMES = tuple(_core.outcome_names())  # index = the codes of FlockingVecEnv's infos["outcome"]
REWARD_TERMS = tuple(_core.reward_term_names())
_SEEDS = 2**64  # seeds are the C++ uint64: they wrap around here


def _check_seed(seed):
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < _SEEDS:
        raise ValueError(f"invalid seed = {seed!r}: expected an integer in [0, 2**64)")
    return int(seed)


def _warn_no_render_mode(env):
    warnings.warn(f"{type(env).__name__}.render() without a render_mode returns None: construct it "
                  "with render_mode='rgb_array' (or 'human')", stacklevel=3)


class AgentRewards(np.ndarray):
    """A vector env's rewards [num_envs, num_agents] (team_reward=False): a NumPy array in every
    respect, whose one addition is the advice where an operation cannot broadcast it. Gymnasium's
    reward wrappers (RecordEpisodeStatistics, NormalizeReward) add it to arrays [num_envs], which
    NumPy refuses with a bare "operands could not be broadcast" that names neither the env nor
    the fix; their results are plain arrays. (Where num_envs == num_agents NumPy reads an array
    [num_envs] as one value per agent and broadcasts it without complaint: only an in-place
    accumulation, RecordEpisodeStatistics', still fails and says so.)"""

    def __array_ufunc__(self, ufunc, method, *inputs, **kwargs):
        plain = [np.asarray(x) if isinstance(x, AgentRewards) else x for x in inputs]
        if "out" in kwargs:
            kwargs["out"] = tuple(np.asarray(o) if isinstance(o, AgentRewards) else o for o in kwargs["out"])
        try:
            return getattr(ufunc, method)(*plain, **kwargs)
        except ValueError as e:
            if "broadcast" not in str(e):
                raise
            raise ValueError(f"{e}: these are a vector env's rewards [num_envs, num_agents] {self.shape}, one per "
                             "agent; Gymnasium's RecordEpisodeStatistics and NormalizeReward expect [num_envs]: "
                             "construct the env with team_reward=True (rewards [num_envs], the mean over the "
                             "agents)") from None


def _env_class(name, base, members, env_attrs, doc):
    """A class `name` deriving from `base` (the ecosystem's, or object) directly, with the
    methods of the class `members` and the attributes `env_attrs`: every env's class is then a
    pettingzoo.ParallelEnv / gymnasium.vector.VectorEnv with nothing between."""
    namespace = {k: v for k, v in vars(members).items() if k not in ("__dict__", "__weakref__", "__qualname__")}
    namespace.update(env_attrs, __doc__=doc, __module__=__name__, __qualname__=name)
    return type(name, (base,), namespace)


class _ParallelEnvMembers:
    """The members of every env's Parallel API class (FlockingEnv, MpeSpreadEnv), one
    environment of the registry entry `env_name`; not a base class (see _env_class)."""

    env_name = None
    metadata = {}
    render_mode = None

    def __init__(self, config=None, preset=None, seed=0, render_mode=None, **overrides):
        self.render_mode = check_render_mode(render_mode, self.metadata["render_modes"])
        self.config = make_config(config, preset=preset, env=self.env_name, **overrides)
        self._env = _core.ParallelEnv(self.config)
        self.possible_agents = list(self._env.agent_names)
        self.agents = []
        self.outcomes = tuple(self._env.outcome_names)
        self.reward_terms = tuple(self._env.reward_term_names)
        self._next_seed = _check_seed(seed)
        self.observation_spaces = {a: box(self._env.observation_low, self._env.observation_high)
                                   for a in self.possible_agents}
        self.action_spaces = {a: box(self._env.action_low, self._env.action_high) for a in self.possible_agents}
        self.state_space = box(self._env.state_low, self._env.state_high)
        self._closed = False
        self._window = None

    @property
    def unwrapped(self):
        return self

    @property
    def num_agents(self):
        return len(self.agents)

    @property
    def max_num_agents(self):
        return len(self.possible_agents)

    @property
    def max_episode_steps(self):
        return self._env.max_episode_steps

    def observation_space(self, agent):
        """The agent's own space (the same object at every call)."""
        self._check_agent(agent)
        return self.observation_spaces[agent]

    def action_space(self, agent):
        """The agent's own space (the same object at every call)."""
        self._check_agent(agent)
        return self.action_spaces[agent]

    def reset(self, seed=None, options=None):
        """(observations, infos). The episode is a function of the seed and the config alone;
        `options` is accepted (PettingZoo's API passes it) and read by nothing."""
        self._check_open("reset")
        if options is not None and not isinstance(options, dict):
            raise TypeError(f"options: expected None or a dict, got {type(options).__name__}")
        seed = self._next_seed if seed is None else _check_seed(seed)
        self._next_seed = (seed + 1) % _SEEDS
        observations, infos = self._env.reset(seed)
        self.agents = list(self.possible_agents)
        if self.render_mode == "human":
            self.render()
        return observations, infos

    def step(self, actions):
        """(observations, rewards, terminations, truncations, infos), each keyed by agent.
        Wrong keys raise KeyError; a wrong shape, a non-floating dtype or a NaN/inf ValueError;
        stepping a finished episode RuntimeError. On any error nothing has changed."""
        self._check_open("step")
        if not isinstance(actions, dict):
            raise TypeError(f"actions: expected a dict keyed by agent name, got {type(actions).__name__}")
        result = self._env.step(actions)
        if not self._env.running:
            self.agents = []
        if self.render_mode == "human":
            self.render()
        return result

    def state(self):
        """The global state (in state_space); RuntimeError before reset()."""
        self._check_open("state")
        return self._env.state()

    def render(self):
        """rgb_array: the current state as a frame [H, W, 3] uint8; human: draws it in the
        window and returns None; no render_mode: None."""
        self._check_open("render")
        if self.render_mode is None:
            _warn_no_render_mode(self)
            return None
        frame = self._env.render_rgb()
        if self.render_mode == "rgb_array":
            return frame
        if self._window is None:
            self._window = HumanWindow(str(self), self.metadata["render_fps"])
        self._window.show(frame)
        return None

    def close(self):
        """Closes the window (human mode); reset, step, state and render raise afterwards."""
        if self._window is not None:
            self._window.close()
            self._window = None
        self._closed = True

    def __str__(self):
        return self.metadata["name"]

    def __getstate__(self):
        state = self.__dict__.copy()
        del state["_env"]
        state["_window"] = None
        state["_snapshot"] = self._env.snapshot()
        return state

    def __setstate__(self, state):
        snapshot = state.pop("_snapshot")
        if state["render_mode"] == "human":
            check_render_mode("human", self.metadata["render_modes"])
        self.__dict__.update(state)
        self._env = _core.ParallelEnv(self.config)
        self._env.restore(snapshot)

    def _check_agent(self, agent):
        if agent not in self.possible_agents:
            raise KeyError(f"unknown agent {agent!r}: expected one of {', '.join(self.possible_agents)}")

    def _check_open(self, call):
        if self._closed:
            name = type(self).__name__
            raise RuntimeError(f"{call}() after close(): this {name} is closed; make a new one")


FlockingEnv = _env_class("FlockingEnv", ParallelEnvBase, _ParallelEnvMembers, {
    "env_name": "flocking",
    "metadata": {"name": "spa_flocking_v0", "render_modes": ["human", "rgb_array"], "render_fps": 10,
                 "is_parallelizable": True}}, """The flocking task of SPEC sections 1-5 with PettingZoo's Parallel API.

    `config`: the same document as spa-cli's --config (a dict of sections, a JSON path), `preset`
    as spa-cli's --preset, and keyword overrides of single fields (`num_obstacles=5`).
    `seed`: the first episode's seed when reset() is called without one; each later reset()
    without a seed takes the next one, so an unseeded run is still reproducible.
    `render_mode`: None, "rgb_array" (render() returns the frame [H, W, 3] uint8) or "human"
    (a window, drawn at every reset and step; needs a display and tkinter).

    Observations are float64 arrays [obs_dim] (SPEC 3); actions are arrays of action_dim floats
    in [-1, 1] (clipped as spa-cli clips them). infos[agent] holds the step's outcome
    ("running", "success", "collision", "crossing", "timeout"), t, d_f in units, the applied
    force and the six unweighted reward terms (infos[agent]["reward_terms"]). Every agent ends
    when the episode does: the flock succeeds, crashes or times out together. state() is the
    agents' positions [n, 2] then velocities [n, 2] (px, px/step), flattened. Each agent has its
    own space objects (seeded separately, as PettingZoo's seed test does). Copies
    (copy.deepcopy, pickle) continue the episode in progress bit for bit.
    """)

MpeSpreadEnv = _env_class("MpeSpreadEnv", ParallelEnvBase, _ParallelEnvMembers, {
    "env_name": "mpe-spread",
    "metadata": {"name": "spa_mpe_spread_v0", "render_modes": ["human", "rgb_array"], "render_fps": 10,
                 "is_parallelizable": True}}, """MPE's simple_spread (cooperative navigation, MPE2's simple_spread_v3 with continuous
    actions, ported exactly: docs/envs.md) with PettingZoo's Parallel API.

    `config`, `preset`, `seed`, `render_mode` and keyword overrides as FlockingEnv's, over the
    mpe-spread document (spa_marl.defaults("mpe-spread"): sections env, spread, eval, learner,
    train). Observations are float64 arrays [obs_dim] in MPE2's order (self velocity and
    position, landmarks, others, comm: 18 for 3 agents); actions are 5 floats in [-1, 1] (no
    action, left, right, down, up; MPE2's [0, 1] action is (u + 1) / 2). infos[agent] holds the
    step's outcome ("running", then "covered" or "uncovered" at the end), t, collisions (half the
    agents overlapping this one: summed over an episode's agents and steps, the episode's
    collisions), min_distance_sum and the two unweighted reward terms "global" and "local". The
    episode ends for every agent together after env.max_cycles steps (truncation). state() is
    MPE2's: every agent's observation, concatenated. render_mode "rgb_array" draws MPE2's picture
    (700 px, agents blue, landmarks grey); "human" shows it in a window. Copies continue the
    episode in progress bit for bit.
    """)


def _autoreset_mode(mode):
    """A spa_marl / gymnasium AutoresetMode, or its snake_case name, as the C++ mode's name."""
    names = {"SAME_STEP": "same_step", "NEXT_STEP": "next_step", "DISABLED": "disabled"}
    name = getattr(mode, "name", None)
    if isinstance(name, str) and name in names and type(mode).__name__ == "AutoresetMode":
        return names[name]
    if isinstance(mode, str) and mode in names.values():
        return mode
    raise ValueError(f"invalid autoreset_mode = {mode!r}: expected 'same_step', 'next_step', 'disabled' "
                     "or an AutoresetMode (SAME_STEP, NEXT_STEP, DISABLED)")


def _reset_mask(options, num_envs):
    """options["reset_mask"], checked as Gymnasium's vector envs check it (without popping it:
    the wrappers above read it too)."""
    mask = options["reset_mask"]
    if not isinstance(mask, np.ndarray):
        raise TypeError(f"`options['reset_mask']` must be a numpy array, got {type(mask)}")
    if mask.shape != (num_envs,):
        raise ValueError(f"`options['reset_mask']` must have shape `({num_envs},)`, got {mask.shape}")
    if mask.dtype != np.bool_:
        raise TypeError(f"`options['reset_mask']` must have `dtype=np.bool_`, got {mask.dtype}")
    if not np.any(mask):
        raise ValueError("`options['reset_mask']` must contain a boolean array with at least one True value, "
                         f"got reset_mask={mask}")
    return mask


class _VecEnvMembers:
    """The members of every env's vector class (FlockingVecEnv, MpeSpreadVecEnv): `num_envs`
    environments of the registry entry `_single.env_name` stepped in C++; not a base class (see
    _env_class)."""

    _single = None  # the Parallel API class of the same env, which answers get_attr
    metadata = {}
    spec = None
    render_mode = None
    closed = False
    # get_attr names: what every sub-environment has alike, answered by a single env of this config
    _SHARED_ATTRS = ("possible_agents", "max_num_agents", "max_episode_steps", "metadata", "render_mode",
                     "config", "observation_spaces", "action_spaces", "state_space")

    def __init__(self, num_envs, config=None, threads=1, dtype=np.float32, preset=None, seed=0,
                 render_mode=None, team_reward=False, autoreset_mode="same_step", **overrides):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"invalid num_envs = {num_envs!r}: expected an integer >= 1")
        if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
            raise ValueError(f"invalid threads = {threads!r}: expected an integer >= 1")
        dtype = np.dtype(dtype)
        if dtype not in (np.float32, np.float64):
            raise ValueError(f"invalid dtype = {dtype}: expected float32 or float64")
        self._mode = _autoreset_mode(autoreset_mode)
        self.metadata = dict(type(self).metadata, autoreset_mode=AutoresetMode[self._mode.upper()])
        self.render_mode = check_render_mode(render_mode, self.metadata["render_modes"])
        self.config = make_config(config, preset=preset, env=self._single.env_name, **overrides)
        self.num_envs = int(num_envs)
        self._threads = int(threads)
        self.dtype = dtype
        self._vec = self._make_vec()
        self._next_seed = _check_seed(seed)
        self._has_reset = False
        self._np_random = self._np_random_seed = None
        self._shared = None
        self.num_agents = self._vec.num_agents
        self.outcomes = tuple(self._vec.outcome_names)
        self.reward_terms = tuple(self._vec.reward_term_names)
        self.team_reward = bool(team_reward)
        self.max_episode_steps = self._vec.max_episode_steps
        n, b = self.num_agents, self.num_envs
        obs_low, obs_high = np.asarray(self._vec.observation_low), np.asarray(self._vec.observation_high)
        act_low, act_high = np.asarray(self._vec.action_low), np.asarray(self._vec.action_high)
        self.single_observation_space = box(obs_low, obs_high, dtype, shape=(n, obs_low.size))
        self.single_action_space = box(act_low, act_high, dtype, shape=(n, act_low.size))
        self.observation_space = box(obs_low, obs_high, dtype, shape=(b, n, obs_low.size))
        self.action_space = box(act_low, act_high, dtype, shape=(b, n, act_low.size))

    def _make_vec(self):
        return _core.VecEnv(self.config, self.num_envs, self._threads, self.dtype == np.float32, self._mode,
                            type(self).__name__)

    @property
    def threads(self):
        return self._threads

    @property
    def autoreset_mode(self):
        """metadata["autoreset_mode"]: AutoresetMode.SAME_STEP, NEXT_STEP or DISABLED."""
        return self.metadata["autoreset_mode"]

    @property
    def unwrapped(self):
        return self

    @property
    def np_random(self):
        """A generator for the caller's own use (Gymnasium's VectorEnv has one), seeded by
        reset(seed); the simulator does not draw from it."""
        if self._np_random is None:
            self._np_random, self._np_random_seed = np.random.default_rng(), -1
        return self._np_random

    @np_random.setter
    def np_random(self, value):
        self._np_random, self._np_random_seed = value, -1

    @property
    def np_random_seed(self):
        self.np_random  # noqa: B018 (creates it)
        return self._np_random_seed

    def reset(self, seed=None, options=None):
        """(observations [B, n, obs_dim] of episodes seed, seed + 1, ..., seed + B - 1,
        infos {"seed": [B]}). Without a seed: the constructor's seed at the first reset, then
        the next seed of the counter, so no episode repeats. Under next_step and disabled,
        options={"reset_mask": mask} (a bool array [B]) resets only the masked envs (with a
        seed, env i takes seed + i; without, the counter's next seeds in env order), the others
        keep their episodes, and infos holds "seed" (0 where not reset) and "_seed" (the mask).
        Any other option raises ValueError, and so does reset_mask under same_step."""
        self._check_open("reset")
        mask = self._read_options(options)
        if seed is not None:
            seed = _check_seed(seed)
            self._np_random, self._np_random_seed = np.random.default_rng(seed), seed
        if mask is not None:
            observations, seeds = self._vec.reset_masked(mask, seed)
            return observations, {"seed": np.where(mask, seeds, np.uint64(0)), "_seed": mask.copy()}
        if seed is None:
            seed = self._vec.next_seed if self._has_reset else self._next_seed
        observations, seeds = self._vec.reset(seed)
        self._has_reset = True
        return observations, {"seed": seeds}

    def step(self, actions):
        """(observations, rewards, terminated, truncated, infos); RuntimeError before reset()."""
        self._check_open("step")
        observations, rewards, terminated, truncated, infos = self._vec.step(actions)
        rewards = rewards.mean(axis=1) if self.team_reward else rewards.view(AgentRewards)
        return observations, rewards, terminated, truncated, infos

    def render(self):
        """rgb_array: a tuple of B frames [H, W, 3] uint8; no render_mode: None."""
        self._check_open("render")
        if self.render_mode is None:
            _warn_no_render_mode(self)
            return None
        return tuple(self._vec.render_rgb())

    def call(self, name, *args, **kwargs):
        """A tuple with each sub-environment's `name`, called with the arguments when it is a
        method: "state" and "render" per environment, the names of get_attr alike for all."""
        self._check_open("call")
        if name == "state":
            return tuple(self._vec.states())
        if name == "render":
            return self.render()
        value = self._shared_attr(name)
        return tuple(value(*args, **kwargs) if callable(value) else value for _ in range(self.num_envs))

    def get_attr(self, name):
        """A tuple with each sub-environment's attribute `name` (one of _SHARED_ATTRS)."""
        self._check_open("get_attr")
        return (self._shared_attr(name),) * self.num_envs

    def close(self, **kwargs):
        """Frees the environments; every call but close raises afterwards."""
        if self.closed:
            return
        self.close_extras(**kwargs)
        self.closed = True

    def close_extras(self, **kwargs):
        self._vec = None
        self._shared = None

    def __repr__(self):
        return f"{type(self).__name__}(num_envs={self.num_envs})"

    def __getstate__(self):
        """The config and constructor arguments: a copy starts without episodes (reset() first),
        and an unseeded reset() of it continues the original's seed counter."""
        state = self.__dict__.copy()
        if self._vec is not None and self._has_reset:
            state["_next_seed"] = self._vec.next_seed
        state["_vec"] = state["_shared"] = None
        state["_has_reset"] = False
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        if not self.closed:
            self._vec = self._make_vec()

    def _read_options(self, options):
        """The reset mask in options (None for a full reset); ValueError for any other option."""
        name = type(self).__name__
        if not options:
            return None
        if self._mode == "same_step":
            raise ValueError(f"invalid options = {options!r}: {name}.reset reads no options under autoreset_mode "
                             "same_step (every env resets; ended episodes reset themselves in the same step)")
        other = sorted(set(options) - {"reset_mask"})
        if other:
            raise ValueError(f"invalid options = {options!r}: {name}.reset reads only 'reset_mask', not "
                             f"{', '.join(map(repr, other))}")
        return _reset_mask(options, self.num_envs)

    def _shared_attr(self, name):
        if name not in self._SHARED_ATTRS:
            raise AttributeError(f"{type(self).__name__} sub-environments have no attribute {name!r} to get: "
                                 f"expected 'state', 'render' or one of {', '.join(self._SHARED_ATTRS)}")
        if self._shared is None:
            self._shared = self._single(self.config, render_mode=self.render_mode)
        return getattr(self._shared, name)

    def _check_open(self, call):
        if self.closed:
            name = type(self).__name__
            raise RuntimeError(f"{call}() after close(): this {name} is closed; make a new one")


_VEC_DOC = """

    reset(seed) -> (observations [B, n, obs_dim], infos); step(actions [B, n, action_dim]) ->
    (observations [B, n, obs_dim], rewards [B, n], terminated [B], truncated [B], infos), no
    Python loop over environments. Env i starts with seed + i, and the episodes that start later
    take seed + B, seed + B + 1, ... in environment order, so a run is a function of the first
    seed alone. infos holds, for the step taken, "outcome" (codes indexing .outcomes), "length",
    "seed", "reward_terms" [B, n, terms] and each info column [B, n].

    `autoreset_mode` (metadata["autoreset_mode"]): "same_step" (the default; also
    AutoresetMode.SAME_STEP), "next_step" or "disabled" (or gymnasium.vector.AutoresetMode's),
    as Gymnasium 1.x defines them. same_step: an environment whose episode ends is reset in the
    same step, so the returned observation is the new episode's; the last one of the finished
    episode is infos["final_obs"] [B, n, obs_dim] (zero where infos["_final_obs"] is False),
    and its outcome, length and seed are infos["final_info"] (masked by infos["_final_info"]).
    next_step: the step that ends an episode returns its last observation; the next step
    ignores that environment's action and returns the new episode's first observation with
    reward 0, terminated and truncated False, length 0 and its seed. disabled: an ended
    environment stays ended (stepping it raises RuntimeError) until
    reset(options={"reset_mask": mask}) resets it.

    `threads`: worker threads (results do not depend on it); `dtype`: float32 or float64
    outputs; `seed`: the first seed of an unseeded first reset() (a later unseeded reset()
    continues the seed counter); `render_mode`: None or "rgb_array" (render() returns a tuple
    of B frames [H, W, 3]); `team_reward`: rewards [B], the mean over the agents, which
    Gymnasium's reward wrappers (RecordEpisodeStatistics, NormalizeReward) need, instead of
    [B, n] (an AgentRewards array, which says so where such a wrapper cannot broadcast it). One vector env is used by one thread at a time: a call while another thread's is
    running raises RuntimeError.
    """


FlockingVecEnv = _env_class("FlockingVecEnv", VectorEnvBase, _VecEnvMembers, {
    "_single": FlockingEnv,
    "metadata": {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": ["rgb_array"],
                 "render_fps": FlockingEnv.metadata["render_fps"]}},
    """`num_envs` flocking environments (FlockingEnv) stepped in C++ from one action array, with
    Gymnasium's vector API. infos' info columns are "flock_distance" and "force" [B, n]; its
    outcome codes index spa_marl.OUTCOMES.""" + _VEC_DOC)

MpeSpreadVecEnv = _env_class("MpeSpreadVecEnv", VectorEnvBase, _VecEnvMembers, {
    "_single": MpeSpreadEnv,
    "metadata": {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": ["rgb_array"],
                 "render_fps": MpeSpreadEnv.metadata["render_fps"]}},
    """`num_envs` MPE spread environments (MpeSpreadEnv) stepped in C++ from one action array,
    with Gymnasium's vector API. infos' info columns are "collisions" and "min_distance_sum"
    [B, n]; its outcome codes index .outcomes ("running", "covered", "uncovered").""" + _VEC_DOC)


# the registry's envs by name: (Parallel API class, vector class)
ENV_CLASSES = {"flocking": (FlockingEnv, FlockingVecEnv), "mpe-spread": (MpeSpreadEnv, MpeSpreadVecEnv)}


def _classes(name):
    if name not in env_names():
        raise ValueError(f"invalid env = {name!r}: expected one of {', '.join(env_names())}")
    if name not in ENV_CLASSES:
        raise ValueError(f"env {name!r} is in the registry but spa_marl has no class for it")
    return ENV_CLASSES[name]


def make_env(name, **kwargs):
    """The registry's env `name` (spa_marl.env_names()) with PettingZoo's Parallel API:
    make_env("mpe-spread", seed=3) is MpeSpreadEnv(seed=3). The keywords are the class's."""
    return _classes(name)[0](**kwargs)


def make_vec_env(name, num_envs, **kwargs):
    """`num_envs` of the registry's env `name` with Gymnasium's vector API:
    make_vec_env("flocking", 64, autoreset_mode="next_step") is FlockingVecEnv(64, ...)."""
    return _classes(name)[1](num_envs, **kwargs)
