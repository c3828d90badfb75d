"""Policies from Python: the APF controller, every env's hand-written policies, trained actors
loaded from a spa-cli run directory (of any env), and the evaluator of each env's metrics (the
paper's seven for flocking)."""

import json
import os

import numpy as np

from . import _core
from ._config import config_dict, make_config


class _PolicyBase:
    """act(obs) for one env ([n, obs_dim] -> [n, act_dim]), a batch ([..., n, obs_dim] ->
    [..., n, act_dim]) or a PettingZoo dict ({agent: [obs_dim]} -> {agent: [act_dim]}).
    Deterministic."""

    def __init__(self, handle, config):
        self._handle = handle
        self.config = config

    @property
    def name(self):
        return self._handle.name

    def act(self, observations):
        if isinstance(observations, dict):
            agents = list(observations)
            if len(agents) != self._handle.num_agents:
                raise KeyError(f"observations has {len(agents)} agents: expected {self._handle.num_agents}")
            stacked = np.stack([np.asarray(observations[a]) for a in agents])
            actions = self._handle.act(stacked)
            return {a: actions[i] for i, a in enumerate(agents)}
        return self._handle.act(observations)

    __call__ = act


class ApfPolicy(_PolicyBase):
    """The paper's sub-optimal policy (SPEC 6), from the apf and env sections of `config`
    (same forms as FlockingEnv's)."""

    def __init__(self, config=None, preset=None, **overrides):
        cfg = make_config(config, preset=preset, **overrides)
        super().__init__(_core.builtin_policy("apf", cfg), cfg)


class BuiltinPolicy(_PolicyBase):
    """A hand-written policy by name, as `spa-cli evaluate --env ENV --policy NAME`. flocking
    (the default env): `apf`, `boids`, `olfati-saber` (the priors, docs/priors.md), `still`
    (zero thrust) or `crash` (full thrust at the nearest obstacle seen; these two are the
    reward's reference points); mpe-spread: `nearest-landmark`, `assignment`."""

    def __init__(self, name, config=None, preset=None, env=None, **overrides):
        cfg = make_config(config, preset=preset, env=env, **overrides)
        super().__init__(_core.builtin_policy(name, cfg), cfg)


class TrainedPolicy(_PolicyBase):
    """The deterministic actors of a checkpoint (see load_policy)."""

    def __init__(self, handle, config, run_dir, checkpoint):
        super().__init__(handle, config)
        self.run_dir = run_dir
        self.checkpoint = checkpoint

    def weights(self):
        """Shapes and per-layer parameters as NumPy arrays: {"num_agents", "obs_dim", "act_dim",
        "hidden", "shared", "layers": [(W [n, in, out], b [n, out]), ...]} with y = tanh(x @ W + b).
        shared (learner.network = set or attention): n is 1 and that one network acts for every
        agent."""
        w = self._handle.weights()
        n = w["num_agents"]
        widths = [w["obs_dim"], *w["hidden"], w["act_dim"]]
        flat, at, layers = w["params"], 0, []
        for k in range(len(widths) - 1):
            fan_in, fan_out = widths[k], widths[k + 1]
            weight = flat[at:at + n * fan_in * fan_out].reshape(n, fan_in, fan_out)
            at += n * fan_in * fan_out
            bias = flat[at:at + n * fan_out].reshape(n, fan_out)
            at += n * fan_out
            layers.append((weight, bias))
        return {"num_agents": n, "obs_dim": w["obs_dim"], "act_dim": w["act_dim"],
                "hidden": list(w["hidden"]), "shared": bool(w["shared"]), "layers": layers}

    def to_torch(self):
        """The actors as an ordinary torch.nn.Module (spa_marl.torch_actor.FlockActor)."""
        from .torch_actor import FlockActor
        return FlockActor.from_weights(self.weights())


