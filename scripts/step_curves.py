#!/usr/bin/env python3
"""Convergence against env steps and against wall time, for learners whose episodes do not
compare (the PPO family's rollouts beside the DDPG family's episodes).

    scripts/step_curves.py --out DIR --metric success_rate [--rate ALGO=STEPS_PER_S ...]
        [--algos a,b] [--reference LABEL=VALUE] SWEEP_RESULTS_JSON...

Reads each sweep's results.json (every run's periodic evaluations, with their env_steps),
interpolates each run's curve linearly onto a common grid of env steps (100 points from the
largest first evaluation to the smallest last one of the algorithm's runs), and pools each
algorithm over its runs: mean, min and max. Writes DIR/curves_env_steps.csv
(algo,env_steps,mean,min,max,runs), DIR/<metric>_env_steps.svg and, with a --rate for every
algorithm drawn, DIR/<metric>_wall.svg, whose x is env steps / that algorithm's training rate
(env steps per second on one core, measured apart: every learner here trains at a constant rate
once its updates begin). --reference draws a dashed horizontal line (the prior's value).
Standard library only.
"""
import argparse
import csv
import json
import os
import sys

COLOURS = {"spa-marl": "#d62728", "maddpg": "#1f77b4", "mappo": "#2ca02c", "ippo": "#ff7f0e",
           "spa-matd3": "#8c564b", "matd3": "#9467bd", "bc": "#7f7f7f"}
PALETTE = ["#17becf", "#e377c2", "#bcbd22", "#9467bd", "#8c564b"]


def interpolate(xs, ys, x):
    if x <= xs[0]:
        return ys[0]
    for k in range(1, len(xs)):
        if x <= xs[k]:
            t = (x - xs[k - 1]) / (xs[k] - xs[k - 1]) if xs[k] > xs[k - 1] else 1.0
            return ys[k - 1] + t * (ys[k] - ys[k - 1])
    return ys[-1]


def read_runs(paths, metric, keep):
    runs = {}
    for path in paths:
        with open(path) as f:
            doc = json.load(f)
        for label, run in doc["runs"].items():
            algo = run["algo"]
            if keep and algo not in keep:
                continue
            curve = run["curve"]
            if "env_steps" not in curve or metric not in curve:
                sys.exit(f"{path}: run {label} has no env_steps or {metric} in its curve")
            pts = sorted(zip(curve["env_steps"], curve[metric]))
            runs.setdefault(algo, []).append(([p[0] for p in pts], [p[1] for p in pts]))
    return runs


def pooled(runs, points=100):
    out = {}
    for algo, curves in runs.items():
        lo = max(c[0][0] for c in curves)
        hi = min(c[0][-1] for c in curves)
        grid = [lo + (hi - lo) * k / (points - 1) for k in range(points)]
        rows = []
        for x in grid:
            vals = [interpolate(xs, ys, x) for xs, ys in curves]
            rows.append((x, sum(vals) / len(vals), min(vals), max(vals), len(vals)))
        out[algo] = rows
    return out


