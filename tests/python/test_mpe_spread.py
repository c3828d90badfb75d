"""MpeSpreadEnv and MpeSpreadVecEnv: the registry's second env from Python, by class and through
make_env / make_vec_env. PettingZoo's Parallel API (checked here, and by PettingZoo's own tests
where it is importable), trajectories and metrics equal to spa-cli's (render --json, evaluate),
the vector env against single envs, and a trained mpe-spread run through load_policy."""

import copy
import json
import pickle

import numpy as np
import pytest

import spa_marl
from conftest import assert_same, run_cli, run_pettingzoo_tests, run_without_packages

AGENTS = ["agent_0", "agent_1", "agent_2"]
ACT, OBS = 5, 18  # MPE2's (no_action, left, right, down, up); 4 + 2 * 3 landmarks + 4 * 2 others
INFO_KEYS = {"outcome", "t", "collisions", "min_distance_sum", "reward_terms"}


def random_actions(rng, agents=AGENTS):
    return {a: rng.uniform(-1, 1, ACT) for a in agents}


def positions(obs):
    """Each agent's self_pos (observation slice 2:4), [n, 2]."""
    return np.stack([obs[a][2:4] for a in AGENTS])


def cli_metrics(cli, tmp_path, *args):
    out = tmp_path / "eval"
    run_cli(cli, "evaluate", "--env", "mpe-spread", *args, "--out", str(out), "--force")
    return json.loads((out / "metrics.json").read_text())["metrics"]


def render_trace(cli, tmp_path, *args, seed):
    out = tmp_path / f"trace-{seed}.json"
    run_cli(cli, "render", "--env", "mpe-spread", *args, "--seed", str(seed), "--out", str(tmp_path / "ep.svg"),
            "--json", str(out), "--force")
    return json.loads(out.read_text())


def play(env, policy, seed):
    """One episode of `policy` from `seed`: [(obs, rewards, terminations, truncations, infos), ...]."""
    obs, _ = env.reset(seed=seed)
    steps = []
    while env.agents:
        steps.append(env.step(policy(obs)))
        obs = steps[-1][0]
    return steps


# --- the registry by name -------------------------------------------------------------------

def test_every_registry_env_has_its_classes_and_the_factory_builds_them():
    assert spa_marl.env_names() == ["flocking", "mpe-spread"]
    assert set(spa_marl.envs.ENV_CLASSES) == set(spa_marl.env_names())
    env = spa_marl.make_env("mpe-spread", seed=3)
    assert type(env) is spa_marl.MpeSpreadEnv and str(env) == "spa_mpe_spread_v0"
    assert_same(env.reset(), spa_marl.MpeSpreadEnv().reset(seed=3))
    assert type(spa_marl.make_env("flocking", num_obstacles=2)) is spa_marl.FlockingEnv
    vec = spa_marl.make_vec_env("mpe-spread", 3, autoreset_mode="next_step")
    assert type(vec) is spa_marl.MpeSpreadVecEnv and vec.num_envs == 3
    assert vec.metadata["autoreset_mode"] == spa_marl.AutoresetMode.NEXT_STEP
    assert type(spa_marl.make_vec_env("flocking", 2)) is spa_marl.FlockingVecEnv
    with pytest.raises(ValueError, match="env = 'mpe'.*expected one of flocking, mpe-spread"):
        spa_marl.make_env("mpe")
    with pytest.raises(ValueError, match="env = 'spread'"):
        spa_marl.make_vec_env("spread", 2)


@pytest.mark.parametrize("kwargs, error, message", [
    ({"num_obstacles": 3}, KeyError, "'num_obstacles' of env mpe-spread: a field of env flocking"),
    ({"env.num_obstacles": 3}, KeyError, "'env.num_obstacles' of env mpe-spread: a field of env flocking"),
    ({"config": {"apf": {}}}, KeyError, r"section 'apf' of env mpe-spread.*\(apf is a section of env flocking\)"),
    ({"preset": "literal"}, ValueError, "preset = 'literal'"),
    ({"max_cycles": 0}, ValueError, "env.max_cycles = 0"),
    ({"config": spa_marl.make_config()}, ValueError, "env = 'mpe-spread'.*env_name = 'flocking'"),
])
def test_bad_config_raises_naming_the_field(kwargs, error, message):
    with pytest.raises(error, match=message):
        spa_marl.MpeSpreadEnv(**kwargs)


