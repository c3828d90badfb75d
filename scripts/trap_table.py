#!/usr/bin/env python3
"""The standing-still trap over training, from runs' metrics/train.csv (spa-cli train): per window
of episodes, the deterministic actor's thrust saturation (|u0| > 0.99), its gradient norm, the
critic's Q of the actor's action (q_pi) and of the sub-optimal policy's action (q_mu, with
learner.log_q_mu = true), mean episode length and outcomes.

Usage: scripts/trap_table.py LABEL=RUN_DIR [LABEL=RUN_DIR ...] [--windows 0,500,1000,...]"""
import argparse
import csv
import math
import sys


def mean(vals):
    vals = [v for v in vals if not math.isnan(v)]
    return sum(vals) / len(vals) if vals else float("nan")


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--windows", default="0,500,1000,2000,5000,10000,20000,30000")
    a = ap.parse_args()
    edges = [int(x) for x in a.windows.split(",")]
    print("| run | episodes | thrust sat. | actor grad. norm | Q_π | Q_μ | Q_μ − Q_π | length | success / collision |")
    print("|---|---|---|---|---|---|---|---|---|")
    for spec in a.runs:
        label, _, run = spec.partition("=")
        if not run:
            print(__doc__, file=sys.stderr)
            return 2
        with open(f"{run}/metrics/train.csv", newline="") as f:
            rows = list(csv.DictReader(f))
        for lo, hi in zip(edges, edges[1:]):
            w = rows[lo:hi]
            if not w:
                continue
            col = lambda k: mean([float(r[k]) if r.get(k) not in (None, "") else float("nan") for r in w])
            q_pi, q_mu = col("q_pi"), col("q_mu")
            succ = sum(r["outcome"] == "success" for r in w) / len(w)
            coll = sum(r["outcome"] == "collision" for r in w) / len(w)
            print(f"| {label} | {lo + 1}–{hi} | {col('thrust_saturation'):.2f} | {col('actor_grad_norm'):.1e} | "
                  f"{q_pi:+.3f} | {q_mu:+.3f} | {q_mu - q_pi:+.3f} | {col('length'):.1f} | {succ:.2f} / {coll:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
