"""spa_marl: the flocking simulator, the APF controller and trained SPA-MARL / MADDPG actors of
spa-marl, from Python. The engine is C++ (spa_marl._core); see docs/python.md.

    import spa_marl
    env = spa_marl.FlockingEnv(num_obstacles=5)
    obs, infos = env.reset(seed=0)
"""

from ._config import defaults, make_config
from ._core import Config
from ._spaces import AutoresetMode, Box
from .envs import OUTCOMES, REWARD_TERMS, FlockingEnv, FlockingVecEnv
from .policies import ApfPolicy, BuiltinPolicy, TrainedPolicy, evaluate, load_policy

__all__ = [
    "ApfPolicy", "AutoresetMode", "Box", "BuiltinPolicy", "Config", "FlockingEnv", "FlockingVecEnv", "OUTCOMES",
    "REWARD_TERMS", "TrainedPolicy", "defaults", "evaluate", "load_policy", "make_config",
]