def test_config_forms_follow_the_spread_document():
    env = spa_marl.MpeSpreadEnv(num_agents=4, **{"env.max_cycles": 10})
    assert env.possible_agents == AGENTS + ["agent_3"]
    assert env.observation_space("agent_0").shape == (4 + 2 * 4 + 4 * 3,)
    assert env.max_episode_steps == 10
    assert json.loads(env.config.json())["env_name"] == "mpe-spread"
    assert json.loads(spa_marl.MpeSpreadEnv({"env": {"local_ratio": 0.25}}).config.json())["env"]["local_ratio"] == 0.25


# --- PettingZoo's Parallel API, as its tests check it ----------------------------------------

def test_parallel_api_outputs_and_reward_terms():
    env = spa_marl.MpeSpreadEnv()
    assert env.unwrapped is env and env.metadata["render_modes"] == ["human", "rgb_array"]
    assert env.outcomes == ("running", "covered", "uncovered") and env.reward_terms == ("global", "local")
    rng = np.random.default_rng(0)
    outcomes = set()
    for seed in range(8):
        obs, infos = env.reset(seed=seed, options={"options": 1})
        assert env.agents == AGENTS and infos["agent_1"] == {"outcome": "running", "t": 0, "seed": seed}
        for t in range(1, 26):
            assert all(env.observation_space(a).contains(obs[a]) and obs[a].dtype == np.float64 for a in AGENTS)
            obs, rewards, terms, truncs, infos = env.step(random_actions(rng))
            for d in (obs, rewards, terms, truncs, infos):
                assert list(d) == AGENTS
            for a in AGENTS:
                info = infos[a]
                assert set(info) == INFO_KEYS and info["t"] == t and isinstance(rewards[a], float)
                g, local = info["reward_terms"]["global"], info["reward_terms"]["local"]
                assert rewards[a] == g * 0.5 + local * 0.5  # local_ratio 0.5, as MPE2 mixes them
                assert info["min_distance_sum"] == -g and info["collisions"] == -local / 2
                assert terms[a] is False and truncs[a] is (t == 25)
            assert env.observation_space("agent_0") is env.observation_space("agent_0")
        assert env.agents == [] and infos["agent_0"]["outcome"] in {"covered", "uncovered"}
        outcomes.add(infos["agent_0"]["outcome"])
    assert outcomes == {"uncovered"}  # random actions cover nothing
    with pytest.raises(RuntimeError, match="finished episode"):
        env.step(random_actions(rng))


@pytest.mark.parametrize("bad, error, message", [
    ({"agent_0": np.zeros(3), "agent_1": np.zeros(ACT), "agent_2": np.zeros(ACT)}, ValueError,
     r"agent_0.*shape \(3,\).*expected \(5,\)"),
    ({"agent_0": np.array([0, 0, np.nan, 0, 0]), "agent_1": np.zeros(ACT), "agent_2": np.zeros(ACT)}, ValueError,
     r"agent_0.*\[2\] = nan"),
    ({"agent_0": np.zeros(ACT), "agent_1": np.zeros(ACT)}, KeyError, "no entry for agent_2"),
])
def test_bad_actions_raise_and_change_nothing(bad, error, message):
    env, ref = spa_marl.MpeSpreadEnv(), spa_marl.MpeSpreadEnv()
    env.reset(seed=1)
    ref.reset(seed=1)
    with pytest.raises(error, match=message):
        env.step(bad)
    good = random_actions(np.random.default_rng(2))
    assert_same(env.step(good), ref.step(good))


def test_state_is_mpe2s_concatenated_observations():
    env = spa_marl.MpeSpreadEnv()
    assert env.state_space.shape == (3 * OBS,)
    with pytest.raises(RuntimeError, match="before reset"):
        env.state()
    obs, _ = env.reset(seed=5)
    rng = np.random.default_rng(1)
    while True:
        state = env.state()
        np.testing.assert_array_equal(state, np.concatenate([obs[a] for a in AGENTS]))
        assert env.state_space.contains(state)
        if not env.agents:
            break
        obs, *_ = env.step(random_actions(rng))


def test_seeds_reproduce_and_unseeded_resets_count_on():
    env, ref = spa_marl.MpeSpreadEnv(seed=10), spa_marl.MpeSpreadEnv()
    env.reset()
    assert_same(env.reset(), ref.reset(seed=11))
    policy = spa_marl.BuiltinPolicy("nearest-landmark", env="mpe-spread")
    assert_same(play(env, policy, 4), play(ref, policy, 4))


