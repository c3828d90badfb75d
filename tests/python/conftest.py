"""Shared fixtures: the spa-cli binary of the same build (SPA_CLI, set by ctest) and one small
trained run, made once per pytest process."""

import json
import os
import subprocess

import pytest


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("SPA_CLI")
    if not path or not os.path.exists(path):
        pytest.skip("SPA_CLI does not name the spa-cli binary (ctest sets it)")
    return path


def run_cli(cli, *args, cwd=None, expect=0):
    proc = subprocess.run([cli, *args], cwd=cwd, capture_output=True, text=True)
    assert proc.returncode == expect, f"spa-cli {' '.join(args)}: exit {proc.returncode}\n{proc.stderr}"
    return proc


@pytest.fixture(scope="session")
def trained_run(cli, tmp_path_factory):
    """A spa-marl run of 40 episodes (warm-up cut to 100 transitions, so the actors move)."""
    root = tmp_path_factory.mktemp("runs")
    run_cli(cli, "train", "--algo", "spa-marl", "--episodes", "40", "--name", "r", "--runs-dir",
            str(root), "--set", "learner.warmup_transitions=100", "--set", "train.eval_every=20",
            "--set", "train.eval_episodes=4")
    return root / "r"


@pytest.fixture(scope="session")
def set_run(cli, tmp_path_factory):
    """A set-network spa-marl run at n = 4 (each agent's 2 nearest): one shared actor."""
    root = tmp_path_factory.mktemp("set_runs")
    run_cli(cli, "train", "--algo", "spa-marl", "--episodes", "20", "--name", "s", "--runs-dir",
            str(root), "--set", "env.num_agents=4", "--set", "env.neighbours=2", "--set",
            "learner.network=set", "--set", "learner.warmup_transitions=60", "--set",
            "train.eval_every=0")
    return root / "s"


def render_json(cli, tmp_path, *policy_args, seed=3):
    out = tmp_path / f"trace-{seed}.json"
    run_cli(cli, "render", *policy_args, "--seed", str(seed), "--out", str(tmp_path / "ep.svg"),
            "--json", str(out), "--force")
    return json.loads(out.read_text())
