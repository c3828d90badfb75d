#!/usr/bin/env python3
"""Per-window summary of training runs' metrics/train.csv: what an actor caught in the tanh trap
shows (docs/scaling.md, "The MADDPG seed that never learnt").

Usage: scripts/saturation_summary.py [--window 500] [--at 0,500,...] RUN_DIR...
Prints CSV: run, first episode of the window, mean length, outcome fractions, the mean |thrust|
output and the fraction of thrust outputs at |u0| > 0.99 (thrust_saturation), the actor's
gradient norm, Q_pi and Q_mu (train.csv's q_mu: logged with learner.log_q_mu), and the number
of episodes of the whole run whose mean Q_mu exceeds its mean Q_pi. Standard library only."""
import argparse
import csv
import os
import sys

ap = argparse.ArgumentParser()
ap.add_argument("--window", type=int, default=500)
ap.add_argument("--at", default="0,500,1000,2000,3000,5000,8000,12000,16000,20000,25000,29000")
ap.add_argument("runs", nargs="+")
args = ap.parse_args()
out = csv.writer(sys.stdout, lineterminator="\n")
out.writerow(["run", "from_episode", "length", "success", "collision", "crossing", "thrust_abs_mean",
              "thrust_saturation", "actor_grad_norm", "q_pi", "q_mu", "episodes_q_mu_above_q_pi"])
for run in args.runs:
    with open(os.path.join(run, "metrics", "train.csv"), newline="") as f:
        rows = list(csv.DictReader(f))

    def num(r, k):
        v = r.get(k, "")
        return None if v in ("", "nan") else float(v)

    above = sum(1 for r in rows if num(r, "q_mu") is not None and num(r, "q_pi") is not None
                and num(r, "q_mu") > num(r, "q_pi"))
    for lo in (int(x) for x in args.at.split(",")):
        w = rows[lo:lo + args.window]
        if not w:
            continue

        def mean(k):
            v = [num(r, k) for r in w if num(r, k) is not None]
            return f"{sum(v) / len(v):.4g}" if v else ""

        frac = lambda o: f"{sum(1 for r in w if r['outcome'] == o) / len(w):.3f}"
        out.writerow([os.path.basename(os.path.normpath(run)), lo, mean("length"), frac("success"),
                      frac("collision"), frac("crossing"), mean("thrust_abs_mean"), mean("thrust_saturation"),
                      mean("actor_grad_norm"), mean("q_pi"), mean("q_mu"), above])
