"""The three autoreset modes of every vector env (FlockingVecEnv, MpeSpreadVecEnv) as Gymnasium 1.x
defines them: same_step (the default), next_step, disabled with reset(options={"reset_mask": m});
then, where gymnasium is importable, its vector wrappers NormalizeObservation,
FlattenObservation, ClipAction, RecordEpisodeStatistics and NormalizeReward over both envs in
next_step and disabled modes, each checked against a twin env stepped without it."""

import pickle

import numpy as np
import pytest

import spa_marl

ENVS = {"flocking": {"num_obstacles": 6}, "mpe-spread": {}}
MODES = ["next_step", "disabled"]
B = 3


def vec_env(name, **kwargs):
    return spa_marl.make_vec_env(name, B, dtype=np.float64, **ENVS[name], **kwargs)


def single_envs(name):
    return [spa_marl.make_env(name, **ENVS[name]) for _ in range(B)]


def stacked(obs, env):
    return np.stack([obs[a] for a in env.possible_agents])


def random_actions(vec, rng, scale=1.0):
    return (scale * rng.uniform(-1, 1, vec.action_space.shape)).astype(vec.dtype)


# --- the modes, without gymnasium -----------------------------------------------------------

@pytest.mark.parametrize("name", list(ENVS))
def test_mode_arguments_and_metadata(name):
    Mode = spa_marl.AutoresetMode
    cls = spa_marl.envs.ENV_CLASSES[name][1]
    for given, mode in [(None, Mode.SAME_STEP), ("same_step", Mode.SAME_STEP), ("next_step", Mode.NEXT_STEP),
                        ("disabled", Mode.DISABLED), (Mode.NEXT_STEP, Mode.NEXT_STEP), (Mode.DISABLED, Mode.DISABLED)]:
        vec = vec_env(name) if given is None else vec_env(name, autoreset_mode=given)
        assert vec.metadata["autoreset_mode"] is mode and vec.autoreset_mode is mode
        assert vec.metadata["render_modes"] == ["rgb_array"]
        assert pickle.loads(pickle.dumps(vec)).metadata["autoreset_mode"] is mode
    assert cls.metadata["autoreset_mode"] is Mode.SAME_STEP  # the class's stays the default
    for bad in ("NextStep", "next-step", 2, None):
        with pytest.raises(ValueError, match="autoreset_mode = .*expected 'same_step', 'next_step', 'disabled'"):
            vec_env(name, autoreset_mode=bad)


def policy_of(name):
    """A deterministic policy of the env (so that an episode is a function of its seed)."""
    return spa_marl.ApfPolicy(**ENVS[name]) if name == "flocking" else spa_marl.BuiltinPolicy(
        "nearest-landmark", env=name)


@pytest.mark.parametrize("name", list(ENVS))
def test_next_step_equals_single_envs_with_the_next_step_rule(name):
    """After a done, the next step returns the new episode's first observation with reward 0,
    flags False, length 0 and the next seed, whatever that env's action."""
    vec, envs = vec_env(name, autoreset_mode="next_step", seed=30), single_envs(name)
    obs, infos = vec.reset()
    seeds, next_seed = list(range(30, 30 + B)), 30 + B
    for i, env in enumerate(envs):
        np.testing.assert_array_equal(obs[i], stacked(env.reset(seed=seeds[i])[0], env))
    assert "final_obs" not in vec.step(np.zeros(vec.action_space.shape))[4]
    for env in envs:
        env.step({a: np.zeros(vec.single_action_space.shape[1]) for a in env.possible_agents})
    rng, starts, ends = np.random.default_rng(5), 0, 0
    for _ in range(120):
        actions = random_actions(vec, rng)
        obs, rewards, terminated, truncated, infos = vec.step(actions)
        for i, env in enumerate(envs):
            if not env.agents:  # ended last step: this step starts the next episode
                seeds[i], next_seed = next_seed, next_seed + 1
                o, _ = env.reset(seed=seeds[i])
                assert not terminated[i] and not truncated[i] and infos["length"][i] == 0
                assert not rewards[i].any() and not infos["reward_terms"][i].any()
                assert infos["outcome"][i] == 0
                starts += 1
            else:
                o, r, te, tr, inf = env.step({a: actions[i, k] for k, a in enumerate(env.possible_agents)})
                np.testing.assert_array_equal(rewards[i], [r[a] for a in env.possible_agents])
                assert terminated[i] == te["agent_0"] and truncated[i] == tr["agent_0"]
                assert infos["length"][i] == inf["agent_0"]["t"]
                ends += not env.agents
            assert infos["seed"][i] == seeds[i]
            np.testing.assert_array_equal(obs[i], stacked(o, env))  # the ended episode's last, then the new one's
    assert starts >= B and ends >= B
    assert vec.reset()[1]["seed"].tolist() == list(range(next_seed, next_seed + B))


