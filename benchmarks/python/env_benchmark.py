#!/usr/bin/python3
"""Env steps per second from Python: spa_marl.FlockingEnv (PettingZoo's dict API, one env) and
spa_marl.FlockingVecEnv at B = 1, 64, 1024, against a batched NumPy version of the same step
measured in the same run (the baseline: how the task is written in Python without our engine).

Run from the repository root after a build, on an otherwise idle machine:
    PYTHONPATH=build/python /usr/bin/python3 benchmarks/python/env_benchmark.py [seconds per figure]
Actions are uniform in [-1, 1]^2, drawn before timing; one core (threads=1) unless told.
"""

import sys
import time

import numpy as np

import spa_marl

SECONDS = float(sys.argv[1]) if len(sys.argv) > 1 else 2.0


def timed(fn, unit_per_call):
    """Calls fn() for about SECONDS, best of three rounds; returns units per second."""
    best = 0.0
    for _ in range(3):
        calls, start = 0, time.perf_counter()
        while True:
            fn()
            calls += 1
            elapsed = time.perf_counter() - start
            if elapsed >= SECONDS / 3:
                break
        best = max(best, calls * unit_per_call / elapsed)
    return best


# The NumPy baseline steps Cartesian actions, so ours do too (the default, polar_vector, has three
# components and one atan2 more per agent).
ACTION_MODE = "cartesian"


def dict_api():
    env = spa_marl.FlockingEnv(action_mode=ACTION_MODE)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    pool = [{a: rng.uniform(-1, 1, 2) for a in env.possible_agents} for _ in range(1024)]
    state = {"k": 0}

    def one_step():
        state["k"] = (state["k"] + 1) & 1023
        env.step(pool[state["k"]])
        if not env.agents:
            env.reset()

    return timed(one_step, 1)


def batched(step, b, seed):
    """env-steps/s of step(actions [B, n, 2]) over 64 action arrays drawn before timing (64, so
    that no env drifts on a short cycle of actions, which would end episodes more often)."""
    actions = np.random.default_rng(seed).uniform(-1, 1, (64, b, 3, 2))
    state = {"k": 0}

    def one_step():
        state["k"] = (state["k"] + 1) & 63
        step(actions[state["k"]])

    return timed(one_step, b)


def vec_api(b, threads=1):
    vec = spa_marl.FlockingVecEnv(b, threads=threads, action_mode=ACTION_MODE)
    vec.reset(seed=0)
    return batched(vec.step, b, seed=1)


