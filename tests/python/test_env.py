"""FlockingEnv: PettingZoo's Parallel API, equality with spa-cli render, refusal of bad input."""

import json

import numpy as np
import pytest

import spa_marl
from conftest import render_json, run_cli

AGENTS = ["agent_0", "agent_1", "agent_2"]
ACT = 3  # the default action: polar_vector's (|F|, direction vector)


def random_actions(rng, agents=AGENTS):
    return {a: rng.uniform(-1, 1, ACT) for a in agents}


def test_parallel_api_shapes_and_keys():
    env = spa_marl.FlockingEnv()
    assert env.possible_agents == AGENTS and env.agents == []
    obs, infos = env.reset(seed=0)
    assert env.agents == AGENTS and env.num_agents == 3 and env.max_num_agents == 3
    assert set(obs) == set(infos) == set(AGENTS)
    space = env.observation_space("agent_1")
    assert space.shape == (15,) and space.dtype == np.float64  # 2 + 2*2 + 7 + 2
    # positions and velocities in [-1, 1], the seven rangefinder readings in [0, 1]
    np.testing.assert_array_equal(space.low, [-1] * 6 + [0] * 7 + [-1] * 2)
    assert np.all(space.high == 1)
    assert env.action_space("agent_0").shape == (ACT,)
    for a in AGENTS:
        assert obs[a].shape == (15,) and obs[a].dtype == np.float64
        assert space.contains(obs[a])
    assert infos["agent_0"] == {"outcome": "running", "t": 0, "seed": 0}
    with pytest.raises(KeyError, match="agent_9"):
        env.observation_space("agent_9")

    out = env.step(random_actions(np.random.default_rng(0)))
    assert len(out) == 5
    for d in out:
        assert set(d) == set(AGENTS)
    obs, rewards, terms, truncs, infos = out
    assert all(isinstance(rewards[a], float) for a in AGENTS)
    assert all(terms[a] is False and truncs[a] is False for a in AGENTS)
    info = infos["agent_2"]
    assert info["outcome"] == "running" and info["t"] == 1
    assert set(info["reward_terms"]) == set(spa_marl.REWARD_TERMS) == {"trans", "flock", "col", "cross", "step", "stab"}
    assert info["reward_terms"]["step"] == -1.0
    assert 0.0 <= info["force"] <= 0.5 + 1e-12  # F_max = mass * a_max = 0.5 units/step^2


def test_episode_ends_for_every_agent_and_then_refuses_to_step():
    env = spa_marl.FlockingEnv()
    env.reset(seed=4)
    still = {a: np.zeros(ACT) for a in AGENTS}
    steps = 0
    while env.agents:
        obs, rewards, terms, truncs, infos = env.step(still)
        steps += 1
    # zero force (|u0| = 0): nobody moves, the episode times out after T_episode steps
    assert steps == env.max_episode_steps == 100
    assert all(truncs.values()) and not any(terms.values())
    assert infos["agent_0"]["outcome"] == "timeout"
    with pytest.raises(RuntimeError, match="finished episode"):
        env.step(still)


def test_unseeded_resets_follow_the_constructor_seed():
    a, b = spa_marl.FlockingEnv(seed=10), spa_marl.FlockingEnv()
    a.reset()
    obs_a, _ = a.reset()  # the second unseeded reset: seed 11
    obs_b, _ = b.reset(seed=11)
    for agent in AGENTS:
        np.testing.assert_array_equal(obs_a[agent], obs_b[agent])


@pytest.mark.parametrize("seed", [3, 17])
def test_apf_trajectory_equals_spa_cli_render(cli, tmp_path, seed):
    """Positions, actions, rewards, reward terms and outcome, step by step, bit for bit."""
    trace = render_json(cli, tmp_path, "--policy", "apf", seed=seed)
    env, apf = spa_marl.FlockingEnv(), spa_marl.ApfPolicy()
    obs, _ = env.reset(seed=seed)
    n = 3
    np.testing.assert_array_equal(env.state()[: 2 * n].reshape(n, 2), np.array(trace["start_positions"]))
    for step in trace["steps"]:
        actions = apf.act(obs)
        np.testing.assert_array_equal(np.stack([actions[a] for a in AGENTS]), np.array(step["actions"]))
        obs, rewards, terms, truncs, infos = env.step(actions)
        state = env.state()
        np.testing.assert_array_equal(state[: 2 * n].reshape(n, 2), np.array(step["positions"]))
        np.testing.assert_array_equal(state[2 * n:].reshape(n, 2), np.array(step["velocities"]))
        np.testing.assert_array_equal([rewards[a] for a in AGENTS], step["rewards"])
        terms_row = [[infos[a]["reward_terms"][k] for k in trace["reward_term_names"]] for a in AGENTS]
        np.testing.assert_array_equal(terms_row, step["reward_terms"])
        assert infos["agent_0"]["outcome"] == step["outcome"]
        assert infos["agent_0"]["t"] == step["t"]
    assert env.agents == []
    assert infos["agent_0"]["outcome"] == trace["outcome"]


