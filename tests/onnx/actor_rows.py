"""Observations and our actor's actions on them, for ort_compare.js and torch_compare.py.

Usage: actor_rows.py RUN_DIR OUT.json ROWS [num_agents]
Flies the run's trained actors (spa_marl.load_policy: the native runtime, the one spa-cli
evaluates with) in its own env from seeds 1, 2, ... until ROWS agent observations are collected,
and writes {"agents": n, "obs_dim", "act_dim", "observations": [[...]...], "actions": [[...]...],
"float32_error", "tolerance"}, rows grouped n at a time as the actors take them (row i of each
group is agent i's).

The tolerance an export must meet against our actions: 1e-6, or 2 x float32_error where float32
cannot give 1e-6 for this network. float32_error is the largest difference, over these rows,
between a float32 forward pass of the same weights with our tanh (spa::nn's rational
approximation, fast_tanh_kernel.hpp, restated below; summed in NumPy's order) and the float64
forward pass with the exact tanh. Our actor and an export (float32, the exact tanh, summed in
LibTorch's or ONNX Runtime's order) each lie about that far from the float64 result, so they
agree to about twice it and no closer. A well-conditioned actor (flocking's, any tiny run's) has
float32_error under 5e-7 and gets 1e-6; a trained mpe-spread MADDPG actor, whose later layers
amplify a last-bit change of its first, has several 1e-6 (docs/deploy.md, "How close").
"""
import json
import sys

import numpy as np
import spa_marl


def fma(a, b, c):
    # a * b is exact in float64 (24 + 24 bits); the sum rounds once more than a true fma
    return (np.float64(a) * np.float64(b) + np.float64(c)).astype(np.float32)


def our_tanh(x):
    """spa::nn's tanh (fast_tanh_kernel.hpp): Eigen's degree-13 / degree-6 rational function in
    float32, |error| < 3e-7 against tanh."""
    f = np.float32
    a = x.astype(f)
    x2 = a * a
    p = fma(x2, f(-2.76076847742355e-16), f(2.00018790482477e-13))
    for c in (-8.60467152213735e-11, 5.12229709037114e-08, 1.48572235717979e-05, 6.37261928875436e-04,
              4.89352455891786e-03):
        p = fma(x2, p, f(c))
    q = fma(x2, f(1.19825839466702e-06), f(1.18534705686654e-04))
    for c in (2.26843463243900e-03, 4.89352518554385e-03):
        q = fma(x2, q, f(c))
    m = np.abs(a)
    return np.where(m > f(7.90531110763549805), np.copysign(f(1), a), np.where(m < f(0.0004), a, a * p / q))


def forward(weights, obs, dtype, tanh):
    """The actors on obs [rows, n, obs_dim] in `dtype` throughout: tanh(x @ W + b) per layer."""
    h = obs.astype(dtype)
    for w, b in weights["layers"]:
        w, b = w.astype(dtype), b.astype(dtype)
        h = tanh(h @ w[0] + b[0] if weights["shared"] else np.einsum("tni,nio->tno", h, w) + b).astype(dtype)
    return h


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
grouped = np.asarray(observations[:keep], dtype=np.float32).reshape(-1, n, len(observations[0]))
weights = policy.weights()
float32_error = float(np.abs(forward(weights, grouped, np.float32, our_tanh) -
                             forward(weights, grouped, np.float64, np.tanh)).max())
tolerance = max(1e-6, 2 * float32_error)
json.dump({"agents": n, "obs_dim": len(observations[0]), "act_dim": len(actions[0]),
           "observations": observations[:keep], "actions": actions[:keep],
           "float32_error": float32_error, "tolerance": tolerance}, open(out, "w"))
print(f"{keep} rows of {n} agents; float32 forward's own error {float32_error:.3g}, tolerance {tolerance:.3g}")
