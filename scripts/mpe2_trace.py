#!/usr/bin/env python3
"""Records episodes of MPE2's simple_spread_v3 (continuous actions) as a JSON trace that
tests/mpe_spread_env_test.cpp replays through spa::MpeSpreadEnv.

Each trace holds runs (one simple_spread_v3.parallel_env configuration each) and per run a few
episodes: the seed given to reset, the initial agent and landmark positions and velocities
(read from env.unwrapped.world after the reset), and per step the actions in MPE's box [0, 1]^5
(some components drawn slightly outside it, which MPE2's ClipOutOfBoundsWrapper clips), every
agent's observation and every agent's reward. Observations are the scenario's float64 vectors
(Scenario.observation, what the env's float32 observations are cast from: the script checks
that the float32 ones it got are exactly those cast), so that the C++ side can compare to 1e-9.

Actions lie on a grid of 2^-20 so that u = 2a - 1 and back is exact in binary floating point.

Usage (MPE2 and the two packages it imports from source trees; Debian's python3 with
python3-numpy, python3-pygame, python3-scipy):
  SPA_MPE2_DIR=.../MPE2 SPA_PETTINGZOO_DIR=.../PettingZoo SPA_GYMNASIUM_DIR=.../Gymnasium \\
    python3 scripts/mpe2_trace.py --agents 3 --out tests/data/mpe2_spread_trace_n3.json
(the directories may also already be on PYTHONPATH)."""
import argparse
import json
import os
import subprocess
import sys

# the runs of each trace: (label, simple_spread_v3 keyword arguments besides N, episodes)
RUNS = {
    3: [("full", {}, 4),
        ("partial", {"num_agent_neighbors": 1, "num_landmark_neighbors": 2}, 1)],
    5: [("full", {}, 3),
        ("partial", {"num_agent_neighbors": 2, "num_landmark_neighbors": 3}, 1)],
}
ACTION_GRID = 2.0 ** 20       # actions are k / 2^20
ACTION_LOW, ACTION_HIGH = -0.1, 1.1  # drawn from here; outside [0, 1] MPE2 clips
SEED_BASE = 7000              # episode e of a run resets with seed SEED_BASE + 100 * run + e
ACTION_SEED = 20240607        # numpy seed of the random actions


def import_mpe2():
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")  # MPE2 imports pygame
    for var in ("SPA_GYMNASIUM_DIR", "SPA_PETTINGZOO_DIR", "SPA_MPE2_DIR"):
        path = os.environ.get(var)
        if path:
            sys.path.insert(0, path)
    from mpe2 import simple_spread_v3  # noqa: E402
    from pettingzoo.utils.env_logger import EnvLogger  # noqa: E402
    # the out-of-box actions are deliberate: no warning per clipped step
    EnvLogger.suppress_output()
    return simple_spread_v3


def mpe2_commit(module):
    # SPA_MPE2_COMMIT (for a tree exported without .git), else the commit of the git work tree
    # the module was imported from
    if os.environ.get("SPA_MPE2_COMMIT"):
        return os.environ["SPA_MPE2_COMMIT"]
    here = os.path.dirname(os.path.abspath(module.__file__))
    try:
        return subprocess.run(["git", "-C", here, "rev-parse", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def vec(x):
    return [float(v) for v in x]


def record_episode(env, np_mod, rng, seed, n_agents):
    observations, _ = env.reset(seed=seed)
    base = env.unwrapped
    world, scenario = base.world, base.scenario
    names = list(env.possible_agents)

    def exact_observations(got):
        rows = []
        for name, agent in zip(names, world.agents):
            row = scenario.observation(agent, world)
            # the env hands out float32 copies of exactly these float64 vectors
            assert np_mod.array_equal(got[name], row.astype(np_mod.float32)), name
            rows.append(vec(row))
        return rows

    episode = {
        "seed": seed,
        "agent_pos": [vec(a.state.p_pos) for a in world.agents],
        "agent_vel": [vec(a.state.p_vel) for a in world.agents],
        "landmark_pos": [vec(lm.state.p_pos) for lm in world.landmarks],
        "initial_observations": exact_observations(observations),
        "steps": [],
    }
    while env.agents:
        k = rng.integers(int(ACTION_LOW * ACTION_GRID), int(ACTION_HIGH * ACTION_GRID) + 1,
                         size=(n_agents, 5))
        actions = k.astype(np_mod.float64) / ACTION_GRID
        observations, rewards, terminations, truncations, _ = env.step(
            {name: actions[i].copy() for i, name in enumerate(names)})
        episode["steps"].append({
            "actions": [vec(a) for a in actions],
            "observations": exact_observations(observations),
            "rewards": [float(rewards[name]) for name in names],
            "terminated": any(terminations.values()),
            "truncated": any(truncations.values()),
        })
    return episode


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--agents", type=int, required=True, choices=sorted(RUNS))
    ap.add_argument("--out", required=True, help="the JSON trace to write")
    args = ap.parse_args()

    simple_spread_v3 = import_mpe2()
    import numpy as np
    rng = np.random.default_rng(ACTION_SEED + args.agents)
    trace = {
        "source": "MPE2 simple_spread_v3.parallel_env, continuous_actions=True",
        "mpe2_commit": mpe2_commit(simple_spread_v3),
        "command": "python3 scripts/mpe2_trace.py --agents %d --out %s" % (args.agents, args.out),
        "num_agents": args.agents,
        "local_ratio": 0.5,
        "max_cycles": 25,
        "runs": [],
    }
    for r, (label, kwargs, episodes) in enumerate(RUNS[args.agents]):
        env = simple_spread_v3.parallel_env(N=args.agents, local_ratio=0.5, max_cycles=25,
                                            continuous_actions=True, **kwargs)
        run = {"label": label, "num_agent_neighbors": kwargs.get("num_agent_neighbors", 0),
               "num_landmark_neighbors": kwargs.get("num_landmark_neighbors", 0), "episodes": []}
        for e in range(episodes):
            run["episodes"].append(record_episode(env, np, rng, SEED_BASE + 100 * r + e, args.agents))
        env.close()
        trace["runs"].append(run)
    with open(args.out, "w") as f:
        json.dump(trace, f, separators=(",", ":"))
        f.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
