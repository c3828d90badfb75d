#!/usr/bin/env python3
"""Tables a screen evaluated from snapshots: DIR/<variant>/<algo>-s<seed>/metrics.json (spa-cli
evaluate --run RUN --checkpoint CKPT --out ...) and DIR/<variant>/apf/metrics.json. Writes a CSV
with one row per run (variant, algo, seed, each metric's mean and standard error) to stdout, or
with --markdown the per-variant summary: success mean ± standard error over seeds, each seed,
collision, crossing, reward and force, and whether every seed is above the APF controller.

Usage: scripts/checkpoint_screen.py DIR [--markdown]"""
import json
import math
import pathlib
import re
import sys

METRICS = ["success_rate", "collision_rate", "crossing_rate", "reward", "flock_distance",
           "time_steps", "force"]


def mean_se(xs):
    m = sum(xs) / len(xs)
    if len(xs) < 2:
        return m, float("nan")
    var = sum((x - m) ** 2 for x in xs) / (len(xs) - 1)
    return m, math.sqrt(var / len(xs))


def main() -> int:
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    if len(args) != 1:
        print(__doc__, file=sys.stderr)
        return 2
    root = pathlib.Path(args[0])
    rows = []
    for f in sorted(root.glob("*/*/metrics.json")):
        variant, run = f.parent.parent.name, f.parent.name
        m = json.loads(f.read_text())["metrics"]
        hit = re.fullmatch(r"(.+)-s(\d+)", run)
        algo, seed = (hit.group(1), int(hit.group(2))) if hit else (run, "")
        rows.append((variant, algo, seed, m))
    if not rows:
        print(f"no DIR/<variant>/<run>/metrics.json under {root}", file=sys.stderr)
        return 2
    if "--markdown" not in sys.argv:
        print("variant,algo,seed," + ",".join(f"{k},{k}_se" for k in METRICS))
        for variant, algo, seed, m in rows:
            print(f"{variant},{algo},{seed}," +
                  ",".join(f"{m[k]['mean']:.10g},{m[k]['stderr']:.10g}" for k in METRICS))
        return 0
    print("| mapping | algorithm | success (mean ± s.e. over seeds) | per seed | every seed above APF | "
          "collision | crossing | reward | force |")
    print("|---|---|---|---|---|---|---|---|---|")
    variants = sorted({r[0] for r in rows})
    for v in variants:
        apf = next((r[3] for r in rows if r[0] == v and r[1] == "apf"), None)
        for algo in sorted({r[1] for r in rows if r[0] == v and r[1] != "apf"}):
            runs = sorted((r for r in rows if r[0] == v and r[1] == algo), key=lambda r: r[2])
            succ = [r[3]["success_rate"]["mean"] for r in runs]
            mu, se = mean_se(succ)
            above = "—" if apf is None else ("yes" if all(
                s > apf["success_rate"]["mean"] for s in succ) else "no")
            cols = [mean_se([r[3][k]["mean"] for r in runs])[0] for k in
                    ("collision_rate", "crossing_rate", "reward", "force")]
            print(f"| {v} | {algo} | {mu:.3f} ± {se:.3f} | {' / '.join(f'{s:.3f}' for s in succ)} | {above} "
                  f"| {cols[0]:.3f} | {cols[1]:.3f} | {cols[2]:.3f} | {cols[3]:.1f} |")
        if apf:
            print(f"| {v} | apf | {apf['success_rate']['mean']:.3f} ± {apf['success_rate']['stderr']:.3f} | | "
                  f"| {apf['collision_rate']['mean']:.3f} | {apf['crossing_rate']['mean']:.3f} "
                  f"| {apf['reward']['mean']:.3f} | {apf['force']['mean']:.1f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
