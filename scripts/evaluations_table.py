#!/usr/bin/env python3
"""Evaluations at several n into one sweep-style aggregate.csv per n, for scaling_figure.py.

    scripts/evaluations_table.py --out DIR EVAL_ROOT

EVAL_ROOT holds `spa-cli evaluate` outputs (each a folder with metrics.json) named
`<label>-s<seed>-n<N>` (a run evaluated at n = N: the seeds of a label are pooled, mean and
standard error over seeds) or `<label>-n<N>` (one evaluation: its standard error over episodes).
Writes DIR/n<N>/aggregate.csv with the columns a sweep writes (algo, runs, se_over, each metric
and its _se), so that `scaling_figure.py --out FIG 3=DIR/n3 6=DIR/n6 ...` draws them. Standard
library only.
"""
import argparse
import csv
import json
import math
import os
import re
import sys

METRICS = ["success_rate", "collision_rate", "crossing_rate", "reward", "flock_distance",
           "time_steps", "force"]
NAME = re.compile(r"^(?P<label>.+?)(?:-s(?P<seed>\d+))?-n(?P<n>\d+)$")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("root")
    args = ap.parse_args()
    groups = {}  # (n, label) -> [(seed, metrics)]
    for name in sorted(os.listdir(args.root)):
        path = os.path.join(args.root, name, "metrics.json")
        m = NAME.match(name)
        if not m or not os.path.isfile(path):
            continue
        with open(path) as f:
            metrics = json.load(f)["metrics"]
        groups.setdefault((int(m["n"]), m["label"]), []).append((m["seed"], metrics))
    if not groups:
        sys.exit(f"{args.root}: no evaluation folders named <label>[-s<seed>]-n<N>")
    for n in sorted({n for n, _ in groups}):
        rows = []
        for (gn, label), evals in sorted(groups.items()):
            if gn != n:
                continue
            row = {"algo": label, "runs": len(evals)}
            seeded = evals[0][0] is not None
            row["se_over"] = "seeds" if seeded else "episodes"
            for metric in METRICS:
                values = [e[metric]["mean"] for _, e in evals]
                mean = sum(values) / len(values)
                if seeded and len(values) > 1:
                    var = sum((v - mean) ** 2 for v in values) / (len(values) - 1)
                    se = math.sqrt(var / len(values))
                else:
                    se = evals[0][1][metric]["stderr"]
                row[metric], row[metric + "_se"] = mean, se
            rows.append(row)
        out = os.path.join(args.out, f"n{n}")
        os.makedirs(out, exist_ok=True)
        with open(os.path.join(out, "aggregate.csv"), "w", newline="") as f:
            wr = csv.writer(f)
            wr.writerow(["algo", "runs", "se_over"] + [c for m in METRICS for c in (m, m + "_se")])
            for r in rows:
                wr.writerow([r["algo"], r["runs"], r["se_over"]] +
                            [r[c] for m in METRICS for c in (m, m + "_se")])


if __name__ == "__main__":
    main()