def svg(curves, path, x_label, metric, x_scale, references):
    w, h, left, right, top, bottom = 620, 380, 64, 150, 20, 50
    xmax = max(r[0] * x_scale[a] for a, rows in curves.items() for r in rows)
    values = [v for rows in curves.values() for r in rows for v in (r[2], r[3])] + list(references.values())
    ymin, ymax = min(values), max(values)
    if metric.endswith("_rate"):
        ymin, ymax = 0.0, 1.0
    pad = (ymax - ymin) * 0.05 or 1.0
    ymin, ymax = ymin - (0 if metric.endswith("_rate") else pad), ymax + (0 if metric.endswith("_rate") else pad)
    x_of = lambda x: left + x / xmax * (w - left - right)
    y_of = lambda v: top + (ymax - v) / (ymax - ymin) * (h - top - bottom)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">',
           f'<rect width="{w}" height="{h}" fill="white"/>']
    for k in range(6):
        v = ymin + (ymax - ymin) * k / 5
        out.append(f'<line x1="{left}" x2="{w - right}" y1="{y_of(v):.1f}" y2="{y_of(v):.1f}" stroke="#e5e5e5"/>')
        out.append(f'<text x="{left - 8}" y="{y_of(v) + 4:.1f}" text-anchor="end">{v:.2f}</text>')
    for k in range(6):
        x = xmax * k / 5
        text = f"{x / 1e6:.1f}M" if x_label.startswith("env") else f"{x / 60:.0f}"
        out.append(f'<text x="{x_of(x):.1f}" y="{h - bottom + 18}" text-anchor="middle">{text}</text>')
    out.append(f'<text x="{(left + w - right) / 2}" y="{h - 10}" text-anchor="middle">{x_label}</text>')
    out.append(f'<text x="16" y="{(top + h - bottom) / 2}" text-anchor="middle" '
               f'transform="rotate(-90 16 {(top + h - bottom) / 2})">{metric.replace("_", " ")}</text>')
    k = 0
    for k, (algo, rows) in enumerate(curves.items()):
        colour = COLOURS.get(algo, PALETTE[k % len(PALETTE)])
        s = x_scale[algo]
        band = [f"{x_of(r[0] * s):.1f},{y_of(r[3]):.1f}" for r in rows] + \
               [f"{x_of(r[0] * s):.1f},{y_of(r[2]):.1f}" for r in reversed(rows)]
        out.append(f'<polygon points="{" ".join(band)}" fill="{colour}" fill-opacity="0.15" stroke="none"/>')
        line = " ".join(f"{x_of(r[0] * s):.1f},{y_of(r[1]):.1f}" for r in rows)
        out.append(f'<polyline points="{line}" fill="none" stroke="{colour}" stroke-width="2"/>')
        ly = top + 14 + 18 * k
        out.append(f'<line x1="{w - right + 12}" x2="{w - right + 32}" y1="{ly - 4}" y2="{ly - 4}" stroke="{colour}" stroke-width="2"/>')
        out.append(f'<text x="{w - right + 38}" y="{ly}">{algo} (n = {rows[0][4]})</text>')
    for j, (label, value) in enumerate(references.items()):
        out.append(f'<line x1="{left}" x2="{w - right}" y1="{y_of(value):.1f}" y2="{y_of(value):.1f}" '
                   f'stroke="#555555" stroke-dasharray="6,4"/>')
        ly = top + 14 + 18 * (k + 1 + j)
        out.append(f'<line x1="{w - right + 12}" x2="{w - right + 32}" y1="{ly - 4}" y2="{ly - 4}" stroke="#555555" stroke-dasharray="6,4"/>')
        out.append(f'<text x="{w - right + 38}" y="{ly}">{label}</text>')
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--metric", default="success_rate")
    ap.add_argument("--rate", action="append", default=[], help="ALGO=env steps per second on one core")
    ap.add_argument("--algos", help="comma-separated algorithms to keep, in the legend's order")
    ap.add_argument("--reference", action="append", default=[], help="LABEL=VALUE, a dashed line")
    ap.add_argument("results", nargs="+")
    args = ap.parse_args()
    keep = args.algos.split(",") if args.algos else None
    runs = read_runs(args.results, args.metric, keep)
    if keep:
        runs = {a: runs[a] for a in keep if a in runs}
    curves = pooled(runs)
    references = {}
    for r in args.reference:
        label, _, value = r.rpartition("=")
        references[label] = float(value)
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, f"{args.metric}_env_steps.csv"), "w", newline="") as f:
        wr = csv.writer(f)
        wr.writerow(["algo", "env_steps", "mean", "min", "max", "runs"])
        for algo, rows in curves.items():
            for x, mean, lo, hi, n in rows:
                wr.writerow([algo, round(x), f"{mean:.6g}", f"{lo:.6g}", f"{hi:.6g}", n])
    svg(curves, os.path.join(args.out, f"{args.metric}_env_steps.svg"), "env steps", args.metric,
        {a: 1.0 for a in curves}, references)
    rates = {}
    for r in args.rate:
        algo, _, value = r.partition("=")
        rates[algo] = float(value)
    if rates and all(a in rates for a in curves):
        svg(curves, os.path.join(args.out, f"{args.metric}_wall.svg"),
            "wall time, minutes on one core", args.metric, {a: 1.0 / rates[a] for a in curves}, references)
    elif rates:
        sys.exit("--rate must name every algorithm drawn: " + ", ".join(curves))


if __name__ == "__main__":
    main()