@pytest.mark.parametrize("how", ["deepcopy", "pickle"])
def test_a_copy_continues_the_episode_bit_for_bit(how):
    env = spa_marl.MpeSpreadEnv(render_mode="rgb_array", seed=3)
    env.reset(seed=7)
    rng = np.random.default_rng(4)
    for _ in range(6):
        env.step(random_actions(rng))
    twin = copy.deepcopy(env) if how == "deepcopy" else pickle.loads(pickle.dumps(env))
    assert type(twin) is spa_marl.MpeSpreadEnv and twin._env is not env._env
    np.testing.assert_array_equal(twin.state(), env.state())
    np.testing.assert_array_equal(twin.render(), env.render())
    while env.agents:
        actions = random_actions(rng)
        assert_same(twin.step(actions), env.step(actions))
    assert twin.agents == []
    assert_same(twin.reset(), env.reset())


def mpe2_pixel(x, y, cam):
    """simple_env.py's draw(): the frame pixel (row, col) of world point (x, y)."""
    col = np.floor(x / cam * 700 / 2) * 0.9 + 350
    row = np.floor(-y / cam * 700 / 2) * 0.9 + 350
    return int(round(row)), int(round(col))


def test_rgb_array_draws_mpe2s_picture():
    env = spa_marl.MpeSpreadEnv(render_mode="rgb_array")
    with pytest.raises(RuntimeError, match="before reset"):
        env.render()
    obs, _ = env.reset(seed=2)
    frame = env.render()
    assert frame.shape == (700, 700, 3) and frame.dtype == np.uint8
    agents = positions(obs)
    landmarks = agents[0] + obs["agent_0"][4:10].reshape(3, 2)  # landmark minus self
    cam = np.abs(np.concatenate([agents, landmarks])).max()
    for x, y in landmarks:  # drawn last: their colour (0.25, 0.25, 0.25) * 200 at every centre
        assert tuple(frame[mpe2_pixel(x, y, cam)]) == (50, 50, 50)
    clear = 0
    for x, y in agents:  # (0.35, 0.35, 0.85) * 200 where no landmark lies on the centre
        if np.min(np.hypot(*(landmarks - (x, y)).T)) * 315 / cam > 0.05 * 350 + 2:
            assert tuple(frame[mpe2_pixel(x, y, cam)]) == (70, 70, 170)
            clear += 1
    assert clear >= 2
    assert {(255, 255, 255), (0, 0, 0)} <= {tuple(c) for c in frame.reshape(-1, 3)}  # background, borders
    env.step({a: np.array([-1, -1, 1, -1, 1.0]) for a in AGENTS})  # full force right and up
    env.step({a: np.array([-1, -1, 1, -1, 1.0]) for a in AGENTS})
    assert not np.array_equal(env.render(), frame)
    with pytest.warns(UserWarning, match="render_mode"):
        spa_marl.MpeSpreadEnv().render()


# --- equal to spa-cli: trajectories and metrics -----------------------------------------------

@pytest.mark.parametrize("policy, seed", [("nearest-landmark", 3), ("assignment", 11)])
def test_trajectory_equals_spa_cli_render(cli, tmp_path, policy, seed):
    """Every step's positions and team reward, bit for bit, and the outcome."""
    trace = render_trace(cli, tmp_path, "--policy", policy, seed=seed)
    env = spa_marl.MpeSpreadEnv()
    obs, _ = env.reset(seed=seed)
    np.testing.assert_array_equal(positions(obs), trace["agent_positions"][0])
    steps = play(env, spa_marl.BuiltinPolicy(policy, env="mpe-spread"), seed)
    assert len(steps) == len(trace["team_reward"]) == 25
    for k, (obs, rewards, _, _, infos) in enumerate(steps):
        np.testing.assert_array_equal(positions(obs), trace["agent_positions"][k + 1])
        assert np.mean([rewards[a] for a in AGENTS]) == trace["team_reward"][k]
    assert infos["agent_0"]["outcome"] == trace["outcome"]


