"""The torch exports of a run against our actor, on the rows of actor_rows.py.

Usage: torch_compare.py RUN_DIR ROWS.json ACTOR.pt [num_agents]
Both torch forms, spa_marl.torch_actor.FlockActor.load(ACTOR.pt) (spa-cli export --format torch)
and load_policy(RUN).to_torch(), take the observations [T, n, obs_dim] (T steps of n agents) and
must give [T, n, act_dim] within the rows' tolerance of our actions; a shared actor also takes
every row at once ([T * n, obs_dim]).
"""
import json
import sys

import numpy as np
import spa_marl
import torch
from spa_marl.torch_actor import FlockActor

run, rows_file, actor_file = sys.argv[1:4]
overrides = {"num_agents": int(sys.argv[4])} if len(sys.argv) > 4 else {}
d = json.load(open(rows_file))
n, tol = d["agents"], d["tolerance"]
obs = torch.tensor(d["observations"], dtype=torch.float32).reshape(-1, n, d["obs_dim"])
want = np.asarray(d["actions"]).reshape(-1, n, d["act_dim"])
failed = False
for label, module in (("FlockActor.load", FlockActor.load(actor_file)),
                      ("to_torch", spa_marl.load_policy(run, **overrides).to_torch())):
    inputs = [("steps", obs, want)]
    if module.shared:
        inputs.append(("all rows", obs.reshape(-1, d["obs_dim"]), want.reshape(-1, d["act_dim"])))
    for how, x, y in inputs:
        with torch.no_grad():
            got = module(x).double().numpy()
        if got.shape != y.shape:
            print(f"{label} ({how}): actions of shape {got.shape}, ours {y.shape}")
            failed = True
            continue
        worst = float(np.abs(got - y).max())
        print(f"{label} ({how}): {len(d['observations'])} observations of {n} agents, max |torch - ours| = "
              f"{worst:.3e} (tolerance {tol:.3g}, float32 error {d['float32_error']:.3g})")
        failed = failed or not worst <= tol
sys.exit(1 if failed else 0)
