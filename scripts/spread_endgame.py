#!/usr/bin/python3
"""Where an mpe-spread policy's agents are over an episode: per step, the summed distance of each
landmark to its nearest agent and the agents' mean speed; at the end, the coverage (every landmark
within 0.1 of an agent), the landmarks within 0.1, and the landmarks that were within 0.1 at some
step but are not at the end (reached, then left); the agent pairs closer than their two radii
(colliding) summed over steps, and the return (the agents' mean). Read from the agents' own observations (MPE2's
layout: own velocity, own position, each landmark relative to the agent, ...), over deterministic
episodes on the evaluation seeds (from 1 000 000 000).

Usage: PYTHONPATH=build/python /usr/bin/python3 scripts/spread_endgame.py [--episodes 200]
           RUN[:CHECKPOINT] ...
Prints one Markdown row per run and checkpoint.
"""
import argparse
import json

import numpy as np

import spa_marl


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--episodes", type=int, default=200)
    ap.add_argument("--radius", type=float, default=0.1)
    ap.add_argument("--collision", type=float, default=0.3, help="two agents' radii (MPE2: 0.15 each)")
    ap.add_argument("runs", nargs="+")
    args = ap.parse_args()
    print("| run | checkpoint | coverage | landmarks within r at the end | reached, then left | "
          "summed distance t = 5 / 15 / 25 | mean speed t = 5 / 15 / 25 | colliding pairs per episode | return |")
    print("|---|---|---|---|---|---|---|---|---|")
    for spec in args.runs:
        run, _, ckpt = spec.partition(":")
        policy = spa_marl.load_policy(run, checkpoint=ckpt or "latest")
        cfg = json.loads(policy.config.json())
        env = spa_marl.make_env("mpe-spread", config=cfg)
        n = len(env.possible_agents)
        dist_t, speed_t, covered, within_end, left, collide, returns = [], [], [], [], [], [], []
        for k in range(args.episodes):
            obs, _ = env.reset(seed=1_000_000_000 + k)
            ever = np.zeros(n, dtype=bool)
            dists, speeds, pairs, ret = [], [], 0, 0.0
            while env.agents:
                obs, rew, *_ = env.step(policy(obs))
                ret += float(np.mean(list(rew.values())))
                o = np.array([obs[a] for a in env.possible_agents])
                rel = o[:, 4:4 + 2 * n].reshape(n, n, 2)          # [agent, landmark, xy]
                d = np.linalg.norm(rel, axis=2).min(axis=0)       # each landmark's nearest agent
                ever |= d < args.radius
                others = o[:, 4 + 2 * n:4 + 2 * n + 2 * (n - 1)].reshape(n, n - 1, 2)
                pairs += int((np.linalg.norm(others, axis=2) < args.collision).sum()) // 2
                dists.append(d.sum())
                speeds.append(np.linalg.norm(o[:, 0:2], axis=1).mean())
            end = d < args.radius
            covered.append(end.all())
            within_end.append(end.sum())
            left.append((ever & ~end).sum())
            collide.append(pairs)
            returns.append(ret)
            dist_t.append(dists)
            speed_t.append(speeds)
        dist_t, speed_t = np.array(dist_t), np.array(speed_t)
        pick = lambda a: " / ".join(f"{a[:, t - 1].mean():.3f}" for t in (5, 15, 25))
        print(f"| {run} | {ckpt or 'latest'} | {np.mean(covered):.3f} | {np.mean(within_end):.2f} of {n} | "
              f"{np.mean(left):.2f} | {pick(dist_t)} | {pick(speed_t)} | {np.mean(collide):.2f} | {np.mean(returns):.2f} |")


if __name__ == "__main__":
    main()
