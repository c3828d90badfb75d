"""Policies and evaluate(): identical to spa-cli evaluate / render for APF and for a trained run."""

import json
import os

import numpy as np
import pytest

import spa_marl
from conftest import render_json, run_cli

AGENTS = ["agent_0", "agent_1", "agent_2"]
ACT = 3  # the default action: polar_vector's (|F|, direction vector)


def cli_metrics(cli, tmp_path, *args):
    out = tmp_path / "eval"
    run_cli(cli, "evaluate", *args, "--out", str(out), "--force")
    return json.loads((out / "metrics.json").read_text())["metrics"]


def test_apf_acts_on_one_env_a_batch_and_a_dict():
    env = spa_marl.FlockingEnv()
    apf = spa_marl.ApfPolicy()
    obs, _ = env.reset(seed=1)
    stacked = np.stack([obs[a] for a in AGENTS])
    one = apf.act(stacked)
    assert one.shape == (3, ACT)
    batch = apf.act(np.stack([stacked, stacked * 0.5]))
    assert batch.shape == (2, 3, ACT)
    np.testing.assert_array_equal(batch[0], one)
    as_dict = apf(obs)
    np.testing.assert_array_equal(np.stack([as_dict[a] for a in AGENTS]), one)
    with pytest.raises(ValueError, match=r"shape \(3, 14\)"):
        apf.act(np.zeros((3, 14)))
    with pytest.raises(ValueError, match="finite"):
        apf.act(np.full((3, 15), np.nan))
    with pytest.raises(ValueError, match="dtype"):
        apf.act(np.zeros((3, 15), dtype=np.int64))


def test_evaluate_apf_equals_spa_cli(cli, tmp_path):
    got = spa_marl.evaluate("apf", episodes=300, threads=2)
    assert got["metrics"] == cli_metrics(cli, tmp_path, "--policy", "apf", "--episodes", "300")
    assert set(got["metrics"]) == {"success_rate", "collision_rate", "crossing_rate", "reward",
                                   "flock_distance", "time_steps", "force", "episodes"}
    assert got["metrics"]["episodes"] == 300
    # thread count, the policy object and a Python callable give the same numbers
    apf = spa_marl.ApfPolicy()
    assert spa_marl.evaluate(apf, episodes=300, threads=1)["metrics"] == got["metrics"]
    assert spa_marl.evaluate(lambda o: apf.act(o), episodes=300)["metrics"] == got["metrics"]


def test_evaluate_with_overrides_equals_spa_cli(cli, tmp_path):
    got = spa_marl.evaluate("still", episodes=50, seed_base=7, num_obstacles=4)
    want = cli_metrics(cli, tmp_path, "--policy", "still", "--episodes", "50", "--seed-base", "7",
                       "--set", "env.num_obstacles=4")
    assert got["metrics"] == want
    res = spa_marl.evaluate("crash", episodes=20, return_episodes=True)
    ep = res["episodes"]
    assert len(ep["seed"]) == 20 and ep["seed"][0] == 1_000_000_000
    assert res["metrics"]["collision_rate"]["mean"] == pytest.approx(np.mean(ep["outcome"] == 2))


@pytest.mark.parametrize("name", ["boids", "olfati-saber"])
def test_other_priors_equal_spa_cli(cli, tmp_path, name):
    got = spa_marl.evaluate(name, episodes=100)
    assert got["metrics"] == cli_metrics(cli, tmp_path, "--policy", name, "--episodes", "100")
    policy = spa_marl.BuiltinPolicy(name, w_seek=0.7) if name == "boids" else spa_marl.BuiltinPolicy(name)
    assert policy.name == name
    assert policy.act(np.zeros((3, 15))).shape == (3, ACT)


def test_evaluate_refuses_bad_arguments():
    with pytest.raises(ValueError, match="eval.episodes = 0"):
        spa_marl.evaluate("apf", episodes=0)
    with pytest.raises(ValueError, match="policy = best"):
        spa_marl.evaluate("best")
    with pytest.raises(TypeError, match="policy"):
        spa_marl.evaluate(42)
    with pytest.raises(ValueError, match="shape"):
        spa_marl.evaluate(lambda o: np.zeros(2), episodes=2)
    with pytest.raises(ZeroDivisionError):
        spa_marl.evaluate(lambda o: 1 / 0, episodes=2)