def snapshot(env):
    return env.state().copy()


@pytest.mark.parametrize("bad, error, message", [
    ({"agent_0": np.zeros(ACT - 1), "agent_1": np.zeros(ACT), "agent_2": np.zeros(ACT)}, ValueError, r"agent_0.*shape \(2,\).*expected \(3,\)"),
    ({"agent_0": np.zeros((1, ACT)), "agent_1": np.zeros(ACT), "agent_2": np.zeros(ACT)}, ValueError, r"shape \(1, 3\)"),
    ({"agent_0": np.zeros(ACT, dtype=np.int64), "agent_1": np.zeros(ACT), "agent_2": np.zeros(ACT)}, ValueError, "dtype int64"),
    ({"agent_0": np.array([0.1, np.nan, 0.0]), "agent_1": np.zeros(ACT), "agent_2": np.zeros(ACT)}, ValueError, r"agent_0.*\[1\] = nan.*finite"),
    ({"agent_0": np.zeros(ACT), "agent_1": np.array([np.inf, 0.0, 0.0]), "agent_2": np.zeros(ACT)}, ValueError, r"agent_1.*inf"),
    ({"agent_0": np.zeros(ACT), "agent_1": np.zeros(ACT)}, KeyError, "no entry for agent_2"),
    ({"agent_0": np.zeros(ACT), "agent_1": np.zeros(ACT), "agent_2": np.zeros(ACT), "agent_7": np.zeros(ACT)}, KeyError, "agent_7"),
    ({"agent_0": "up", "agent_1": np.zeros(ACT), "agent_2": np.zeros(ACT)}, ValueError, "agent_0"),
    ([np.zeros(ACT)] * 3, TypeError, "dict"),
])
def test_bad_actions_raise_and_change_nothing(bad, error, message):
    env, ref = spa_marl.FlockingEnv(), spa_marl.FlockingEnv()
    rng = np.random.default_rng(5)
    env.reset(seed=8)
    ref.reset(seed=8)
    first = random_actions(rng)
    env.step(first)
    ref.step(first)
    before = snapshot(env)
    with pytest.raises(error, match=message):
        env.step(bad)
    np.testing.assert_array_equal(snapshot(env), before)
    assert env.agents == AGENTS
    good = random_actions(rng)
    got, want = env.step(good), ref.step(good)
    assert got[1] == want[1] and got[4] == want[4]
    for a in AGENTS:
        np.testing.assert_array_equal(got[0][a], want[0][a])


def test_lists_and_float32_actions_are_accepted():
    env, ref = spa_marl.FlockingEnv(), spa_marl.FlockingEnv()
    env.reset(seed=2)
    ref.reset(seed=2)
    got = env.step({a: [0.25, -0.5, 0.75] for a in AGENTS})
    want = ref.step({a: np.array([0.25, -0.5, 0.75], dtype=np.float32) for a in AGENTS})
    assert got[1] == want[1]


def test_step_before_reset_raises():
    with pytest.raises(RuntimeError, match="reset"):
        spa_marl.FlockingEnv().step({a: np.zeros(ACT) for a in AGENTS})


