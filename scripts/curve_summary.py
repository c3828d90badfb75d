#!/usr/bin/env python3
"""Convergence of a sweep in numbers (spa-cli sweep's results.json): per algorithm, the periodic
evaluations' success rate and reward, mean over seeds, at chosen episodes (each value the mean of
the evaluations within ±WINDOW episodes, to damp the 100-episode evaluations' noise), and, for a
pair of algorithms, at how many periodic evaluations the first has the higher seed-mean success.

Another env's sweep names its metrics: --success coverage_rate --return return (mpe-spread).

Usage: scripts/curve_summary.py SWEEP_DIR [--at 10000,25000,...] [--window 2000] [--ahead A,B]
       [--success NAME] [--return NAME]"""
import argparse
import json
import sys


def seed_mean_curve(r, algo, key):
    runs = r["algorithms"][algo]["runs"]
    curves = [r["runs"][n]["curve"] for n in runs]
    eps = curves[0]["episodes"]
    out = {}
    for k, e in enumerate(eps):
        vals = [c[key][k] for c in curves if k < len(c[key]) and c[key][k] is not None and c["episodes"][k] == e]
        if len(vals) == len(curves):
            out[e] = sum(vals) / len(vals)
    return out


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("sweep")
    ap.add_argument("--at", default="5000,10000,25000,50000,100000,150000,200000")
    ap.add_argument("--window", type=int, default=2000)
    ap.add_argument("--ahead", default="")
    ap.add_argument("--success", default="success_rate", help="the success metric's column")
    ap.add_argument("--return", dest="ret", default="reward", help="the return metric's column")
    a = ap.parse_args()
    with open(f"{a.sweep}/results.json") as f:
        r = json.load(f)
    at = [int(x) for x in a.at.split(",")]
    # the reference policy (apf, nearest-landmark, ...) has no runs, BC no periodic curve
    algos = [x for x in r["algos"] if r["algorithms"][x]["runs"] and x != "bc"]
    print("| algorithm | " + " | ".join(f"{e:,}".replace(",", " ") for e in at) + " |")
    print("|---|" + "---|" * len(at))
    for algo in algos:
        s = seed_mean_curve(r, algo, a.success)
        w = seed_mean_curve(r, algo, a.ret)
        cells = []
        for e in at:
            xs = [v for ep, v in s.items() if abs(ep - e) <= a.window]
            ws = [v for ep, v in w.items() if abs(ep - e) <= a.window]
            cells.append(f"{sum(xs) / len(xs):.2f} / {sum(ws) / len(ws):+.2f}" if xs else "—")
        print(f"| {algo} | " + " | ".join(cells) + " |")
    if a.ahead:
        x, y = a.ahead.split(",")
        for metric in (a.success, a.ret):
            sx, sy = seed_mean_curve(r, x, metric), seed_mean_curve(r, y, metric)
            common = sorted(set(sx) & set(sy))
            ahead = [e for e in common if sx[e] > sy[e]]
            behind = [e for e in common if sx[e] <= sy[e]]
            print(f"\n{x} ahead of {y} in seed-mean {metric} at {len(ahead)} of {len(common)} periodic evaluations"
                  + (f"; not at {', '.join(str(e) for e in behind[:12])}{' ...' if len(behind) > 12 else ''}"
                     if behind else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