def test_trained_policy_equals_spa_cli(cli, tmp_path, trained_run):
    policy = spa_marl.load_policy(trained_run)
    trace = render_json(cli, tmp_path, "--run", str(trained_run), seed=5)
    env = spa_marl.FlockingEnv(json.loads(policy.config.json()))
    obs, _ = env.reset(seed=5)
    for step in trace["steps"]:
        actions = policy(obs)
        np.testing.assert_array_equal(np.stack([actions[a] for a in AGENTS]), np.array(step["actions"]))
        obs, rewards, *_ = env.step(actions)
        np.testing.assert_array_equal([rewards[a] for a in AGENTS], step["rewards"])
    got = spa_marl.evaluate(policy, episodes=200)
    assert got["metrics"] == cli_metrics(cli, tmp_path, "--run", str(trained_run), "--episodes", "200")


def test_trained_policy_as_torch_module(trained_run):
    torch = pytest.importorskip("torch", reason="Python PyTorch (python3-torch) is not installed")
    policy = spa_marl.load_policy(trained_run)
    module = policy.to_torch()
    assert isinstance(module, torch.nn.Module)
    obs = np.random.default_rng(0).uniform(-1, 1, (64, 3, 15))
    with torch.no_grad():
        got = module(torch.from_numpy(obs).float()).numpy()
    np.testing.assert_allclose(got, policy.act(obs), rtol=0, atol=1e-6)


def test_spa_cli_export_loads_as_the_same_module(cli, tmp_path, trained_run):
    if os.environ.get("SPA_CLI_HAS_TORCH") != "1":
        pytest.skip("this spa-cli has no LibTorch (SPA_WITH_TORCH=OFF): it writes no torch.load file")
    pytest.importorskip("torch", reason="Python PyTorch (python3-torch) is not installed")
    import torch
    from spa_marl.torch_actor import FlockActor
    out = tmp_path / "actor.pt"
    run_cli(cli, "export", "--run", str(trained_run), "--out", str(out))
    module = FlockActor.load(out)
    policy = spa_marl.load_policy(trained_run)
    obs = np.random.default_rng(1).uniform(-1, 1, (32, 3, 15))
    with torch.no_grad():
        got = module(torch.from_numpy(obs).float()).numpy()
    np.testing.assert_allclose(got, policy.act(obs), rtol=0, atol=1e-6)
    reference = policy.to_torch().state_dict()
    for key, value in module.state_dict().items():
        assert torch.equal(value, reference[key]), key
    bad = tmp_path / "other.pt"
    torch.save({"format": "something else"}, bad)
    with pytest.raises(ValueError, match="not an actor file"):
        FlockActor.load(bad)


def test_load_policy_refuses_bad_paths(tmp_path, trained_run):
    with pytest.raises(ValueError, match="not a run directory"):
        spa_marl.load_policy(tmp_path)
    with pytest.raises(ValueError, match="checkpoint = 'nope.ckpt'"):
        spa_marl.load_policy(trained_run, checkpoint="nope.ckpt")
    bad = tmp_path / "bad.ckpt"
    bad.write_bytes(b"not a checkpoint")
    with pytest.raises(ValueError, match="bad.ckpt"):
        spa_marl.load_policy(trained_run, checkpoint=str(bad))
    with pytest.raises(ValueError, match="agents"):
        spa_marl.load_policy(trained_run, num_agents=4)  # actors for 3 agents, env of 4


def test_load_policy_refuses_hostile_paths(tmp_path, trained_run):
    # a NUL would cut the path short at the file system; an empty path would mean the cwd
    for hostile in ("", "runs\0/x", str(trained_run) + "\0"):
        with pytest.raises(ValueError, match="expected a path to a run directory"):
            spa_marl.load_policy(hostile)
    with pytest.raises(ValueError, match="expected a file name or a path"):
        spa_marl.load_policy(trained_run, checkpoint="latest\0.ckpt")
    # resolved once: a path through a link reads the run it points at, and says which
    link = tmp_path / "link"
    link.symlink_to(trained_run)
    assert spa_marl.load_policy(link).run_dir == os.path.realpath(trained_run)


