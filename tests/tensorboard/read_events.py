#!/usr/bin/python3
"""Reads a run's TensorBoard event files with TensorBoard's own loader and checks them against the
run's CSVs: every train/<column> scalar is the mean of train.csv's finite values of that column
over its progress window, every eval/<metric> one eval.csv's value at its env steps, no (tag, step)
is written twice across the files, and the hparams summary parses with the plugin's own code.

Usage: read_events.py TENSORBOARD_SRC RUN_DIR PROGRESS_WINDOW
(TENSORBOARD_SRC: a tensorflow/tensorboard tree whose .proto files were compiled with protoc)
"""
import csv
import glob
import math
import os
import sys

src, run, window = sys.argv[1], sys.argv[2], int(sys.argv[3])
sys.path.insert(0, src)
from tensorboard.backend.event_processing import event_file_loader  # noqa: E402
from tensorboard.plugins.hparams import metadata as hparams_metadata  # noqa: E402
from tensorboard.util import tensor_util  # noqa: E402


def fail(msg):
    print(f"FAIL: {msg}")
    sys.exit(1)


files = sorted(glob.glob(os.path.join(run, "tb", "events.out.tfevents.*")))
if not files:
    fail(f"no event file in {run}/tb")
scalars, hparams = {}, None
for path in files:
    for ev in event_file_loader.EventFileLoader(path).Load():
        if not ev.HasField("summary"):
            continue
        for v in ev.summary.value:
            plugin = v.metadata.plugin_data.plugin_name
            if plugin == "hparams":
                hparams = hparams_metadata.parse_session_start_info_plugin_data(v.metadata.plugin_data.content)
                continue
            if plugin != "scalars":
                fail(f"{v.tag}: plugin {plugin!r}, expected scalars")
            value = float(tensor_util.make_ndarray(v.tensor))
            key = (v.tag, ev.step)
            if key in scalars:
                fail(f"{v.tag} at step {ev.step} written twice")
            scalars[key] = value

with open(os.path.join(run, "metrics", "train.csv")) as f:
    rows = list(csv.DictReader(f))
with open(os.path.join(run, "metrics", "eval.csv")) as f:
    evals = list(csv.DictReader(f))


def close(a, b):
    return math.isclose(a, b, rel_tol=2e-6, abs_tol=1e-6)


# the training windows: every `window` episodes, at the env steps the run had then
steps, total = [], 0
first = list(rows[0].keys())
returns = [c for c in first if c.startswith("return_")]
columns = first[first.index(returns[-1]) + 1:]
checked = 0
for end in range(window, len(rows) + 1, window):
    block = rows[end - window:end]
    # the env steps at the window's end: eval.csv has them only at evaluations, so take the
    # scalar's own step where the tag exists and check the episodes' values
    tagged = [s for (t, s) in scalars if t == "train/return"]
    if not tagged:
        fail("no train/return scalar")
    mean_return = sum(sum(float(r[c]) for c in returns) / len(returns) for r in block) / window
    candidates = [s for (t, s) in scalars if t == "train/return" and close(scalars[(t, s)], mean_return)]
    if not candidates:
        fail(f"no train/return of the window ending at episode {end} (mean {mean_return})")
    step = candidates[0]
    for c in columns:
        vals = [float(r[c]) for r in block if r[c] != "nan"]
        vals = [v for v in vals if math.isfinite(v)]
        if not vals:
            if ("train/" + c, step) in scalars:
                fail(f"train/{c} at {step} written though the window has no value")
            continue
        got = scalars.get(("train/" + c, step))
        if got is None or not close(got, sum(vals) / len(vals)):
            fail(f"train/{c} at step {step}: {got}, train.csv's window mean {sum(vals) / len(vals)}")
        checked += 1
for r in evals:
    step = int(r["env_steps"])
    for c, value in r.items():
        if c in ("episode", "env_steps", "updates", "iteration"):
            continue
        got = scalars.get(("eval/" + c, step))
        if got is None or not close(got, float(value)):
            fail(f"eval/{c} at step {step}: {got}, eval.csv's {value}")
        checked += 1
if hparams is None or "learner.algo" not in hparams.hparams:
    fail(f"no hparams session with learner.algo: {hparams}")
print(f"PASS: {len(files)} event file(s), {len(scalars)} scalars, {checked} checked against the CSVs, "
      f"hparams of {hparams.hparams['learner.algo'].string_value}")
