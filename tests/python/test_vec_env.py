"""FlockingVecEnv: B envs equal B FlockingEnvs stepped in a Python loop, with the documented
same-step auto-reset and seed rule; bad input refused with nothing changed."""

import numpy as np
import pytest

import spa_marl

AGENTS = ["agent_0", "agent_1", "agent_2"]
ACT = 3  # the default action: polar_vector's (|F|, direction vector)


def test_equals_single_envs_with_auto_reset():
    b, seed = 4, 50
    vec = spa_marl.FlockingVecEnv(b, dtype=np.float64, num_obstacles=8)
    envs = [spa_marl.FlockingEnv(num_obstacles=8) for _ in range(b)]
    obs, reset_infos = vec.reset(seed=seed)
    np.testing.assert_array_equal(reset_infos["seed"], range(seed, seed + b))
    assert obs.shape == (b, 3, 15) and obs.dtype == np.float64
    seeds = list(range(seed, seed + b))
    for i, env in enumerate(envs):
        o, _ = env.reset(seed=seeds[i])
        np.testing.assert_array_equal(obs[i], np.stack([o[a] for a in AGENTS]))
    next_seed, ended = seed + b, 0
    rng = np.random.default_rng(1)
    for _ in range(250):
        actions = rng.uniform(-1.1, 1.1, (b, 3, ACT))
        obs, rewards, terminated, truncated, infos = vec.step(actions)
        assert rewards.shape == (b, 3) and terminated.dtype == np.bool_
        for i, env in enumerate(envs):
            o, r, te, tr, inf = env.step({a: actions[i, k] for k, a in enumerate(AGENTS)})
            np.testing.assert_array_equal(rewards[i], [r[a] for a in AGENTS])
            assert terminated[i] == te["agent_0"] and truncated[i] == tr["agent_0"]
            assert spa_marl.OUTCOMES[infos["outcome"][i]] == inf["agent_0"]["outcome"]
            assert infos["length"][i] == inf["agent_0"]["t"] and infos["seed"][i] == seeds[i]
            np.testing.assert_array_equal(
                infos["reward_terms"][i], [[inf[a]["reward_terms"][k] for k in spa_marl.REWARD_TERMS] for a in AGENTS])
            np.testing.assert_array_equal(infos["force"][i], [inf[a]["force"] for a in AGENTS])
            if not env.agents:
                ended += 1
                assert infos["_final_obs"][i] and infos["_final_info"][i]
                np.testing.assert_array_equal(infos["final_obs"][i], np.stack([o[a] for a in AGENTS]))
                assert spa_marl.OUTCOMES[infos["final_info"]["outcome"][i]] == inf["agent_0"]["outcome"]
                assert infos["final_info"]["length"][i] == inf["agent_0"]["t"]
                assert infos["final_info"]["seed"][i] == seeds[i]
                seeds[i] = next_seed
                next_seed += 1
                o, _ = env.reset(seed=seeds[i])
            else:
                assert not infos["final_obs"][i].any()
                assert not infos["_final_obs"][i] and not infos["_final_info"][i]
            np.testing.assert_array_equal(obs[i], np.stack([o[a] for a in AGENTS]))
    assert ended >= 4


def test_threads_and_float32_do_not_change_the_numbers():
    rng = np.random.default_rng(2)
    actions = rng.uniform(-1, 1, (60, 16, 3, ACT))
    one = spa_marl.FlockingVecEnv(16, threads=1, dtype=np.float64)
    two = spa_marl.FlockingVecEnv(16, threads=2, dtype=np.float64)
    f32 = spa_marl.FlockingVecEnv(16, threads=2)
    assert two.threads == 2
    (a, _), (b, _), (c, _) = one.reset(seed=9), two.reset(seed=9), f32.reset(seed=9)
    np.testing.assert_array_equal(a, b)
    assert c.dtype == np.float32
    np.testing.assert_array_equal(c, a.astype(np.float32))
    for act in actions:
        ra, rb, rc = one.step(act), two.step(act), f32.step(act)
        for x, y, z in zip(ra[:4], rb[:4], rc[:4]):
            np.testing.assert_array_equal(x, y)
            np.testing.assert_array_equal(z, y.astype(z.dtype))


@pytest.mark.parametrize("bad, error, message", [
    (np.zeros((3, 3, ACT)), ValueError, r"shape \(3, 3, 3\).*expected \(4, 3, 3\)"),
    (np.zeros((4, 3, 2)), ValueError, r"shape \(4, 3, 2\).*expected \(4, 3, 3\)"),
    (np.zeros((4, 3)), ValueError, r"shape \(4, 3\)"),
    (np.zeros((4, 3, ACT), dtype=np.int32), ValueError, "dtype int32"),
    ("left", ValueError, "actions"),
])
def test_bad_actions_raise(bad, error, message):
    vec = spa_marl.FlockingVecEnv(4)
    vec.reset(seed=0)
    with pytest.raises(error, match=message):
        vec.step(bad)


def test_nan_action_refused_before_any_env_moves():
    vec, ref = spa_marl.FlockingVecEnv(4, dtype=np.float64), spa_marl.FlockingVecEnv(4, dtype=np.float64)
    vec.reset(seed=0)
    ref.reset(seed=0)
    actions = np.random.default_rng(3).uniform(-1, 1, (4, 3, ACT))
    bad = actions.copy()
    bad[2, 1, 0] = np.nan
    with pytest.raises(ValueError, match=r"actions\[2, 1, 0\] = nan"):
        vec.step(bad)
    got, want = vec.step(actions), ref.step(actions)
    np.testing.assert_array_equal(got[0], want[0])
    np.testing.assert_array_equal(got[1], want[1])


@pytest.mark.parametrize("kwargs, message", [
    ({"num_envs": 0}, "num_envs = 0"),
    ({"num_envs": -3}, "num_envs = -3"),
    ({"num_envs": 2, "threads": 0}, "threads = 0"),
    ({"num_envs": 2, "dtype": np.int8}, "dtype"),
    ({"num_envs": 2, "num_obstacles": -2}, "env.num_obstacles = -2"),
])
def test_bad_construction_raises(kwargs, message):
    with pytest.raises(ValueError, match=message):
        spa_marl.FlockingVecEnv(**kwargs)


def test_step_before_reset_raises():
    with pytest.raises(RuntimeError, match="reset"):
        spa_marl.FlockingVecEnv(2).step(np.zeros((2, 3, ACT)))