def test_a_shared_actor_flies_another_n(cli, tmp_path, set_run):
    # trained at n = 4; loaded with num_agents=6, the lengths that followed n follow 6 (d_arr = 6,
    # th_f = 3), as spa-cli evaluate --run has them, and the metrics are spa-cli's
    policy = spa_marl.load_policy(set_run, num_agents=6)
    env_section = json.loads(policy.config.resolved_json())["env"]
    assert env_section["num_agents"] == 6
    assert env_section["arrival_distance"] == 6.0 and env_section["flock_threshold"] == 3.0
    obs = spa_marl.FlockingEnv(policy.config).reset(seed=1)[0]
    actions = policy.act(obs)
    assert len(actions) == 6
    got = spa_marl.evaluate(policy, episodes=50)
    assert got["metrics"] == cli_metrics(cli, tmp_path, "--run", str(set_run), "--episodes", "50",
                                         "--set", "env.num_agents=6")


def test_a_shared_actor_as_torch_module_acts_for_every_agent(cli, tmp_path, set_run):
    # one network for all: to_torch() and the exported file apply it to each agent's row, at the
    # trained n and at another, as the native actor does (not only to the first agent's)
    torch = pytest.importorskip("torch", reason="Python PyTorch (python3-torch) is not installed")
    from spa_marl.torch_actor import FlockActor
    policy = spa_marl.load_policy(set_run)
    w = policy.weights()
    assert w["shared"] is True and w["num_agents"] == 1
    modules = [policy.to_torch()]
    if os.environ.get("SPA_CLI_HAS_TORCH") == "1":
        run_cli(cli, "export", "--run", str(set_run), "--out", str(tmp_path / "set.pt"))
        modules.append(FlockActor.load(tmp_path / "set.pt"))
    obs_dim = w["obs_dim"]
    for n in (4, 9):
        obs = np.random.default_rng(n).uniform(-1, 1, (16, n, obs_dim))
        want = spa_marl.load_policy(set_run, num_agents=n).act(obs)
        for module in modules:
            assert module.shared
            with torch.no_grad():
                got = module(torch.from_numpy(obs).float()).numpy()
            assert got.shape == (16, n, w["act_dim"])
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-6)
    # a per-agent module refuses a row count that is not its agents'
    per_agent = FlockActor(3, obs_dim, w["act_dim"], w["hidden"])
    with pytest.raises(ValueError, match=r"expected \[\.\.\., 3, obs_dim\]"):
        per_agent(torch.zeros(2, 5, obs_dim))
    with pytest.raises(ValueError, match="shared"):
        FlockActor(2, obs_dim, w["act_dim"], w["hidden"], shared=True)


def test_load_policy_names_the_config_file_of_a_bad_value(tmp_path, trained_run):
    import shutil
    run = tmp_path / "bad"
    shutil.copytree(trained_run, run)
    doc = json.loads((run / "config.json").read_text())
    doc["env"]["num_agents"] = 0
    (run / "config.json").write_text(json.dumps(doc))
    with pytest.raises(ValueError, match=r"bad/config.json': invalid env.num_agents = 0"):
        spa_marl.load_policy(run)


def test_load_policy_best_checkpoint(trained_run, set_run):
    # evaluated at 20 and 40 episodes, with only the final checkpoint (latest.ckpt) to hold one
    best = spa_marl.load_policy(trained_run, checkpoint="best")
    assert os.path.basename(best.checkpoint) == "latest.ckpt"
    assert best.config.json() == spa_marl.load_policy(trained_run).config.json()
    with pytest.raises(ValueError, match="invalid --checkpoint = best: the run has no periodic evaluations"):
        spa_marl.load_policy(set_run, checkpoint="best")  # train.eval_every = 0