def episodes_of(vec, policy, steps):
    """(seed, per-agent return) of every episode that ended within `steps` steps; resets the
    ended envs with a mask under disabled."""
    obs, infos = vec.reset(seed=0)
    returns, out = np.zeros((B, vec.num_agents)), []
    for _ in range(steps):
        obs, rewards, terminated, truncated, infos = vec.step(policy.act(obs))
        returns += rewards
        done = terminated | truncated
        for i in np.flatnonzero(done):
            out.append((int(infos["seed"][i]), returns[i].tolist()))
            returns[i] = 0.0
        if vec.autoreset_mode == spa_marl.AutoresetMode.DISABLED and done.any():
            obs, _ = vec.reset(options={"reset_mask": done})
    return out


@pytest.mark.parametrize("mode", ["same_step"] + MODES)
@pytest.mark.parametrize("name", list(ENVS))
def test_every_mode_starts_each_episode_as_a_single_env_does(name, mode):
    """Each episode a vector env plays is the single env's episode of its seed, seeds never repeat."""
    policy = policy_of(name)
    episodes = episodes_of(vec_env(name, autoreset_mode=mode), policy, 110)
    seeds = [seed for seed, _ in episodes]
    assert len(episodes) >= 2 * B and len(set(seeds)) == len(seeds) and set(range(B)) <= set(seeds)
    env = single_envs(name)[0]
    for seed, returns in episodes:
        obs, _ = env.reset(seed=seed)
        total = np.zeros(env.max_num_agents)
        while env.agents:
            obs, rewards, *_ = env.step(policy(obs))
            total += [rewards[a] for a in env.possible_agents]
        assert total.tolist() == returns, (seed, mode)


@pytest.mark.parametrize("name", list(ENVS))
def test_disabled_refuses_ended_envs_until_a_masked_reset(name):
    vec, ref = vec_env(name, autoreset_mode="disabled"), vec_env(name, autoreset_mode="disabled")
    with pytest.raises(RuntimeError, match="first reset"):
        vec.reset(options={"reset_mask": np.ones(B, dtype=bool)})
    obs, _ = vec.reset(seed=10)
    ref.reset(seed=10)
    policy, rng = policy_of(name), np.random.default_rng(2)
    done = np.zeros(B, dtype=bool)
    while not done.any():
        actions = policy.act(obs)
        obs, rewards, terminated, truncated, infos = vec.step(actions)
        ref.step(actions)
        done = terminated | truncated
    assert "final_obs" not in infos
    first = int(np.flatnonzero(done)[0])
    with pytest.raises(RuntimeError, match=rf"envs {first}.*disabled"):
        vec.step(policy.act(obs))
    np.testing.assert_array_equal(vec.call("state"), ref.call("state"))  # the refused step moved nothing

    options = {"reset_mask": done.copy()}
    after, infos = vec.reset(options=options)
    assert "reset_mask" in options  # read, not popped: wrappers above read it too
    np.testing.assert_array_equal(infos["_seed"], done)
    envs = single_envs(name)
    for i in range(B):
        if done[i]:
            assert infos["seed"][i] == 10 + B + int(np.sum(done[:i]))  # the counter's seeds in env order
            np.testing.assert_array_equal(after[i], stacked(envs[i].reset(seed=int(infos["seed"][i]))[0], envs[i]))
        else:
            assert infos["seed"][i] == 0
            np.testing.assert_array_equal(after[i], obs[i])  # the others keep their episodes
    vec.step(random_actions(vec, rng))  # steps again
    mask = np.array([False, True, True])
    seeded, infos = vec.reset(seed=500, options={"reset_mask": mask})
    assert infos["seed"].tolist() == [0, 501, 502]
    np.testing.assert_array_equal(seeded[2], stacked(envs[2].reset(seed=502)[0], envs[2]))


