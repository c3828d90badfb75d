#!/usr/bin/env python3
"""The reward readings of SPEC 5 side by side: every policy evaluated under every reading.

Usage: scripts/readings.py SPA_CLI OUT_DIR [--set KEY=VALUE ...] LABEL=POLICY [LABEL=POLICY ...]
POLICY is a built-in policy (apf, still, crash) or comma-separated run directories (seeds of one
configuration: the table shows their mean and, for several, the standard error over them).
Each --set goes to the built-in policies' evaluations (e.g. env.action_mode=cartesian, the mode
of the committed table); a run keeps its own config.
Each is evaluated with `spa-cli evaluate` over the default 2 500 evaluation seeds under the
readings below (a run keeps its own action mode and everything else of its config.json); the
evaluations go to OUT_DIR/<label>/<reading>[/<run>]. Prints a Markdown table: success (the same
under every reading: the reward does not change what a policy does) and the mean return per
reading."""
import json
import math
import os
import subprocess
import sys

READINGS = [
    ("literal: px, every step", ["env.proximity_unit=px", "env.proximity_penalty=every_step"]),
    ("units, every step (default)", ["env.proximity_unit=units", "env.proximity_penalty=every_step"]),
    ("px, terminal only", ["env.proximity_unit=px", "env.proximity_penalty=terminal_only"]),
]


BUILT_IN = ("apf", "still", "crash")


def evaluate(cli, policy, sets, out, extra):
    cmd = [cli, "evaluate", "--out", out, "--force"]
    cmd += ["--policy", policy] if policy in BUILT_IN else ["--run", policy]
    for s in (extra if policy in BUILT_IN else []) + sets:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(os.path.join(out, "metrics.json")) as f:
        return json.load(f)["metrics"]


def mean_se(values):
    m = sum(values) / len(values)
    if len(values) < 2:
        return m, None
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / (len(values) - 1))
    return m, sd / math.sqrt(len(values))


def cell(values, digits):
    m, se = mean_se(values)
    return f"{m:.{digits}f}" + ("" if se is None else f" ± {se:.{digits}f}")


def main() -> int:
    args, extra = sys.argv[3:], []
    while len(args) >= 2 and args[0] == "--set":
        extra.append(args[1])
        args = args[2:]
    if len(sys.argv) < 3 or not args or any("=" not in a or a.startswith("--") for a in args + extra):
        print(__doc__, file=sys.stderr)
        return 2
    cli, out_dir = sys.argv[1], sys.argv[2]
    header = "| policy | success | " + " | ".join(f"return, {name}" for name, _ in READINGS) + " |"
    lines = [header, "|---|---|" + "---|" * len(READINGS)]
    for arg in args:
        label, spec = arg.split("=", 1)
        policies = [spec] if spec in BUILT_IN else spec.split(",")
        success, returns = [], []
        for k, (name, sets) in enumerate(READINGS):
            rewards = []
            for p in policies:
                sub = os.path.join(out_dir, label.replace(" ", "_"), str(k), os.path.basename(p.rstrip("/")))
                m = evaluate(cli, p, sets, sub, extra)
                rewards.append(m["reward"]["mean"])
                if k == 0:
                    success.append(m["success_rate"]["mean"])
            returns.append(cell(rewards, 3))
        lines.append(f"| {label} | {cell(success, 3)} | " + " | ".join(returns) + " |")
        print(lines[-1], file=sys.stderr)
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
