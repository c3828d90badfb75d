#!/usr/bin/env python3
"""A run's train.csv in blocks of episodes: per block the mean training return (the mean over
agents of return_0, return_1, ...), the fraction of episodes with the success outcome, and the
means of the DDPG family's q_pi and clone_fraction (blank updates, the warm-up's, are skipped).

    scripts/train_blocks.py [--block 10000] [--success covered] RUN...

Prints one line per run. Standard library only.
"""
import argparse
import csv
import math


def number(text):
    try:
        x = float(text)
    except ValueError:
        return None
    return None if math.isnan(x) else x


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--block", type=int, default=10000, help="episodes per block")
    ap.add_argument("--success", default="covered", help="the outcome counted as success (flocking: success)")
    ap.add_argument("runs", nargs="+")
    args = ap.parse_args()
    for run in args.runs:
        with open(f"{run}/metrics/train.csv", newline="") as f:
            rows = list(csv.DictReader(f))
        returns = [k for k in rows[0] if k.startswith("return_")] if rows else []
        blocks = {}
        for r in rows:
            blocks.setdefault(int(r["episode"]) // args.block, []).append(r)
        parts = []
        for b in sorted(blocks):
            blk = blocks[b]

            def mean(key):
                xs = [x for x in (number(r[key]) for r in blk) if x is not None]
                return f"{sum(xs) / len(xs):.3f}" if xs else "-"

            ret = sum(sum(float(r[k]) for k in returns) / len(returns) for r in blk) / len(blk)
            success = sum(r["outcome"] == args.success for r in blk) / len(blk)
            parts.append(f"{b * args.block // 1000}-{(b + 1) * args.block // 1000}k: return {ret:.2f} "
                         f"{args.success} {success:.2f} q_pi {mean('q_pi')} clone {mean('clone_fraction')}")
        print(run.rstrip("/").split("/")[-1], " | ".join(parts))


if __name__ == "__main__":
    main()