@pytest.mark.parametrize("options, error, message", [
    ({"reset_mask": [True, False, True]}, TypeError, "must be a numpy array"),
    ({"reset_mask": np.ones(2, dtype=bool)}, ValueError, r"shape `\(3,\)`"),
    ({"reset_mask": np.ones(3, dtype=np.int8)}, TypeError, "dtype=np.bool_"),
    ({"reset_mask": np.zeros(3, dtype=bool)}, ValueError, "at least one True"),
    ({"reset_mask": np.ones(3, dtype=bool), "seed": 3}, ValueError, "reads only 'reset_mask', not 'seed'"),
])
@pytest.mark.parametrize("name", list(ENVS))
def test_bad_reset_options_are_refused(name, options, error, message):
    vec = vec_env(name, autoreset_mode="next_step")
    vec.reset(seed=0)
    with pytest.raises(error, match=message):
        vec.reset(options=options)
    with pytest.raises(ValueError, match="reads no options under autoreset_mode same_step"):
        vec_env(name).reset(seed=0, options={"reset_mask": np.ones(B, dtype=bool)})


# --- Gymnasium's vector wrappers --------------------------------------------------------------

def wrapper_pair(name, mode, **kwargs):
    """(a vector env for the wrapper, its twin to compare with), float32 as wrappers expect."""
    make = lambda: spa_marl.make_vec_env(name, B, autoreset_mode=mode, **ENVS[name], **kwargs)  # noqa: E731
    return make(), make()


def drive(wrapped, twin, mode, steps, scale=1.0, on_twin=lambda a: a):
    """Steps both with the same random actions (`on_twin` maps those the twin gets) and, under
    disabled, resets the ended envs of both with a mask; yields ("reset" | "step", wrapped's
    output, twin's output)."""
    rng = np.random.default_rng(7)
    yield "reset", wrapped.reset(seed=1), twin.reset(seed=1)
    for _ in range(steps):
        actions = random_actions(twin, rng, scale)
        got, want = wrapped.step(actions), twin.step(on_twin(actions))
        yield "step", got, want
        done = want[2] | want[3]
        if mode == "disabled" and done.any():
            yield "reset", wrapped.reset(options={"reset_mask": done.copy()}), twin.reset(options={"reset_mask": done})


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("name", list(ENVS))
def test_gymnasium_flatten_observation(name, mode):
    pytest.importorskip("gymnasium")
    from gymnasium.wrappers.vector import FlattenObservation

    vec, twin = wrapper_pair(name, mode)
    wrapped = FlattenObservation(vec)
    n, d = vec.single_observation_space.shape
    assert wrapped.single_observation_space.shape == (n * d,)
    count = 0
    for _, got, want in drive(wrapped, twin, mode, 80):
        np.testing.assert_array_equal(got[0], want[0].reshape(B, n * d))
        count += 1
    assert count > 80


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("name", list(ENVS))
def test_gymnasium_normalize_observation(name, mode):
    pytest.importorskip("gymnasium")
    from gymnasium.wrappers.vector import NormalizeObservation

    vec, twin = wrapper_pair(name, mode)
    try:
        wrapped = NormalizeObservation(vec)
    except ValueError as refusal:  # Gymnasium 1.4 takes next_step alone
        assert mode == "disabled" and "NEXT_STEP" in str(refusal)
        return
    steps, seen = 80 if mode == "next_step" else 1, []
    for kind, got, want in drive(wrapped, twin, mode, steps):
        if kind == "reset" and mode == "disabled" and len(seen) > 0:
            break  # NormalizeObservation takes no partial resets
        seen.append(want[0])
        rms = wrapped.obs_rms
        np.testing.assert_array_equal(got[0], ((want[0] - rms.mean) / np.sqrt(rms.var + 1e-8)).astype(np.float32))
    everything = np.concatenate(seen).astype(np.float64)
    np.testing.assert_allclose(wrapped.obs_rms.mean, everything.mean(axis=0), rtol=1e-3, atol=1e-4)


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("name", list(ENVS))
def test_gymnasium_clip_action(name, mode):
    pytest.importorskip("gymnasium")
    from gymnasium.wrappers.vector import ClipAction

    vec, twin = wrapper_pair(name, mode)
    received = []
    step = vec.step
    vec.step = lambda actions: received.append(np.array(actions)) or step(actions)
    wrapped = ClipAction(vec)
    low, high = vec.action_space.low, vec.action_space.high
    given = []
    for kind, got, want in drive(wrapped, twin, mode, 60, scale=4.0, on_twin=lambda a: given.append(a) or
                                 np.clip(a, low, high)):
        for x, y in zip(got, want):
            if isinstance(x, np.ndarray):
                np.testing.assert_array_equal(x, y)
    assert len(received) == len(given) == 60
    for r, g in zip(received, given):
        assert np.abs(g).max() > 1.5  # the actions were out of the box ...
        np.testing.assert_array_equal(r, np.clip(g, low, high))  # ... and the env got them clipped


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("name", list(ENVS))
def test_gymnasium_record_episode_statistics(name, mode):
    pytest.importorskip("gymnasium")
    from gymnasium.wrappers.vector import RecordEpisodeStatistics

    vec, twin = wrapper_pair(name, mode, team_reward=True)
    wrapped = RecordEpisodeStatistics(vec)
    returns, lengths, episodes = np.zeros(B), np.zeros(B, dtype=int), 0
    for kind, got, want in drive(wrapped, twin, mode, 150):
        if kind == "reset":
            continue
        _, rewards, terminated, truncated, infos = got
        assert rewards.shape == (B,)
        np.testing.assert_array_equal(rewards, want[1])
        starting = infos["length"] == 0  # next_step's reset step: no part of any episode
        returns[~starting] += rewards[~starting]
        lengths[~starting] += 1
        for i in np.flatnonzero(terminated | truncated):
            assert infos["_episode"][i]
            assert infos["episode"]["r"][i] == pytest.approx(returns[i], rel=1e-9)
            assert infos["episode"]["l"][i] == lengths[i] == infos["length"][i]
            returns[i], lengths[i], episodes = 0.0, 0, episodes + 1
    assert episodes >= B + 1 and len(wrapped.return_queue) == min(episodes, 100)


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("name", list(ENVS))
def test_gymnasium_normalize_reward_on_the_team_reward(name, mode):
    pytest.importorskip("gymnasium")
    from gymnasium.wrappers.vector import NormalizeReward

    vec, twin = wrapper_pair(name, mode, team_reward=True)
    wrapped = NormalizeReward(vec, gamma=0.9)
    scales = []
    for kind, got, want in drive(wrapped, twin, mode, 150):
        if kind == "reset":
            continue
        assert got[1].shape == (B,)
        scale = np.sqrt(wrapped.return_rms.var + 1e-8)  # the same divisor for every env of a step
        np.testing.assert_allclose(got[1] * scale, want[1], rtol=1e-6, atol=1e-9)
        scales.append(float(scale))
    assert np.all(np.isfinite(scales)) and len(set(scales)) > 10  # the statistics move


