#!/usr/bin/env python3
"""Joins sweeps' aggregate.csv into one table, keeping one reference-policy row (every sweep
evaluates it on the same seeds, so the rows must agree; they are checked).

Usage: scripts/combine_aggregates.py --out FILE [--order a,b,...] SWEEP_DIR_OR_AGGREGATE...
Rows keep the sweeps' order unless --order names the algorithms' order; then
scripts/results_table.py DIR prints DIR/aggregate.csv as docs/results.md's table."""
import argparse
import csv
import os

ap = argparse.ArgumentParser()
ap.add_argument("--out", required=True)
ap.add_argument("--order", default="")
ap.add_argument("inputs", nargs="+")
args = ap.parse_args()
header, rows, reference = None, {}, None
for path in args.inputs:
    if os.path.isdir(path):
        path = os.path.join(path, "aggregate.csv")
    with open(path, newline="") as f:
        r = csv.DictReader(f)
        if header is None:
            header = r.fieldnames
        elif r.fieldnames != header:
            raise SystemExit(f"{path}: columns differ from the first table's")
        for row in r:
            if row["se_over"] == "episodes":  # the reference policy, evaluated over episodes
                if reference is not None and reference != row:
                    raise SystemExit(f"{path}: its {row['algo']} row differs from an earlier one")
                reference = row
            elif row["algo"] in rows:
                raise SystemExit(f"{path}: {row['algo']} appears twice")
            else:
                rows[row["algo"]] = row
order = [a for a in args.order.split(",") if a] or list(rows)
missing = [a for a in order if a not in rows]
if missing:
    raise SystemExit(f"--order names {missing}, which no table has")
with open(args.out, "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=header, lineterminator="\n")
    w.writeheader()
    for a in order:
        w.writerow(rows[a])
    if reference:
        w.writerow(reference)
print(f"wrote {args.out}: {len(order)} algorithms" + (f" and {reference['algo']}" if reference else ""))
