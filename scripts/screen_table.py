#!/usr/bin/env python3
"""Prints several sweeps of the same algorithms (a screen of configuration variants) as one
Markdown table: per variant and algorithm, success mean ± standard error over seeds, each seed's
success, reward and force (spa-cli sweep's results.json).

Usage: scripts/screen_table.py LABEL=SWEEP_DIR [LABEL=SWEEP_DIR ...]"""
import json
import sys


def main() -> int:
    if len(sys.argv) < 2 or any("=" not in a for a in sys.argv[1:]):
        print(__doc__, file=sys.stderr)
        return 2
    print("| variant | algorithm | success (mean ± s.e. over seeds) | per seed | reward | force |")
    print("|---|---|---|---|---|---|")
    apf = None
    for arg in sys.argv[1:]:
        label, path = arg.split("=", 1)
        with open(f"{path}/results.json") as f:
            r = json.load(f)
        for algo in r["algos"]:
            if algo == "apf":
                apf = r["algorithms"]["apf"]["metrics"]
                continue
            a = r["algorithms"][algo]
            m = a["metrics"]
            seeds = " / ".join(f"{r['runs'][n]['metrics']['success_rate']['mean']:.3f}" for n in a["runs"])
            print(f"| {label} | {algo} | {m['success_rate']['mean']:.3f} ± {m['success_rate']['stderr']:.3f} "
                  f"| {seeds} | {m['reward']['mean']:.3f} ± {m['reward']['stderr']:.3f} "
                  f"| {m['force']['mean']:.1f} |")
    if apf:
        print(f"| (same reading) | apf | {apf['success_rate']['mean']:.3f} ± {apf['success_rate']['stderr']:.3f} "
              f"| | {apf['reward']['mean']:.3f} ± {apf['reward']['stderr']:.3f} | {apf['force']['mean']:.1f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