def load_policy(run_dir, checkpoint="latest", config=None, **overrides):
    """The trained actors of a spa-cli run directory. `checkpoint`: "latest", "best" (the
    checkpoint whose periodic evaluation scored highest, as spa-cli's --checkpoint best; the
    chosen file is the policy's `checkpoint`), a file name in RUN/checkpoints or a path. The run's config.json is the base config (so the env is
    the one it was trained on); `config` and overrides go over it, as with spa-cli --run: a
    set-network run (one shared actor) loaded with `num_agents=N` flies N agents, its n-rules
    (d_arr, th_f, spawn radius, map) following N."""
    if not _core.has_learn:
        raise RuntimeError("this build of spa_marl has no learner (built without LibTorch)")
    run_dir = os.fspath(run_dir)
    if not isinstance(run_dir, str) or not run_dir or "\0" in run_dir:
        raise ValueError(f"run_dir = {run_dir!r}: expected a path to a run directory")
    # resolved once, so the config and the checkpoint are read from the same directory
    run_dir = os.path.realpath(run_dir)
    config_path = os.path.join(run_dir, "config.json")
    if not os.path.isfile(config_path):
        raise ValueError(f"run_dir = '{run_dir}': not a run directory (no config.json)")
    # the fields that followed n in the run follow an overridden num_agents (a shared actor flies
    # any n), as with spa-cli evaluate --run
    with open(config_path, encoding="utf-8") as f:
        text = f.read()
    try:
        base = _core.run_config(text)
    except ValueError as e:
        raise ValueError(f"'{config_path}': {e}") from None
    cfg = make_config(config, base=base, **overrides)
    path = run_dir
    if checkpoint == "best":
        checkpoint = _core.best_checkpoint(run_dir)["file"]
    if checkpoint != "latest":
        checkpoint = os.fspath(checkpoint)
        if not isinstance(checkpoint, str) or not checkpoint or "\0" in checkpoint:
            raise ValueError(f"invalid checkpoint = {checkpoint!r}: expected a file name or a path")
        in_run = os.path.join(run_dir, "checkpoints", checkpoint)
        path = in_run if os.path.exists(in_run) else os.fspath(checkpoint)
        if not os.path.exists(path):
            raise ValueError(f"invalid checkpoint = '{checkpoint}': no such file in {os.path.join(run_dir, 'checkpoints')}")
    return TrainedPolicy(_core.trained_policy(path, cfg), cfg, run_dir, checkpoint)


def evaluate(policy="apf", episodes=None, seed_base=None, threads=None, config=None, preset=None,
             return_episodes=False, env=None, **overrides):
    """The env's metrics (flocking: the paper's seven) over `episodes` seeded episodes (default
    eval.episodes = 2500, seeds eval.seed_base + k), exactly as `spa-cli evaluate` computes them.

    `policy`: a hand-written policy's name (BuiltinPolicy's: "apf", ... for flocking,
    "nearest-landmark", "assignment" for mpe-spread), a policy of this package (its config is the
    base, env included, as with `spa-cli evaluate --run`), or any callable obs [n, obs_dim] ->
    actions [n, act_dim] (run on one thread). `env`: the registry's env (default: the config's,
    else flocking). Returns {"metrics": {name: {"mean", "stderr"}}, "policy": name} like
    spa-cli's metrics.json, plus per-episode arrays under "episodes" when `return_episodes`
    (seed, outcome, length, return and the env's info columns, each reduced as the metrics
    reduce it)."""
    if isinstance(policy, str):
        cfg = make_config(config, preset=preset, env=env, **overrides)
        target, label = _core.builtin_policy(policy, cfg), policy
    elif isinstance(policy, _PolicyBase):
        cfg = make_config(config, preset=preset, base=policy.config, env=env, **overrides)
        target, label = policy._handle, policy.name
    elif callable(policy):
        cfg = make_config(config, preset=preset, env=env, **overrides)
        target, label = policy, getattr(policy, "__name__", "python")
    else:
        raise TypeError(f"policy: expected a name, a spa_marl policy or a callable, got {type(policy).__name__}")
    eval_patch = {}
    if episodes is not None:
        eval_patch["episodes"] = episodes
    if seed_base is not None:
        eval_patch["seed_base"] = seed_base
    if threads is not None:
        eval_patch["threads"] = threads
    if eval_patch:
        cfg = make_config({"eval": eval_patch}, base=cfg)
    metrics_json, per_episode = _core.evaluate(target, cfg)
    result = {"policy": label, "metrics": json.loads(metrics_json), "config": config_dict(cfg)}
    if return_episodes:
        result["episodes"] = per_episode
    return result
