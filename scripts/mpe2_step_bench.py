#!/usr/bin/env python3
"""Times MPE2's simple_spread_v3.parallel_env step (continuous actions) and prints the figures as
one JSON object on stdout; benchmarks/mpe_spread_benchmark.cpp runs it beside its own timing of
spa::MpeSpreadEnv.

Per N: parallel_env(N=N, local_ratio=0.5, max_cycles=25, continuous_actions=True), uniform random
actions u in [-1, 1]^5 per agent drawn before timing (a table of 256 joint actions, used in turn)
and handed to MPE2 as a = (u + 1) / 2 in float32, its Box(0, 1, (5,), float32): a float64 array
is not inside that box for gymnasium (no safe cast), so ClipOutOfBoundsWrapper would warn and clip
on every call, a cost no user pays who passes the space's own dtype. An episode ends after 25 steps
(truncation); the reset that follows (seeds 0, 1, 2, ...) is timed apart and left out of the step
figure, as the C++ side does, and reported on its own. Each repeat is `steps` steps after a
warm-up; the figure is the median over repeats.

Usage (MPE2 and the two packages it imports from source trees; Debian's python3 with
python3-numpy, python3-pygame, python3-scipy):
  SPA_MPE2_DIR=.../MPE2 SPA_PETTINGZOO_DIR=.../PettingZoo SPA_GYMNASIUM_DIR=.../Gymnasium \\
    /usr/bin/python3 scripts/mpe2_step_bench.py --agents 3 6 12 --steps 2000 --repeats 5
(the directories may also already be on PYTHONPATH). --steps is for N = 3; larger N run
steps * 3 / N per repeat (at least 250), so that each N takes about as long."""
import argparse
import json
import os
import platform
import statistics
import sys
import time

TABLE = 256           # distinct joint actions, used in turn
ACTION_SEED = 12345   # numpy seed of the random actions (offset by N)


def import_mpe2():
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")  # MPE2 imports pygame
    for var in ("SPA_GYMNASIUM_DIR", "SPA_PETTINGZOO_DIR", "SPA_MPE2_DIR"):
        path = os.environ.get(var)
        if path:
            sys.path.insert(0, path)
    from mpe2 import simple_spread_v3  # noqa: E402
    return simple_spread_v3


def time_n(simple_spread_v3, np, n, steps, repeats):
    env = simple_spread_v3.parallel_env(N=n, local_ratio=0.5, max_cycles=25,
                                        continuous_actions=True)
    rng = np.random.default_rng(ACTION_SEED + n)
    names = list(env.possible_agents)
    u = rng.uniform(-1.0, 1.0, size=(TABLE, n, 5))
    table = [{name: ((u[k, i] + 1.0) / 2.0).astype(np.float32) for i, name in enumerate(names)}
             for k in range(TABLE)]
    seed = 0
    env.reset(seed=seed)
    seed += 1

    def run(count):
        # seconds of `count` steps with the resets taken out, the resets' seconds, resets
        nonlocal seed
        clock = time.perf_counter
        reset_s, resets = 0.0, 0
        t0 = clock()
        for k in range(count):
            env.step(table[k % TABLE])
            if not env.agents:  # the episode ended: every agent truncated
                r0 = clock()
                env.reset(seed=seed)
                reset_s += clock() - r0
                seed += 1
                resets += 1
        total = clock() - t0
        return total - reset_s, reset_s, resets

    run(max(100, steps // 10))  # warm-up
    step_us, reset_us = [], []
    for _ in range(repeats):
        s, rs, resets = run(steps)
        step_us.append(s / steps * 1e6)
        if resets:
            reset_us.append(rs / resets * 1e6)
    env.close()
    return {"agents": n, "steps": steps, "repeats": repeats,
            "step_us": statistics.median(step_us), "step_us_min": min(step_us),
            "step_us_max": max(step_us),
            "reset_us": statistics.median(reset_us) if reset_us else None}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--agents", type=int, nargs="+", default=[3, 6, 12], help="values of N")
    ap.add_argument("--steps", type=int, default=2000, help="steps per repeat at N = 3")
    ap.add_argument("--repeats", type=int, default=5, help="repeats per N; the median is reported")
    args = ap.parse_args()

    simple_spread_v3 = import_mpe2()
    import numpy as np
    rows = [time_n(simple_spread_v3, np, n, max(250, args.steps * 3 // n), args.repeats)
            for n in args.agents]
    json.dump({"source": "MPE2 simple_spread_v3.parallel_env, continuous_actions=True",
               "mpe2_file": os.path.abspath(simple_spread_v3.__file__),
               "python": platform.python_version(), "numpy": np.__version__, "rows": rows},
              sys.stdout)
    sys.stdout.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
