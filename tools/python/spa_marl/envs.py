"""The flocking task from Python: one environment with PettingZoo's Parallel API, and B of them
stepped in C++ from one action array."""

import numpy as np

from . import _core
from ._config import config_dict, make_config

OUTCOMES = tuple(_core.outcome_names())  # index = the codes of FlockingVecEnv's infos["outcome"]
REWARD_TERMS = tuple(_core.reward_term_names())


class Box:
    """A box space with `low`, `high`, `shape`, `dtype`, like gymnasium.spaces.Box (which
    FlockingEnv hands out instead when gymnasium is importable)."""

    def __init__(self, low, high, dtype=np.float64):
        self.dtype = np.dtype(dtype)
        self.low = np.asarray(low, dtype=self.dtype)
        self.high = np.asarray(high, dtype=self.dtype)
        self.shape = self.low.shape
        self._rng = np.random.default_rng()

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)

    def sample(self):
        return self._rng.uniform(self.low, self.high).astype(self.dtype)

    def contains(self, x):
        x = np.asarray(x)
        return x.shape == self.shape and bool(np.all(x >= self.low) and np.all(x <= self.high))

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


def _box(low, high, dtype=np.float64):
    try:
        import gymnasium
    except ImportError:
        return Box(low, high, dtype)
    return gymnasium.spaces.Box(np.asarray(low, dtype=dtype), np.asarray(high, dtype=dtype), dtype=dtype)


class FlockingEnv:
    """The flocking task of SPEC sections 1-5 with PettingZoo's Parallel API.

    `config`: the same document as spa-cli's --config (a dict of sections, a JSON path), `preset`
    as spa-cli's --preset, and keyword overrides of single fields (`num_obstacles=5`).
    `seed`: the first episode's seed when reset() is called without one; each later reset()
    without a seed takes the next one, so an unseeded run is still reproducible.

    Observations are float64 arrays [obs_dim] (SPEC 3); actions are arrays of 2 floats in
    [-1, 1] (clipped as spa-cli clips them). infos[agent] holds the step's outcome ("running",
    "success", "collision", "crossing", "timeout"), t, the applied force, d_f in units and the six
    unweighted reward terms (infos[agent]["reward_terms"]). Every agent ends when the episode
    does: the flock succeeds, crashes or times out together.
    """

    metadata = {"name": "spa_flocking_v0", "render_modes": [], "is_parallelizable": True}
    render_mode = None

    def __init__(self, config=None, preset=None, seed=0, **overrides):
        self.config = make_config(config, preset=preset, **overrides)
        n = config_dict(self.config)["env"]["num_agents"]
        self.possible_agents = [f"agent_{i}" for i in range(n)]
        self.agents = []
        self._env = _core.ParallelEnv(self.config, self.possible_agents)
        self._next_seed = int(seed)
        self._obs_space = _box(self._env.observation_low, self._env.observation_high)
        self._act_space = _box(self._env.action_low, self._env.action_high)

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
        self._check_agent(agent)
        return self._obs_space

    def action_space(self, agent):
        self._check_agent(agent)
        return self._act_space

    def reset(self, seed=None, options=None):
        """(observations, infos). The episode is a function of the seed and the config alone."""
        if seed is None:
            seed = self._next_seed
        if not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"invalid seed = {seed!r}: expected an integer >= 0")
        self._next_seed = int(seed) + 1
        observations, infos = self._env.reset(int(seed))
        self.agents = list(self.possible_agents)
        return observations, infos

    def step(self, actions):
        """(observations, rewards, terminations, truncations, infos), each keyed by agent.
        Wrong keys raise KeyError; a wrong shape, a non-floating dtype or a NaN/inf ValueError;
        stepping a finished episode RuntimeError. On any error nothing has changed."""
        if not isinstance(actions, dict):
            raise TypeError(f"actions: expected a dict keyed by agent name, got {type(actions).__name__}")
        result = self._env.step(actions)
        if not self._env.running:
            self.agents = []
        return result

    def state(self):
        """Global state: agent positions [n, 2] then velocities [n, 2] (px, px/step), flattened."""
        return self._env.state()

    def render(self):
        return None

    def close(self):
        pass

    def _check_agent(self, agent):
        if agent not in self.possible_agents:
            raise KeyError(f"unknown agent {agent!r}: expected one of {', '.join(self.possible_agents)}")


class FlockingVecEnv:
    """`num_envs` flocking environments stepped in C++ from one action array.

    step(actions [B, n, 2]) -> (observations [B, n, obs_dim], rewards [B, n], terminated [B],
    truncated [B], infos), no Python loop over environments. An environment whose episode ends
    is reset at once with the next seed (env i starts with seed + i, later episodes take seed + B,
    seed + B + 1, ... in environment order), so the returned observation is the new episode's;
    the last one of the finished episode is infos["final_observation"] (zero elsewhere). infos
    also holds "outcome" (codes indexing spa_marl.OUTCOMES), "length", "seed", "reward_terms"
    [B, n, 6], "force", "flock_distance". `threads`: worker threads (results do not depend on
    it); `dtype`: float32 or float64 outputs.
    """

    def __init__(self, num_envs, config=None, threads=1, dtype=np.float32, preset=None, **overrides):
        if not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"invalid num_envs = {num_envs!r}: expected an integer >= 1")
        if not isinstance(threads, (int, np.integer)) or threads < 1:
            raise ValueError(f"invalid threads = {threads!r}: expected an integer >= 1")
        dtype = np.dtype(dtype)
        if dtype not in (np.float32, np.float64):
            raise ValueError(f"invalid dtype = {dtype}: expected float32 or float64")
        self.config = make_config(config, preset=preset, **overrides)
        self._vec = _core.VecEnv(self.config, int(num_envs), int(threads), dtype == np.float32)
        self.num_envs = int(num_envs)
        self.num_agents = self._vec.num_agents
        self.dtype = dtype
        env = config_dict(self.config)["env"]
        self.max_episode_steps = env["episode_steps"]
        self.single_observation_space = _box(self._vec.observation_low, self._vec.observation_high, dtype)
        self.single_action_space = _box(self._vec.action_low, self._vec.action_high, dtype)

    @property
    def threads(self):
        return self._vec.threads

    def reset(self, seed=0):
        """Observations [B, n, obs_dim] of episodes seed, seed + 1, ..., seed + B - 1."""
        if not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"invalid seed = {seed!r}: expected an integer >= 0")
        return self._vec.reset(int(seed))

    def step(self, actions):
        """(observations, rewards, terminated, truncated, infos); RuntimeError before reset()."""
        return self._vec.step(actions)