@pytest.mark.parametrize("name", list(ENVS))
def test_per_agent_rewards_name_team_reward_where_they_cannot_broadcast(name):
    # the default rewards [B, n] in a wrapper's [B] accumulator: the advice, not NumPy's bare
    # broadcast error; everywhere else they are a plain array. B = 4 here: where B == n NumPy
    # reads a [B] array as one value per agent and broadcasts it without complaint (only the
    # in-place += of RecordEpisodeStatistics still fails, and says so)
    b = 4
    vec = spa_marl.make_vec_env(name, b, **ENVS[name])
    vec.reset(seed=0)
    rewards = vec.step(np.zeros(vec.action_space.shape, vec.dtype))[1]
    assert isinstance(rewards, np.ndarray) and rewards.shape == (b, vec.num_agents)
    assert type(rewards.mean(axis=1)) is np.ndarray and type(rewards * 2) is np.ndarray
    with pytest.raises(ValueError, match=r"broadcast.*construct the env with team_reward=True"):
        returns = np.zeros(b)
        returns += rewards  # what RecordEpisodeStatistics does
    with pytest.raises(ValueError, match="team_reward=True"):
        np.zeros(b) * 0.9 + rewards  # what NormalizeReward does
    with pytest.raises(ValueError, match="team_reward=True"):
        returns = np.zeros(vec.num_agents)
        returns += rewards  # B == n: the += still fails


@pytest.mark.parametrize("wrapper", ["RecordEpisodeStatistics", "NormalizeReward"])
@pytest.mark.parametrize("name", list(ENVS))
def test_gymnasium_reward_wrappers_without_team_reward_say_so(name, wrapper):
    pytest.importorskip("gymnasium")
    import gymnasium.wrappers.vector as wrappers
    b = 4
    vec = spa_marl.make_vec_env(name, b, **ENVS[name])
    wrapped = getattr(wrappers, wrapper)(vec)
    wrapped.reset(seed=0)
    with pytest.raises(ValueError, match="team_reward=True"):
        wrapped.step(np.zeros(vec.action_space.shape, vec.dtype))
