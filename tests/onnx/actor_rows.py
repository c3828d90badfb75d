"""Observations and our actor's actions on them, for ort_compare.js.

Usage: actor_rows.py RUN_DIR OUT.json ROWS [num_agents]
Flies the run's trained actors (spa_marl.load_policy: the native runtime, the one spa-cli
evaluates with) in its own env from seeds 1, 2, ... until ROWS agent observations are collected,
and writes {"agents": n, "obs_dim", "act_dim", "observations": [[...]...], "actions": [[...]...]},
rows grouped n at a time as the actors take them (row i of each group is agent i's).
"""
import json
import sys

import numpy as np
import spa_marl

run, out, rows = sys.argv[1], sys.argv[2], int(sys.argv[3])
overrides = {"num_agents": int(sys.argv[4])} if len(sys.argv) > 4 else {}
policy = spa_marl.load_policy(run, **overrides)
env = spa_marl.make_env(json.loads(policy.config.json()).get("env_name", "flocking"), config=policy.config)
observations, actions = [], []
seed = 1
while len(observations) < rows:
    obs, _ = env.reset(seed=seed)
    seed += 1
    while obs and len(observations) < rows:
        agents = list(obs)
        o = np.stack([obs[a] for a in agents])
        a = np.asarray(policy.act(o), dtype=np.float64)
        observations.extend(o.tolist())
        actions.extend(a.tolist())
        obs, _, term, trunc, _ = env.step({ag: a[i] for i, ag in enumerate(agents)})
        if any(term.values()) or any(trunc.values()):
            break
n = len(env.possible_agents)
# whole groups only
keep = len(observations) // n * n
json.dump({"agents": n, "obs_dim": len(observations[0]), "act_dim": len(actions[0]),
           "observations": observations[:keep], "actions": actions[:keep]}, open(out, "w"))
print(f"{keep} rows of {n} agents")
