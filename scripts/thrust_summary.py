#!/usr/bin/env python3
"""The thrust diagnostics of training runs, as CSV: per run, the mean |u0| of the deterministic
actor and the fraction of its outputs with |u0| > 0.99 (metrics/train.csv's thrust_abs_mean and
thrust_saturation), averaged over the episodes of each window.

Usage: scripts/thrust_summary.py LABEL=RUN_DIR [LABEL=RUN_DIR ...] [--windows 0-1999,29000-29999]"""
import csv
import sys


def main() -> int:
    args = sys.argv[1:]
    windows = [(0, 1999), (29000, 29999)]
    if "--windows" in args:
        i = args.index("--windows")
        windows = [tuple(int(x) for x in w.split("-")) for w in args[i + 1].split(",")]
        del args[i:i + 2]
    if not args or any("=" not in a for a in args):
        print(__doc__, file=sys.stderr)
        return 2
    header = ["run"]
    for lo, hi in windows:
        header += [f"thrust_abs_mean_{lo + 1}_{hi + 1}", f"thrust_saturation_{lo + 1}_{hi + 1}"]
    print(",".join(header))
    for arg in args:
        label, path = arg.split("=", 1)
        with open(f"{path}/metrics/train.csv") as f:
            rows = list(csv.DictReader(f))
        out = [label]
        for lo, hi in windows:
            w = [r for r in rows if lo <= int(r["episode"]) <= hi]
            if not w:
                print(f"{path}: no episodes in {lo}-{hi}", file=sys.stderr)
                return 1
            out += [f"{sum(float(r['thrust_abs_mean']) for r in w) / len(w):.4f}",
                    f"{sum(float(r['thrust_saturation']) for r in w) / len(w):.4f}"]
        print(",".join(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
