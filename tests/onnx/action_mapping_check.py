"""Flies an env by the rule an ONNX export's metadata states, and checks that it moves as stated.

Usage: action_mapping_check.py MODEL.onnx
For mpe-spread: reads "the force is (aI - aJ, aK - aL)" and "a = (u + 1) / 2" from the model's
action_mapping, pushes agent 0 towards +x (then +y) by that rule alone (aI = 1, every other
component 0) and steps the env from a reset: its observed velocity (the self_vel slice, named
in observation_slices) must turn +x (then +y) and the other axis stay at its reset value. A
mapping written backwards (a deployed actor flying mirrored) fails here.
"""
import json
import re
import sys

import numpy as np
import onnx
import spa_marl

meta = {p.key: p.value for p in onnx.load(sys.argv[1]).metadata_props}
env_name, rule = meta["env_name"], meta["action_mapping"]
if env_name != "mpe-spread":
    sys.exit(f"no rule to check for env {env_name}")
assert "a = (u + 1) / 2" in rule, rule
m = re.search(r"force is \(a(\d) - a(\d), a(\d) - a(\d)\)", rule)
assert m, f"no force rule in: {rule}"
plus_x, minus_x, plus_y, minus_y = (int(g) for g in m.groups())
vel = next(s for s in json.loads(meta["observation_slices"]) if s["name"] == "self_vel")
config = json.loads(meta["env_config"])
env = spa_marl.make_env(env_name, config={"env_name": env_name, **config})
act_dim = env.action_space(env.possible_agents[0]).shape[0]

for axis, push in (("x", plus_x), ("y", plus_y)):
    obs, _ = env.reset(seed=1)
    agent = env.possible_agents[0]
    v0 = obs[agent][vel["offset"]:vel["offset"] + 2].copy()
    u = -np.ones(act_dim)  # a = 0: no force from any component
    u[push] = 1.0          # a = 1 on the component the rule adds to this axis
    rest = {a: -np.ones(act_dim) for a in env.possible_agents}
    obs, *_ = env.step({**rest, agent: u})
    dv = obs[agent][vel["offset"]:vel["offset"] + 2] - v0
    k = 0 if axis == "x" else 1
    assert dv[k] > 0 and abs(dv[1 - k]) < 1e-12, f"+{axis} by the metadata's rule (u[{push}] = 1) moved by {dv}"
    print(f"+{axis} by the metadata's rule (a{push} = 1): velocity change {dv}")
