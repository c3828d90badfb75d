"""MAPPO and IPPO runs load and evaluate in Python like every other run (the registry's PPO
family, docs/learners.md): load_policy flies the deterministic policy tanh(mu(o)) and equals
spa-cli evaluate on both envs; an agent-id actor loads as per-agent actors."""

import json

import numpy as np
import pytest

import spa_marl
from conftest import run_cli

PPO = ["--set", "ppo.num_envs=4", "--set", "ppo.rollout_steps=25", "--set", "ppo.epochs=2",
       "--set", "train.eval_every=0"]


def cli_metrics(cli, tmp_path, *args):
    out = tmp_path / "eval"
    run_cli(cli, "evaluate", *args, "--out", str(out), "--force")
    return json.loads((out / "metrics.json").read_text())["metrics"]


@pytest.mark.parametrize("env,algo", [("mpe-spread", "mappo"), ("flocking", "ippo")])
def test_a_ppo_run_evaluates_in_python_as_in_spa_cli(cli, tmp_path, env, algo):
    runs = tmp_path / "runs"
    run_cli(cli, "train", "--env", env, "--algo", algo, "--env-steps", "1000", "--name", "p",
            "--runs-dir", str(runs), *PPO)
    policy = spa_marl.load_policy(runs / "p")
    got = spa_marl.evaluate(policy, episodes=60)
    assert got["metrics"] == cli_metrics(cli, tmp_path, "--run", str(runs / "p"), "--episodes", "60")


def test_an_agent_id_actor_loads_as_per_agent_actors(cli, tmp_path):
    runs = tmp_path / "runs"
    run_cli(cli, "train", "--env", "mpe-spread", "--algo", "mappo", "--env-steps", "1000", "--name", "a",
            "--runs-dir", str(runs), *PPO, "--set", "ppo.agent_id=true")
    policy = spa_marl.load_policy(runs / "a")
    weights = policy.weights()
    assert weights["num_agents"] == 3
    obs = np.random.default_rng(0).uniform(-1, 1, (3, 18))
    actions = policy.act(obs)
    assert actions.shape == (3, 5)
    assert np.all(np.abs(actions) <= 1)
    # agents differ by their ids alone: the same observation gives each its own action
    same = np.repeat(obs[:1], 3, axis=0)
    per_agent = policy.act(same)
    assert not np.allclose(per_agent[0], per_agent[1])
