"""spa_marl: the environments of spa-marl's registry (the flocking task, MPE's simple_spread), their
hand-written policies and trained SPA-MARL / MADDPG actors, from Python. The engine is C++
(spa_marl._core); see docs/python.md.

    import spa_marl
    env = spa_marl.FlockingEnv(num_obstacles=5)      # or spa_marl.make_env("mpe-spread")
    obs, infos = env.reset(seed=0)
"""

from ._config import defaults, env_names, make_config
from ._core import Config
from ._spaces import AutoresetMode, Box
from .envs import (OUTCOMES, REWARD_TERMS, FlockingEnv, FlockingVecEnv, MpeSpreadEnv, MpeSpreadVecEnv, make_env,
                   make_vec_env)
from .policies import ApfPolicy, BuiltinPolicy, TrainedPolicy, evaluate, load_policy

__all__ = [
    "ApfPolicy", "AutoresetMode", "Box", "BuiltinPolicy", "Config", "FlockingEnv", "FlockingVecEnv", "MpeSpreadEnv",
    "MpeSpreadVecEnv", "OUTCOMES", "REWARD_TERMS", "TrainedPolicy", "defaults", "env_names", "evaluate", "load_policy",
    "make_config", "make_env", "make_vec_env",
]
