#!/usr/bin/env python3
"""Any env's sweeps as one Markdown table: every algorithm's mean ± standard error over seeds
(over episodes for the reference policy) of each metric, with the success metric per seed.

    scripts/sweep_table.py [--metrics a,b,...] [--per-seed METRIC] SWEEP_DIR...

Reads each sweep's aggregate.csv and results.json (spa-cli sweep); an algorithm in several
sweeps is listed once per sweep, labelled with the sweep's folder name. Standard library only.
"""
import argparse
import csv
import json
import os


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--metrics", help="comma-separated metrics (default: every metric of aggregate.csv)")
    ap.add_argument("--per-seed", help="the metric shown per seed (default: the first)")
    ap.add_argument("--label", action="store_true", help="label each row with its sweep's folder")
    ap.add_argument("sweeps", nargs="+")
    args = ap.parse_args()
    header_done = False
    for sweep in args.sweeps:
        with open(os.path.join(sweep, "aggregate.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
        metrics = args.metrics.split(",") if args.metrics else \
            [c for c in rows[0] if c not in ("algo", "runs", "se_over") and not c.endswith("_se")]
        per_seed = args.per_seed or metrics[0]
        runs = {}
        path = os.path.join(sweep, "results.json")
        if os.path.isfile(path):
            with open(path) as f:
                doc = json.load(f)
            for label, run in sorted(doc["runs"].items()):
                final = run.get("metrics") or run.get("final_eval") or {}
                value = final.get(per_seed, {})
                value = value.get("mean") if isinstance(value, dict) else value
                if value is not None:
                    runs.setdefault(run["algo"], []).append(value)
        if not header_done:
            print("| method | " + " | ".join(metrics) + f" | {per_seed} per seed |")
            print("|---|" + "---|" * (len(metrics) + 1))
            header_done = True
        for r in rows:
            name = r["algo"] + (f" ({os.path.basename(sweep.rstrip('/'))})" if args.label else "")
            cells = []
            for m in metrics:
                v, se = float(r[m]), float(r[m + "_se"])
                digits = 3 if abs(v) < 10 else 2
                cells.append(f"{v:.{digits}f} ± {se:.{digits}f}")
            seeds = " / ".join(f"{v:.3f}" for v in runs.get(r["algo"], []))
            print(f"| {name} | " + " | ".join(cells) + f" | {seeds} |")


if __name__ == "__main__":
    main()
