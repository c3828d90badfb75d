"""The ecosystem's base classes and spaces where PettingZoo and Gymnasium are importable, and
stand-ins with the same members where they are not: neither is a dependency of spa_marl.

    ParallelEnvBase   pettingzoo.ParallelEnv, else object
    VectorEnvBase     gymnasium.vector.VectorEnv (Gymnasium 1.1+), else object
    AutoresetMode     gymnasium.vector.AutoresetMode, else an Enum with the same values
    box(low, high)    gymnasium.spaces.Box, else spa_marl.Box
"""

import enum

import numpy as np

try:
    import gymnasium
    from gymnasium.vector import AutoresetMode, VectorEnv as VectorEnvBase
except ImportError:  # no gymnasium, or one older than 1.1 (no autoreset modes)
    gymnasium = None
    VectorEnvBase = object

    class AutoresetMode(enum.Enum):
        """Gymnasium 1.x's autoreset modes (gymnasium.vector.AutoresetMode where importable)."""

        NEXT_STEP = "NextStep"
        SAME_STEP = "SameStep"
        DISABLED = "Disabled"

try:
    from pettingzoo import ParallelEnv as ParallelEnvBase
except ImportError:
    ParallelEnvBase = object


class Box:
    """A box space with the members of gymnasium.spaces.Box that PettingZoo's and Gymnasium's
    tests use (`low`, `high`, `shape`, `dtype`, `seed`, `sample`, `contains`, `np_random`);
    the envs hand out gymnasium.spaces.Box instead where gymnasium is importable."""

    def __init__(self, low, high, shape=None, dtype=np.float64, seed=None):
        self.dtype = np.dtype(dtype)
        shape = np.broadcast_shapes(np.shape(low), np.shape(high)) if shape is None else tuple(shape)
        self.low = np.broadcast_to(np.asarray(low, dtype=self.dtype), shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=self.dtype), shape).copy()
        if np.any(self.low > self.high):
            raise ValueError(f"Box: low > high at {np.argwhere(self.low > self.high)[0].tolist()}")
        self.shape = shape
        self._np_random = None
        if seed is not None:
            self.seed(seed)

    @property
    def np_random(self):
        """The generator sample() draws from; seeded from the OS until seed() is called."""
        if self._np_random is None:
            self.seed()
        return self._np_random

    def seed(self, seed=None):
        """Seeds sample(); returns [seed] as gymnasium's spaces do."""
        self._np_random = np.random.default_rng(seed)
        return [seed]

    def sample(self, mask=None, probability=None):
        """One draw in the box as gymnasium.spaces.Box draws it: uniform where both bounds are
        finite, low + exponential / high - exponential where one is, normal where neither is."""
        if mask is not None or probability is not None:
            raise ValueError("Box.sample takes no mask or probability")
        if self.is_bounded():
            return self.np_random.uniform(self.low, self.high).astype(self.dtype)
        rng, low, high = self.np_random, self.low.astype(np.float64), self.high.astype(np.float64)
        below, above = np.isfinite(low), np.isfinite(high)
        out = rng.normal(size=self.shape)
        out = np.where(below & ~above, low + rng.exponential(size=self.shape), out)
        out = np.where(~below & above, high - rng.exponential(size=self.shape), out)
        both = below & above
        out[both] = rng.uniform(low[both], high[both])
        return out.astype(self.dtype)

    def contains(self, x):
        """Whether x has this shape, a dtype that casts to this one safely, and lies in the box
        (gymnasium.spaces.Box.contains)."""
        if not isinstance(x, np.ndarray):
            try:
                x = np.asarray(x, dtype=self.dtype)
            except (ValueError, TypeError, OverflowError):
                return False
        return bool(np.can_cast(x.dtype, self.dtype) and x.shape == self.shape
                    and np.all(x >= self.low) and np.all(x <= self.high))

    __contains__ = contains

    def is_bounded(self, manner="both"):
        below, above = bool(np.all(np.isfinite(self.low))), bool(np.all(np.isfinite(self.high)))
        return {"both": below and above, "below": below, "above": above}[manner]

    def __eq__(self, other):
        return (isinstance(other, Box) and self.shape == other.shape and self.dtype == other.dtype
                and np.array_equal(self.low, other.low) and np.array_equal(self.high, other.high))

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


def box(low, high, dtype=np.float64, shape=None):
    """A gymnasium.spaces.Box where gymnasium is importable, else a spa_marl.Box."""
    if gymnasium is None:
        return Box(low, high, shape=shape, dtype=dtype)
    if shape is not None:
        low, high = np.broadcast_to(low, shape), np.broadcast_to(high, shape)
    return gymnasium.spaces.Box(np.asarray(low, dtype=dtype), np.asarray(high, dtype=dtype), dtype=dtype)
