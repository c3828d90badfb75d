#!/usr/bin/python3
"""How saturated a trained actor's outputs are on its own trajectories: per action component,
the fraction of agent-steps with |u| > 0.99 and the mean |u|, over `episodes` deterministic
episodes of the run's env (seeds from 1 000 000 000, as the evaluations'). A tanh output near
+-1 has almost no gradient (the "tanh trap", docs/scaling.md).

Usage: PYTHONPATH=build/python /usr/bin/python3 scripts/action_saturation.py [--episodes 100] RUN...
Prints one Markdown row per run.
"""
import argparse
import json

import numpy as np

import spa_marl


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("runs", nargs="+")
    args = ap.parse_args()
    print("| run | agent-steps | fraction |u| > 0.99, per component | mean |u|, per component |")
    print("|---|---|---|---|")
    for run in args.runs:
        policy = spa_marl.load_policy(run)
        cfg = json.loads(policy.config.json())
        env = spa_marl.make_env(cfg.get("env_name", "flocking"), config=cfg)
        actions = []
        for k in range(args.episodes):
            obs, _ = env.reset(seed=1_000_000_000 + k)
            while env.agents:
                a = policy(obs)
                actions.extend(a.values())
                obs, *_ = env.step(a)
        u = np.abs(np.array(actions))
        sat = " / ".join(f"{x:.3f}" for x in (u > 0.99).mean(0))
        mean = " / ".join(f"{x:.2f}" for x in u.mean(0))
        print(f"| {run} | {len(u)} | {sat} | {mean} |")


if __name__ == "__main__":
    main()