@pytest.mark.parametrize("policy", ["nearest-landmark", "assignment"])
def test_evaluate_equals_spa_cli(cli, tmp_path, policy):
    got = spa_marl.evaluate(policy, env="mpe-spread", episodes=200, threads=2)
    assert got["metrics"] == cli_metrics(cli, tmp_path, "--policy", policy, "--episodes", "200")
    assert set(got["metrics"]) == {"coverage_rate", "return", "collisions", "min_distance_sum", "episodes"}
    builtin = spa_marl.BuiltinPolicy(policy, env="mpe-spread")
    assert spa_marl.evaluate(builtin, episodes=200)["metrics"] == got["metrics"]
    assert spa_marl.evaluate(lambda o: builtin.act(o), env="mpe-spread", episodes=200)["metrics"] == got["metrics"]


def test_evaluated_episodes_are_the_python_env_s_episodes():
    """evaluate's per-episode numbers are MpeSpreadEnv's, reduced as the metrics say."""
    policy = spa_marl.BuiltinPolicy("nearest-landmark", env="mpe-spread")
    result = spa_marl.evaluate(policy, episodes=12, seed_base=50, return_episodes=True)
    episodes = result["episodes"]
    assert list(episodes) == ["seed", "outcome", "length", "return", "collisions", "min_distance_sum"]
    env = spa_marl.MpeSpreadEnv()
    for k in range(12):
        steps = play(env, policy, 50 + k)
        assert episodes["seed"][k] == 50 + k and episodes["length"][k] == len(steps) == 25
        assert env.outcomes[episodes["outcome"][k]] == steps[-1][4]["agent_0"]["outcome"]
        rewards = [sum(s[1].values()) for s in steps]
        assert episodes["return"][k] == pytest.approx(sum(rewards) / 3, rel=1e-12)
        assert episodes["collisions"][k] == sum(s[4][a]["collisions"] for s in steps for a in AGENTS)
        mean_distance = np.mean([s[4][a]["min_distance_sum"] for s in steps for a in AGENTS])
        assert episodes["min_distance_sum"][k] == pytest.approx(mean_distance, rel=1e-12)
    assert result["metrics"]["coverage_rate"]["mean"] == pytest.approx(np.mean(episodes["outcome"] == 1))


# --- the vector env ---------------------------------------------------------------------------

def test_vec_env_equals_single_envs_with_same_step_reset():
    b, seed = 3, 20
    vec = spa_marl.MpeSpreadVecEnv(b, dtype=np.float64, threads=2)
    assert vec.single_observation_space.shape == (3, OBS) and vec.single_action_space.shape == (3, ACT)
    assert vec.outcomes == ("running", "covered", "uncovered")
    envs = [spa_marl.MpeSpreadEnv() for _ in range(b)]
    obs, infos = vec.reset(seed=seed)
    seeds, next_seed = list(range(seed, seed + b)), seed + b
    np.testing.assert_array_equal(infos["seed"], seeds)
    for i, env in enumerate(envs):
        np.testing.assert_array_equal(obs[i], np.stack(list(env.reset(seed=seeds[i])[0].values())))
    rng = np.random.default_rng(3)
    for step in range(60):
        actions = rng.uniform(-1.2, 1.2, (b, 3, ACT))
        obs, rewards, terminated, truncated, infos = vec.step(actions)
        for i, env in enumerate(envs):
            o, r, te, tr, inf = env.step({a: actions[i, k] for k, a in enumerate(AGENTS)})
            np.testing.assert_array_equal(rewards[i], [r[a] for a in AGENTS])
            assert truncated[i] == tr["agent_0"] and not terminated[i] and infos["seed"][i] == seeds[i]
            for column in ("collisions", "min_distance_sum"):
                np.testing.assert_array_equal(infos[column][i], [inf[a][column] for a in AGENTS])
            np.testing.assert_array_equal(infos["reward_terms"][i],
                                          [[inf[a]["reward_terms"][t] for t in vec.reward_terms] for a in AGENTS])
            if not env.agents:
                assert infos["_final_obs"][i] and vec.outcomes[infos["final_info"]["outcome"][i]] == "uncovered"
                np.testing.assert_array_equal(infos["final_obs"][i], np.stack([o[a] for a in AGENTS]))
                seeds[i], next_seed = next_seed, next_seed + 1
                o, _ = env.reset(seed=seeds[i])
            np.testing.assert_array_equal(obs[i], np.stack([o[a] for a in AGENTS]))
    assert next_seed == seed + b + 2 * b  # two episodes ended in every env


