#!/usr/bin/env python3
"""Rebuilds run directories' periodic evaluations (metrics/eval.csv) from sweeps' results.json,
so that `spa-cli plot` draws the convergence figure of sweeps whose runs are not committed
(docs/results/*/results.json keep every run's curve).

Usage: scripts/curves_from_results.py --out DIR SWEEP_RESULTS_JSON...
Writes DIR/runs/<run>/metrics/eval.csv (the curve's columns, "episode" first) and a
DIR/runs/<run>/config.json holding only learner.algo and train.seed; then
`spa-cli plot DIR --out FIGS` (plot groups the runs by learner.algo)."""
import argparse
import csv
import json
import os

ap = argparse.ArgumentParser()
ap.add_argument("--out", required=True)
ap.add_argument("results", nargs="+")
args = ap.parse_args()
for path in args.results:
    with open(path) as f:
        runs = json.load(f)["runs"]
    for name, run in runs.items():
        curve = run["curve"]
        # eval.csv's own header names the first column "episode"
        cols = ["episodes"] + [c for c in curve if c != "episodes"]
        d = os.path.join(args.out, "runs", name)
        os.makedirs(os.path.join(d, "metrics"), exist_ok=True)
        with open(os.path.join(d, "metrics", "eval.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["episode"] + cols[1:])
            for row in zip(*(curve[c] for c in cols)):
                w.writerow(row)
        with open(os.path.join(d, "config.json"), "w") as f:
            json.dump({"learner": {"algo": run["algo"]}, "train": {"seed": run["seed"]}}, f)
        print(f"{d}: {len(curve['episodes'])} evaluations")
