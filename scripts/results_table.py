#!/usr/bin/env python3
"""Prints a sweep's aggregate.csv (spa-cli sweep) as the Markdown table of docs/results.md.

Usage: scripts/results_table.py SWEEP_DIR
Each cell is mean ± standard error (over seeds for the learners, over episodes for APF)."""
import csv
import sys

METRICS = [("success_rate", "success", 3), ("collision_rate", "collision", 3),
           ("crossing_rate", "crossing", 3), ("reward", "reward", 2),
           ("flock_distance", "flock dist. (units)", 2), ("time_steps", "time steps", 1),
           ("force", "force", 1)]


def main() -> int:
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    with open(f"{sys.argv[1]}/aggregate.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    print("| algorithm | runs | " + " | ".join(label for _, label, _ in METRICS) + " |")
    print("|---|---|" + "---|" * len(METRICS))
    for r in rows:
        cells = [f"{float(r[k]):.{d}f} ± {float(r[k + '_se']):.{d}f}" for k, _, d in METRICS]
        print(f"| {r['algo']} | {r['runs']} ({r['se_over']}) | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