def test_vec_state_render_and_get_attr_match_single_envs():
    vec = spa_marl.MpeSpreadVecEnv(2, dtype=np.float64, render_mode="rgb_array")
    vec.reset(seed=8)
    envs = [spa_marl.MpeSpreadEnv(render_mode="rgb_array") for _ in range(2)]
    for i, env in enumerate(envs):
        env.reset(seed=8 + i)
    for i, (state, frame) in enumerate(zip(vec.call("state"), vec.render())):
        np.testing.assert_array_equal(state, envs[i].state())
        np.testing.assert_array_equal(frame, envs[i].render())
    assert vec.get_attr("max_episode_steps") == (25, 25)
    assert vec.get_attr("possible_agents") == (AGENTS, AGENTS)


def test_float32_outputs_are_the_float64_values_rounded():
    a, b = spa_marl.MpeSpreadVecEnv(4, dtype=np.float64), spa_marl.MpeSpreadVecEnv(4)
    (oa, _), (ob, _) = a.reset(seed=1), b.reset(seed=1)
    np.testing.assert_array_equal(ob, oa.astype(np.float32))
    actions = np.random.default_rng(0).uniform(-1, 1, (30, 4, 3, ACT))
    for act in actions:
        ra, rb = a.step(act), b.step(act)
        for x, y in zip(ra[:2], rb[:2]):
            assert y.dtype == np.float32
            np.testing.assert_array_equal(y, x.astype(np.float32))


# --- a trained mpe-spread run ---------------------------------------------------------------

def test_trained_spread_policy_equals_spa_cli(cli, tmp_path, spread_run):
    policy = spa_marl.load_policy(spread_run)
    assert json.loads(policy.config.json())["env_name"] == "mpe-spread"
    assert policy.act(np.zeros((3, OBS))).shape == (3, ACT)
    trace = render_trace(cli, tmp_path, "--run", str(spread_run), seed=6)
    env = spa_marl.MpeSpreadEnv(policy.config)
    steps = play(env, policy, 6)
    for k, (obs, rewards, *_) in enumerate(steps):
        np.testing.assert_array_equal(positions(obs), trace["agent_positions"][k + 1])
        assert np.mean([rewards[a] for a in AGENTS]) == trace["team_reward"][k]
    got = spa_marl.evaluate(policy, episodes=100)
    assert got["metrics"] == cli_metrics(cli, tmp_path, "--run", str(spread_run), "--episodes", "100")
    # the vector env flies it too: batched actions of the B envs' observations
    vec = spa_marl.MpeSpreadVecEnv(4, dtype=np.float64)
    obs, _ = vec.reset(seed=6)
    for k in range(25):
        obs, rewards, _, truncated, _ = vec.step(policy.act(obs))
        assert rewards[0].mean() == trace["team_reward"][k]
    assert truncated.all()
    with pytest.raises(ValueError, match="agents"):
        spa_marl.load_policy(spread_run, num_agents=4)


# --- the real thing, where the packages are importable ----------------------------------------

# MPE2's spaces are unbounded, and PettingZoo names its own MPE envs to spare them these warnings
INFINITE_BOUNDS = r"(Agent's|Environment's) (minimum|maximum) (observation|state) space value is (-)?infinity"


def test_pettingzoo_own_api_tests_pass():
    steps = run_pettingzoo_tests(spa_marl.MpeSpreadEnv, ignore=INFINITE_BOUNDS)
    assert steps == 50  # two episodes of 25 steps


def test_without_the_packages_the_classes_stand_alone():
    """NumPy alone: pettingzoo and gymnasium hidden from a child."""
    run_without_packages(
        "import numpy as np, spa_marl\n"
        "env = spa_marl.make_env('mpe-spread')\n"
        "assert type(env).__mro__[1] is object and type(env.observation_space('agent_0')) is spa_marl.Box\n"
        "space = env.observation_space('agent_0'); space.seed(0)\n"
        "assert np.all(np.isfinite(space.sample())) and space.contains(space.sample())\n"
        "vec = spa_marl.make_vec_env('mpe-spread', 2, autoreset_mode=spa_marl.AutoresetMode.DISABLED)\n"
        "assert type(vec).__mro__[1] is object and vec.metadata['autoreset_mode'] is spa_marl.AutoresetMode.DISABLED\n"
        "obs, infos = vec.reset(seed=0)\n"
        "assert vec.observation_space.contains(obs) and vec.action_space.contains(vec.action_space.sample())\n"
        "print('ok')\n"
    )
