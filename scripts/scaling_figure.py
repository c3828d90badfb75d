#!/usr/bin/env python3
"""Success rate against the number of agents, from one `spa-cli sweep` directory per n.

    scripts/scaling_figure.py --out DIR [--algos a,b] 3=SWEEP_N3 6=SWEEP_N6 9=SWEEP_N9 12=SWEEP_N12

Reads each sweep's aggregate.csv (the algorithms pooled over seeds, APF over its episodes) and
writes DIR/scaling.csv (n, algo, runs, each metric and its standard error), DIR/scaling.svg (the
success rate of every algorithm against n, with +-1 standard error bars) and prints a Markdown
table. Standard library only (no matplotlib on the machines we run on).
"""
import argparse
import csv
import os
import sys

METRICS = ["success_rate", "collision_rate", "crossing_rate", "reward", "flock_distance",
           "time_steps", "force"]
COLOURS = {"apf": "#555555", "apf-k0": "#555555", "apf-k4": "#9467bd", "spa-marl": "#d62728",
           "maddpg": "#1f77b4",
           "spa-matd3": "#ff7f0e", "matd3": "#2ca02c",
           # the attention critic beside the set network (docs/scaling.md, "The attention critic")
           "attention": "#17becf", "set10k": "#e377c2", "set30k": "#d62728"}


def read_sweeps(pairs):
    rows = []
    for pair in pairs:
        n_text, _, path = pair.partition("=")
        if not path or not n_text.isdigit():
            sys.exit(f"bad argument {pair!r}: expected N=SWEEP_DIR")
        agg = os.path.join(path, "aggregate.csv")
        if not os.path.isfile(agg):
            sys.exit(f"{agg}: missing (has the sweep finished?)")
        with open(agg, newline="") as f:
            for r in csv.DictReader(f):
                r["n"] = int(n_text)
                rows.append(r)
    return rows


def svg(rows, path):
    w, h, left, right, top, bottom = 560, 360, 60, 130, 20, 50
    ns = sorted({r["n"] for r in rows})
    x_of = lambda n: left + (n - ns[0]) / max(1, ns[-1] - ns[0]) * (w - left - right)
    y_of = lambda v: top + (1 - v) * (h - top - bottom)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" '
           f'font-family="sans-serif" font-size="12">',
           f'<rect width="{w}" height="{h}" fill="white"/>']
    for k in range(6):
        v = k / 5
        out.append(f'<line x1="{left}" x2="{w - right}" y1="{y_of(v):.1f}" y2="{y_of(v):.1f}" '
                   f'stroke="#e5e5e5"/>')
        out.append(f'<text x="{left - 8}" y="{y_of(v) + 4:.1f}" text-anchor="end">{v:.1f}</text>')
    for n in ns:
        out.append(f'<text x="{x_of(n):.1f}" y="{h - bottom + 18}" text-anchor="middle">{n}</text>')
    out.append(f'<text x="{(left + w - right) / 2}" y="{h - 10}" text-anchor="middle">'
               f'number of agents n</text>')
    out.append(f'<text x="16" y="{(top + h - bottom) / 2}" text-anchor="middle" '
               f'transform="rotate(-90 16 {(top + h - bottom) / 2})">success rate</text>')
    algos = []
    for r in rows:
        if r["algo"] not in algos:
            algos.append(r["algo"])
    for k, algo in enumerate(algos):
        colour = COLOURS.get(algo, "#9467bd")
        pts = sorted((r["n"], float(r["success_rate"]), float(r["success_rate_se"]))
                     for r in rows if r["algo"] == algo)
        line = " ".join(f"{x_of(n):.1f},{y_of(v):.1f}" for n, v, _ in pts)
        out.append(f'<polyline points="{line}" fill="none" stroke="{colour}" stroke-width="2"/>')
        for n, v, se in pts:
            x = x_of(n)
            out.append(f'<line x1="{x:.1f}" x2="{x:.1f}" y1="{y_of(v - se):.1f}" '
                       f'y2="{y_of(v + se):.1f}" stroke="{colour}"/>')
            out.append(f'<circle cx="{x:.1f}" cy="{y_of(v):.1f}" r="3" fill="{colour}"/>')
        ly = top + 14 + 18 * k
        out.append(f'<line x1="{w - right + 12}" x2="{w - right + 32}" y1="{ly - 4}" y2="{ly - 4}" '
                   f'stroke="{colour}" stroke-width="2"/>')
        out.append(f'<text x="{w - right + 38}" y="{ly}">{algo}</text>')
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="directory for scaling.csv and scaling.svg")
    ap.add_argument("--algos", help="comma-separated algorithms to keep (default: every one)")
    ap.add_argument("sweeps", nargs="+", help="N=SWEEP_DIR, one per number of agents")
    args = ap.parse_args()
    rows = read_sweeps(args.sweeps)
    if args.algos:
        keep = args.algos.split(",")
        rows = [r for r in rows if r["algo"] in keep]
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "scaling.csv"), "w", newline="") as f:
        wr = csv.writer(f)
        wr.writerow(["n", "algo", "runs", "se_over"] +
                    [c for m in METRICS for c in (m, m + "_se")])
        for r in sorted(rows, key=lambda r: (r["n"], r["algo"])):
            wr.writerow([r["n"], r["algo"], r["runs"], r["se_over"]] +
                        [r[c] for m in METRICS for c in (m, m + "_se")])
    svg(rows, os.path.join(args.out, "scaling.svg"))
    print("| n | algo | success | collision | crossing | reward | flock dist. | steps | force |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in sorted(rows, key=lambda r: (r["n"], r["algo"] != "apf", r["algo"])):
        cells = [f'{float(r[m]):.3f} ± {float(r[m + "_se"]):.3f}' for m in METRICS[:4]]
        cells += [f'{float(r[m]):.2f}' for m in METRICS[4:]]
        print(f'| {r["n"]} | {r["algo"]} | ' + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
