"""Shared fixtures: the spa-cli binary of the same build (SPA_CLI, set by ctest) and small trained
runs (flocking's and mpe-spread's), made once per pytest process; assert_same, PettingZoo's notion
of equal outputs."""

import json
import os
import subprocess
import sys
import warnings

import numpy as np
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


@pytest.fixture(scope="session")
def spread_run(cli, tmp_path_factory):
    """An mpe-spread spa-marl run of 300 episodes (warm-up cut to 1000 transitions: ~1600 updates)."""
    root = tmp_path_factory.mktemp("spread_runs")
    run_cli(cli, "train", "--env", "mpe-spread", "--algo", "spa-marl", "--episodes", "300", "--name", "m",
            "--runs-dir", str(root), "--set", "eval.episodes=10", "--set", "learner.warmup_transitions=1000")
    return root / "m"


def assert_same(a, b):
    """Equal as PettingZoo's data_equivalence means it: same types, keys, dtypes and values."""
    assert type(a) is type(b)
    if isinstance(a, dict):
        assert list(a) == list(b)
        for k in a:
            assert_same(a[k], b[k])
    elif isinstance(a, (tuple, list)):
        assert len(a) == len(b)
        for x, y in zip(a, b):
            assert_same(x, y)
    elif isinstance(a, np.ndarray):
        assert a.dtype == b.dtype
        np.testing.assert_array_equal(a, b)
    else:
        assert a == b


def run_pettingzoo_tests(make, ignore=None):
    """PettingZoo's own parallel_api_test, api_test, state_test, parallel_seed_test and seed_test
    on envs of the Parallel API class `make`, with its warnings as errors (but those whose message
    matches `ignore`), then its MultiEpisodeParallelEnv over two episodes; returns that wrapper's
    step count. Skips where pettingzoo is not importable."""
    pettingzoo_test = pytest.importorskip("pettingzoo.test")
    from pettingzoo import ParallelEnv
    from pettingzoo.utils.conversions import parallel_to_aec
    from pettingzoo.utils.wrappers import MultiEpisodeParallelEnv

    assert isinstance(make(), ParallelEnv)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # PettingZoo reports most findings as warnings
        if ignore:
            warnings.filterwarnings("ignore", message=ignore)
        pettingzoo_test.parallel_api_test(make(), num_cycles=1000)
        pettingzoo_test.api_test(parallel_to_aec(make()), num_cycles=1000)
        pettingzoo_test.state_test(parallel_to_aec(make()), make())
        pettingzoo_test.parallel_seed_test(make)
        pettingzoo_test.seed_test(lambda: parallel_to_aec(make()))
    wrapped = MultiEpisodeParallelEnv(make(), num_episodes=2)
    wrapped.reset(seed=0)
    steps = 0
    while wrapped.agents:
        wrapped.step({a: wrapped.action_space(a).sample() for a in wrapped.agents})
        steps += 1
    return steps


def run_without_packages(code):
    """Runs `code` in a child that cannot import gymnasium or pettingzoo; it must print ok."""
    hide = "import sys; sys.modules['gymnasium'] = None; sys.modules['pettingzoo'] = None\n"
    proc = subprocess.run([sys.executable, "-c", hide + code], capture_output=True, text=True, env=dict(os.environ))
    assert proc.returncode == 0 and proc.stdout.strip() == "ok", proc.stderr
