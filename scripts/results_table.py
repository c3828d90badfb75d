#!/usr/bin/env python3
"""Prints a sweep's aggregate.csv (spa-cli sweep) as the Markdown table of docs/results.md.

Usage: scripts/results_table.py SWEEP_DIR [--runs]
Each cell is mean ± standard error (over seeds for the learners, over episodes for APF).
With --runs, one row per trained run instead (from results.json), with `thrust sat.`: the mean of
train.csv's thrust_saturation over the run's last 1 000 training episodes (for BC, of
the APF episodes it collected)."""
import csv
import json
import sys

METRICS = [("success_rate", "success", 3), ("collision_rate", "collision", 3),
           ("crossing_rate", "crossing", 3), ("reward", "reward", 2),
           ("flock_distance", "flock dist. (units)", 2), ("time_steps", "time steps", 1),
           ("force", "force", 1)]


def thrust_saturation(run_dir: str) -> str:
    try:
        with open(f"{run_dir}/metrics/train.csv", newline="") as f:
            vals = [float(r["thrust_saturation"]) for r in csv.DictReader(f)
                    if r.get("thrust_saturation") not in (None, "")]
    except FileNotFoundError:
        return ""
    tail = vals[-1000:]
    return f"{sum(tail) / len(tail):.2f}" if tail else ""


def per_run(sweep: str) -> int:
    with open(f"{sweep}/results.json") as f:
        r = json.load(f)
    print("| run | success | collision | crossing | reward | time steps | force | thrust sat. |")
    print("|---|---|---|---|---|---|---|---|")
    for name, run in r["runs"].items():
        m = run["metrics"]
        cells = [f"{m[k]['mean']:.{d}f}" for k, d in
                 (("success_rate", 3), ("collision_rate", 3), ("crossing_rate", 3),
                  ("reward", 2), ("time_steps", 1), ("force", 1))]
        sat = thrust_saturation(f"{sweep}/{run['dir']}")
        print(f"| {name} | " + " | ".join(cells) + f" | {sat} |")
    return 0


def main() -> int:
    if len(sys.argv) == 3 and sys.argv[2] == "--runs":
        return per_run(sys.argv[1])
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