class NumpyFlocking:
    """The step of SPEC 2-5 for B envs in NumPy, batched over envs, agents, rays and obstacles
    (Cartesian actions, px units; resets redraw positions without the spawn rejection loop, so
    the baseline is, if anything, cheaper than the real task). For timing only."""

    def __init__(self, b, n=3, discs=5, squares=5, rays=7, seed=0):
        self.rng = np.random.default_rng(seed)
        self.b, self.n = b, n
        self.unit, self.map, self.radius = 20.0, 720.0, 4.0
        self.f_max, self.v_max, self.detect = 10.0, 10.0, 80.0
        self.angles = np.deg2rad(np.linspace(-90, 90, rays))
        self.disc_c = self.rng.uniform(80, 640, (b, discs, 2))
        self.disc_r = self.rng.uniform(30, 50, (b, discs))
        self.sq_c = self.rng.uniform(80, 640, (b, squares, 2))
        self.sq_h = self.rng.uniform(30, 50, (b, squares))
        self.pos = self.rng.uniform(40, 680, (b, n, 2))
        self.vel = np.zeros((b, n, 2))
        self.target = self.rng.uniform(20, 700, (b, 2))
        self.t = np.zeros(b, dtype=np.int32)

    def _rays(self, heading):
        """Readings [B, n, rays] in px from the agents' surfaces."""
        ang = np.arctan2(heading[..., 1], heading[..., 0])[..., None] + self.angles  # [B, n, R]
        d = np.stack([np.cos(ang), np.sin(ang)], -1)  # [B, n, R, 2]
        o = self.pos[:, :, None, :]
        best = np.full(ang.shape, np.inf)
        # walls
        with np.errstate(divide="ignore", invalid="ignore"):
            for axis in (0, 1):
                for wall in (0.0, self.map):
                    s = (wall - o[..., axis]) / d[..., axis]
                    best = np.where(s > 0, np.minimum(best, s), best)
        # discs: |o + s d - c| = r
        oc = o[:, :, :, None, :] - self.disc_c[:, None, None, :, :]  # [B, n, R, D, 2]
        bq = np.einsum("bnrk,bnrdk->bnrd", d, oc)
        cq = np.einsum("bnrdk,bnrdk->bnrd", oc, oc) - self.disc_r[:, None, None, :] ** 2
        disc = bq * bq - cq
        root = np.sqrt(np.maximum(disc, 0.0))
        s = np.where(cq < 0, 0.0, -bq - root)
        s = np.where((disc >= 0) & (s >= 0), s, np.inf)
        best = np.minimum(best, s.min(-1))
        # squares: slab method
        lo = self.sq_c - self.sq_h[..., None]
        hi = self.sq_c + self.sq_h[..., None]
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / d[:, :, :, None, :]
            t1 = (lo[:, None, None] - o[:, :, :, None, :]) * inv
            t2 = (hi[:, None, None] - o[:, :, :, None, :]) * inv
        near = np.minimum(t1, t2).max(-1)
        far = np.maximum(t1, t2).min(-1)
        s = np.where((far >= np.maximum(near, 0.0)), np.maximum(near, 0.0), np.inf)
        best = np.minimum(best, s.min(-1))
        return np.clip(best - self.radius, 0.0, self.detect)

    def step(self, u):
        force = u * self.f_max
        mag = np.linalg.norm(force, axis=-1, keepdims=True)
        force = np.where(mag > self.f_max, force * self.f_max / np.maximum(mag, 1e-300), force)
        self.vel = self.vel + force
        speed = np.linalg.norm(self.vel, axis=-1, keepdims=True)
        self.vel = np.where(speed > self.v_max, self.vel * self.v_max / np.maximum(speed, 1e-300), self.vel)
        d_tar_old = np.linalg.norm(self.pos - self.target[:, None], axis=-1)
        centre_old = (self.pos.sum(1, keepdims=True) - self.pos) / (self.n - 1)
        d_f_old = np.linalg.norm(self.pos - centre_old, axis=-1)
        self.pos = self.pos + self.vel
        self.t += 1
        to_target = self.target[:, None] - self.pos
        speed = np.linalg.norm(self.vel, axis=-1, keepdims=True)
        heading = np.where(speed > 1e-6, self.vel, to_target)
        readings = self._rays(heading)
        centre = (self.pos.sum(1, keepdims=True) - self.pos) / (self.n - 1)
        d_f = np.linalg.norm(self.pos - centre, axis=-1)
        d_tar = np.linalg.norm(to_target, axis=-1)
        diff = self.pos[:, :, None] - self.pos[:, None]
        d_ij = np.linalg.norm(diff, axis=-1) + np.eye(self.n) * 1e9
        th_f, th_col, th_cross = 30.0, 10.0, 20.0
        r_trans = d_tar_old - d_tar
        r_flock = np.maximum(d_f_old - th_f, 0) - np.maximum(d_f - th_f, 0)
        d_obs = readings.min(-1)
        r_col = np.where(d_obs < th_col, d_obs - th_col, 0.0) / self.unit
        r_cross = np.where(d_ij < th_cross, d_ij - th_cross, 0.0).sum(-1) / self.unit
        r_stab = -np.linalg.norm(force, axis=-1) / self.unit
        reward = (0.25 * r_trans + 0.5 * r_flock + 40 * r_col + 20 * r_cross - 1 + r_stab) / 36
        collided = (d_obs <= 0).any(-1) | ((self.pos < self.radius) | (self.pos > self.map - self.radius)).any((-1, -2))
        crossed = (d_ij < 2 * self.radius).any((-1, -2))
        success = (d_tar < 60).all(-1)
        timeout = self.t >= 100
        done = collided | crossed | success | timeout
        others = (self.pos[:, None] - self.pos[:, :, None])[:, ~np.eye(self.n, dtype=bool)]
        obs = np.concatenate([to_target / self.map, others.reshape(self.b, self.n, -1) / self.map,
                              readings / self.detect, self.vel / self.v_max], -1)
        if done.any():
            k = int(done.sum())
            self.pos[done] = self.rng.uniform(40, 680, (k, self.n, 2))
            self.vel[done] = 0.0
            self.t[done] = 0
        return obs, reward, done


def numpy_baseline(b):
    return batched(NumpyFlocking(b).step, b, seed=2)


def main():
    print(f"spa_marl env benchmark: {SECONDS:.1f} s per figure, best of 3 rounds, one core")
    dict_rate = dict_api()
    print(f"FlockingEnv dict API (PettingZoo), 1 env: {dict_rate:12,.0f} steps/s   (goal >= 100,000)")
    for b in (1, 64, 1024):
        rate, base = vec_api(b), numpy_baseline(b)
        goal = "   (goal >= 1,000,000)" if b == 1024 else ""
        print(f"FlockingVecEnv B = {b:4d}: {rate:12,.0f} env-steps/s; batched NumPy {base:10,.0f}; "
              f"ratio {rate / base:6.1f}x{goal}")
    print(f"FlockingVecEnv B = 1024, 2 threads: {vec_api(1024, threads=2):12,.0f} env-steps/s")


if __name__ == "__main__":
    main()