def test_config_forms(tmp_path):
    env = spa_marl.FlockingEnv(num_obstacles=4, num_rays=5)
    assert env.observation_space("agent_0").shape == (2 + 4 + 5 + 2,)
    doc = {"env": {"num_rays": 3}}
    path = tmp_path / "c.json"
    path.write_text(json.dumps(doc))
    for config in (doc, str(path), path):
        assert spa_marl.FlockingEnv(config).observation_space("agent_0").shape == (11,)
    # the keyword wins over the document, as --set wins over --config
    assert spa_marl.FlockingEnv(doc, num_rays=4).observation_space("agent_0").shape == (12,)
    assert spa_marl.FlockingEnv(**{"env.num_agents": 4}).possible_agents[-1] == "agent_3"
    literal = spa_marl.FlockingEnv(preset="literal")
    assert json.loads(literal.config.json())["env"]["action_mode"] == "polar"
    assert json.loads(spa_marl.FlockingEnv().config.json())["env"]["action_mode"] == "polar_vector"
    # the lengths that follow n: "auto" as given, their values resolved (beyond 24 agents the
    # arena grows like sqrt(n / 24))
    swarm = spa_marl.make_config(num_agents=48)
    assert json.loads(swarm.json())["env"]["map_size"] == "auto"
    resolved = json.loads(swarm.resolved_json())["env"]
    assert resolved["map_size"] == pytest.approx(36 * 2 ** 0.5)
    assert resolved["arrival_distance"] == pytest.approx(24 * 2 ** 0.5)
    assert json.loads(spa_marl.make_config().resolved_json())["env"]["map_size"] == 36.0


@pytest.mark.parametrize("kwargs, error, message", [
    ({"num_obstacle": 5}, KeyError, "num_obstacle"),
    ({"config": {"env": {"num_obstacle": 5}}}, KeyError, "env.num_obstacle"),
    ({"config": {"environment": {}}}, KeyError, "environment"),
    ({"arrival_distance": 2.0}, KeyError, "ambiguous.*apf.arrival_distance.*env.arrival_distance"),
    ({"num_obstacles": -1}, ValueError, "env.num_obstacles = -1"),
    ({"agent_radius": -0.5}, ValueError, "env.agent_radius"),
    ({"num_obstacles": 2.5}, ValueError, "env.num_obstacles = 2.5"),
    ({"max_speed": float("nan")}, ValueError, "env.max_speed = nan"),
    ({"action_mode": "spherical"}, ValueError, "env.action_mode.*cartesian"),
    ({"preset": "loose"}, ValueError, "preset.*literal"),
    ({"config": "/nonexistent/c.json"}, ValueError, "/nonexistent/c.json"),
])
def test_bad_config_raises_naming_the_field(kwargs, error, message):
    with pytest.raises(error, match=message):
        spa_marl.FlockingEnv(**kwargs)


def test_bad_seed_raises():
    with pytest.raises(ValueError, match="seed = -1"):
        spa_marl.FlockingEnv().reset(seed=-1)


def test_three_component_actions_of_polar_vector(cli, tmp_path):
    # env.action_mode = polar_vector: (thrust, direction x, direction y) in every API
    env = spa_marl.FlockingEnv(action_mode="polar_vector")
    assert env.action_space("agent_0").shape == (3,)
    obs, _ = env.reset(seed=4)
    apf = spa_marl.ApfPolicy(action_mode="polar_vector")
    actions = apf.act(obs)
    assert all(np.asarray(actions[a]).shape == (3,) for a in AGENTS)
    got = env.step(actions)
    ref = spa_marl.FlockingEnv(action_mode="polar_vector")
    ref.reset(seed=4)
    want = ref.step({a: np.asarray(actions[a], dtype=np.float32).tolist() for a in AGENTS})
    assert got[1].keys() == want[1].keys()
    with pytest.raises(ValueError, match="shape"):
        env.step({a: np.zeros(2) for a in AGENTS})
    vec = spa_marl.FlockingVecEnv(2, action_mode="polar_vector")
    vec.reset(seed=1)
    assert vec.single_action_space.shape == (3, 3)
    vec.step(np.zeros((2, 3, 3), dtype=np.float32))
    # a callable policy of three components, and APF's own: evaluate equals spa-cli's
    result = spa_marl.evaluate("apf", episodes=20, action_mode="polar_vector")
    out = tmp_path / "apf"
    run_cli(cli, "evaluate", "--policy", "apf", "--episodes", "20", "--set", "env.action_mode=polar_vector",
            "--out", str(out))
    assert result["metrics"] == json.loads((out / "metrics.json").read_text())["metrics"]
    still = spa_marl.evaluate(lambda o: np.zeros((3, 3)), episodes=2, action_mode="polar_vector")
    assert still["metrics"]["success_rate"]["mean"] == 0.0
