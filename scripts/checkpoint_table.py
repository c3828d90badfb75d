#!/usr/bin/env python3
"""Snapshots of a sweep's runs evaluated at several budgets, as one table: DIR/<algo>-s<seed>-<episodes>/
metrics.json (spa-cli evaluate --run RUN --checkpoint episode_<episodes>.ckpt --out ...). Per budget and
algorithm: each metric's mean +- standard error over seeds, each seed's success metric, and whether every
seed is above a reference policy's evaluation (--reference metrics.json) on the success and return metrics.
Metric names come from the files themselves (any env).

Usage: scripts/checkpoint_table.py DIR --success coverage_rate --return return [--reference R/metrics.json]"""
import argparse
import json
import math
import pathlib
import re
import sys


def mean_se(xs):
    m = sum(xs) / len(xs)
    se = math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1) / len(xs)) if len(xs) > 1 else float("nan")
    return m, se


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--success", default="success_rate")
    ap.add_argument("--return", dest="ret", default="reward")
    ap.add_argument("--reference", default="")
    a = ap.parse_args()
    rows = {}
    for f in sorted(pathlib.Path(a.dir).glob("*/metrics.json")):
        m = re.fullmatch(r"(.+)-s(\d+)-(\d+)", f.parent.name)
        if not m:
            continue
        metrics = {k: v["mean"] for k, v in json.loads(f.read_text())["metrics"].items() if isinstance(v, dict)}
        rows.setdefault((int(m.group(3)), m.group(1)), []).append((int(m.group(2)), metrics))
    ref = None
    if a.reference:
        ref = {k: v["mean"] for k, v in json.loads(pathlib.Path(a.reference).read_text())["metrics"].items()
               if isinstance(v, dict)}
    print(f"| episodes | algorithm | {a.success} | {a.ret} | each seed's {a.success} | every seed above the reference |")
    print("|---|---|---|---|---|---|")
    for (episodes, algo), seeds in sorted(rows.items()):
        seeds.sort()
        s = mean_se([x[a.success] for _, x in seeds])
        r = mean_se([x[a.ret] for _, x in seeds])
        each = " / ".join(f"{x[a.success]:.3f}" for _, x in seeds)
        above = "—"
        if ref:
            on_s = all(x[a.success] > ref[a.success] for _, x in seeds)
            on_r = all(x[a.ret] > ref[a.ret] for _, x in seeds)
            above = f"{a.success}: {'yes' if on_s else 'no'}, {a.ret}: {'yes' if on_r else 'no'}"
        budget = f"{episodes:,}".replace(",", " ")
        print(f"| {budget} | {algo} | {s[0]:.3f} ± {s[1]:.3f} | {r[0]:.2f} ± {r[1]:.2f} | {each} | {above} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
