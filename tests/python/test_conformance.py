"""What PettingZoo's API tests (parallel_api_test, api_test's play test, state_test, seed_test)
and Gymnasium's vector API check, checked here without either package installed; plus copies
(deepcopy, pickle, cloudpickle), close(), seeds, render frames and the vector env's thread guard.
Where pettingzoo / gymnasium are importable, the last tests also run their own test functions
and wrappers against the package."""

import copy
import json
import pickle
import sys
import threading

import numpy as np
import pytest

import spa_marl
from conftest import assert_same, run_pettingzoo_tests, run_without_packages

AGENTS = ["agent_0", "agent_1", "agent_2"]
ACT = 3  # the default action: polar_vector's (|F|, direction vector)


def sample_actions(env):
    return {a: env.action_space(a).sample() for a in env.agents}


# --- FlockingEnv: PettingZoo's Parallel API ---------------------------------------------------

def test_parallel_api_as_parallel_api_test_checks_it():
    env = spa_marl.FlockingEnv()
    assert env.unwrapped is env
    assert str(env) == env.metadata["name"] == "spa_flocking_v0"
    env.reset(seed=0, options={"options": 1})  # reset takes seed and options
    finished_episodes = 0
    for _ in range(6):
        obs, infos = env.reset()
        assert isinstance(obs, dict) and isinstance(infos, dict)
        assert set(obs) == set(infos) == set(env.agents) == set(AGENTS)
        live, has_finished = set(env.agents), set()
        for _ in range(1000):
            obs, rew, term, trunc, info = env.step(sample_actions(env))
            for d in (obs, rew, term, trunc, info):
                assert isinstance(d, dict) and set(d) == live  # every live agent, no dead one
            assert set(env.agents) <= set(env.possible_agents)
            assert not set(env.agents) & has_finished, "agent revived"
            for a in env.agents:
                assert env.observation_space(a) is env.observation_space(a)
                assert env.action_space(a) is env.action_space(a)
            has_finished |= {a for a in live if term[a] or trunc[a]}
            live -= has_finished
            assert set(env.agents) == live  # agents removed when done
            if not live:
                break
        assert has_finished == set(env.possible_agents)
        finished_episodes += 1
    assert finished_episodes == 6


def test_every_observation_reward_and_flag_as_the_play_test_checks_them():
    """api_test's play test: each observation in its agent's space with the space's dtype,
    rewards floats, flags bools, infos dicts; over episodes that end in every way random
    thrust gets to (timeouts and crashes), at full speed (so the clipped speeds are exercised)."""
    env = spa_marl.FlockingEnv()
    for i, a in enumerate(AGENTS):
        env.action_space(a).seed(i)
    outcomes, steps = set(), 0
    for seed in range(60):
        obs, infos = env.reset(seed=seed)
        while True:
            for a, o in obs.items():
                space = env.observation_space(a)
                assert o.dtype == space.dtype and space.contains(o), (a, o)
                assert isinstance(infos[a], dict)
            if not env.agents:
                break
            actions = {a: np.sign(env.action_space(a).sample()) for a in env.agents}  # corners
            obs, rew, term, trunc, infos = env.step(actions)
            steps += 1
            for a in AGENTS:
                assert isinstance(rew[a], float) and np.isfinite(rew[a])
                assert isinstance(term[a], bool) and isinstance(trunc[a], bool)
            outcomes.add(infos["agent_0"]["outcome"])
    assert steps > 1000 and {"collision", "timeout"} <= outcomes


def test_spaces_per_agent_declared_and_cached():
    env = spa_marl.FlockingEnv()
    for spaces in (env.observation_spaces, env.action_spaces):
        assert list(spaces) == AGENTS
        assert len({id(s) for s in spaces.values()}) == 3  # one object per agent
    for a in AGENTS:
        assert env.observation_space(a) is env.observation_spaces[a]
        assert env.action_space(a) is env.action_spaces[a]
        for space in (env.observation_space(a), env.action_space(a)):
            assert space.low.shape == space.high.shape == space.shape
            assert np.all(np.isfinite(space.low)) and np.all(np.isfinite(space.high))
            assert np.all(space.low < space.high)
    assert env.action_space("agent_0").shape == (ACT,)
    # seeded separately: one agent's draws do not move another's
    env.action_space("agent_0").seed(1)
    env.action_space("agent_1").seed(1)
    first = env.action_space("agent_0").sample()
    env.action_space("agent_0").sample()
    np.testing.assert_array_equal(env.action_space("agent_1").sample(), first)


def test_state_in_state_space_after_every_step():
    env = spa_marl.FlockingEnv()
    space = env.state_space
    assert space.shape == (12,) and space.low.shape == space.high.shape == (12,)
    assert np.all(space.low < space.high) and np.all(np.isfinite(space.low))
    with pytest.raises(RuntimeError, match="before reset"):
        env.state()
    for seed in range(20):
        env.reset(seed=seed)
        assert space.contains(env.state())
        while env.agents:
            env.step({a: np.sign(env.action_space(a).sample()) for a in env.agents})
            state = env.state()
            assert state.dtype == space.dtype and space.contains(state), state


def test_seeds_reproduce_as_the_seed_test_checks():
    def run():
        env = spa_marl.FlockingEnv()
        env.reset(seed=42)
        for i, a in enumerate(env.agents):
            env.action_space(a).seed(42 + i)
        out = [env.reset(seed=42)]
        while env.agents:
            out.append(env.step(sample_actions(env)))
        return out
    first, second = run(), run()
    assert len(first) > 1
    assert_same(first, second)


@pytest.mark.parametrize("seed", [2**64, -1, 1.5, True, "3"])
def test_bad_seed_raises_value_error(seed):
    with pytest.raises(ValueError, match=r"seed = .*expected an integer in \[0, 2\*\*64\)"):
        spa_marl.FlockingEnv().reset(seed=seed)
    with pytest.raises(ValueError, match="seed"):
        spa_marl.FlockingVecEnv(2).reset(seed=seed)


def test_largest_seed_works_and_the_next_unseeded_reset_wraps_to_zero():
    env, ref = spa_marl.FlockingEnv(seed=2**64 - 1), spa_marl.FlockingEnv()
    assert env.reset()[1]["agent_0"]["seed"] == 2**64 - 1
    assert_same(env.reset(), ref.reset(seed=0))


def test_close_ends_the_env():
    env = spa_marl.FlockingEnv(render_mode="rgb_array")
    env.reset(seed=0)
    env.close()
    env.close()  # twice is fine
    for call in (lambda: env.reset(seed=0), lambda: env.step({a: np.zeros(ACT) for a in AGENTS}),
                 env.state, env.render):
        with pytest.raises(RuntimeError, match="close"):
            call()


# --- copies ---------------------------------------------------------------------------------

COPIES = {
    "deepcopy": copy.deepcopy,
    "pickle": lambda env: pickle.loads(pickle.dumps(env)),
    "cloudpickle": lambda env: pytest.importorskip("cloudpickle").loads(
        pytest.importorskip("cloudpickle").dumps(env)),
}


@pytest.mark.parametrize("how", list(COPIES))
def test_a_copy_continues_the_episode_bit_for_bit(how):
    env = spa_marl.FlockingEnv(num_obstacles=6, seed=7, render_mode="rgb_array")
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(5):
        env.step({a: rng.uniform(-1, 1, ACT) for a in AGENTS})
    twin = COPIES[how](env)
    assert twin.config.json() == env.config.json() and twin.render_mode == "rgb_array"
    assert twin.agents == env.agents and twin._env is not env._env
    np.testing.assert_array_equal(twin.state(), env.state())
    np.testing.assert_array_equal(twin.render(), env.render())
    while env.agents:
        actions = {a: rng.uniform(-1, 1, ACT) for a in env.agents}
        assert_same(twin.step(actions), env.step(actions))
    assert twin.agents == []
    assert_same(twin.reset(), env.reset())  # the unseeded seed counter was copied too


@pytest.mark.parametrize("how", list(COPIES))
def test_copies_of_a_fresh_env_and_of_its_config(how):
    env = spa_marl.FlockingEnv(num_rays=5)
    twin = COPIES[how](env)
    assert twin.observation_space("agent_0").shape == (13,)
    assert_same(twin.reset(seed=1), env.reset(seed=1))
    config = COPIES[how](spa_marl.make_config(num_obstacles=3, preset="literal"))
    assert config.json() == spa_marl.make_config(num_obstacles=3, preset="literal").json()


@pytest.mark.parametrize("how", list(COPIES))
def test_a_vec_env_copy_starts_anew_and_continues_the_seed_counter(how):
    vec = spa_marl.FlockingVecEnv(3, threads=2, dtype=np.float64, num_obstacles=4)
    vec.reset(seed=10)
    actions = np.zeros((3, 3, ACT))
    for _ in range(vec.max_episode_steps):  # zero force: every env times out, seeds 13 .. 15 next
        vec.step(actions)
    twin = COPIES[how](vec)
    assert twin.threads == 2 and twin.dtype == np.float64 and twin.num_envs == 3
    assert twin.config.json() == vec.config.json()
    with pytest.raises(RuntimeError, match="reset"):
        twin.step(actions)
    obs, infos = twin.reset()
    assert infos["seed"].tolist() == [16, 17, 18]
    assert_same((obs, infos), vec.reset())


# --- render ---------------------------------------------------------------------------------

def frame_pixel(env, x, y, size=512):
    """The frame pixel (row, col) of world point (x, y) px."""
    section = json.loads(env.config.resolved_json())["env"]
    world = section["map_size"] * section["unit_px"]
    return int((world - y) * size / world), int(x * size / world)


def test_rgb_array_frames_show_the_state():
    env = spa_marl.FlockingEnv(render_mode="rgb_array")
    with pytest.raises(RuntimeError, match="before reset"):
        env.render()
    env.reset(seed=5)
    frame = env.render()
    assert frame.shape == (512, 512, 3) and frame.dtype == np.uint8
    state = env.state()
    for i, colour in enumerate([(0x2c, 0xa0, 0x2c), (0x8e, 0x44, 0xad), (0xff, 0x7f, 0x0e)]):
        row, col = frame_pixel(env, state[2 * i], state[2 * i + 1])
        assert tuple(frame[row, col]) == colour  # the agent's disc at its centre
    colours = {tuple(c) for c in frame.reshape(-1, 3)}
    assert {(255, 255, 255), (0, 0, 0), (255, 0, 0), (170, 170, 170)} <= colours  # map, obstacles, target, rays
    for _ in range(5):
        env.step({a: np.array([1.0, 1.0, 0.0]) for a in AGENTS})  # full thrust east
    assert not np.array_equal(env.render(), frame)  # the agents moved


def test_render_without_a_mode_warns_and_returns_none():
    env = spa_marl.FlockingEnv()
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None


@pytest.mark.parametrize("mode", ["rgb", "ansi", "RGB_ARRAY", 3])
def test_unknown_render_mode_names_the_allowed_ones(mode):
    with pytest.raises(ValueError, match=r"render_mode = .*expected None or one of 'human', 'rgb_array'"):
        spa_marl.FlockingEnv(render_mode=mode)
    with pytest.raises(ValueError, match=r"render_mode = .*expected None or one of 'rgb_array'"):
        spa_marl.FlockingVecEnv(2, render_mode=mode)


def test_human_mode_without_a_display_or_tkinter_says_so(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(RuntimeError, match="render_mode = 'human' needs a display.*rgb_array"):
        spa_marl.FlockingEnv(render_mode="human")
    monkeypatch.setenv("DISPLAY", ":99")
    monkeypatch.setitem(sys.modules, "tkinter", None)  # import tkinter raises ImportError
    with pytest.raises(RuntimeError, match="render_mode = 'human' draws with tkinter.*python3-tk"):
        spa_marl.FlockingEnv(render_mode="human")


# --- FlockingVecEnv: Gymnasium's vector API ---------------------------------------------------

def test_vector_api_members_and_shapes():
    b = 4
    vec = spa_marl.FlockingVecEnv(b)
    assert vec.unwrapped is vec and vec.num_envs == b and vec.spec is None
    assert vec.metadata["autoreset_mode"] == spa_marl.AutoresetMode.SAME_STEP
    assert spa_marl.AutoresetMode.SAME_STEP.value == "SameStep"
    assert vec.single_observation_space.shape == (3, 15) and vec.single_action_space.shape == (3, ACT)
    assert vec.observation_space.shape == (b, 3, 15) and vec.action_space.shape == (b, 3, ACT)
    for single, batched in ((vec.single_observation_space, vec.observation_space),
                            (vec.single_action_space, vec.action_space)):
        assert single.dtype == batched.dtype == np.float32
        np.testing.assert_array_equal(batched.low, np.broadcast_to(single.low, batched.shape))
        np.testing.assert_array_equal(batched.high, np.broadcast_to(single.high, batched.shape))
    np.testing.assert_array_equal(vec.single_observation_space.low[0],
                                  spa_marl.FlockingEnv().observation_space("agent_0").low)

    obs, infos = vec.reset(seed=0)
    assert vec.observation_space.contains(obs) and isinstance(infos, dict)
    vec.action_space.seed(0)
    for _ in range(300):
        obs, rewards, terminated, truncated, infos = vec.step(vec.action_space.sample())
        assert vec.observation_space.contains(obs)
        assert rewards.shape == (b, 3) and terminated.shape == truncated.shape == (b,)
        assert terminated.dtype == truncated.dtype == np.bool_
        # DictInfoToList's rule: every value an array of B rows, or a dict of them
        for key, value in list(infos.items()) + list(infos["final_info"].items()):
            if not isinstance(value, dict):
                assert isinstance(value, np.ndarray) and len(value) == b, key
        ended = terminated | truncated
        for mask in ("_final_obs", "_final_info"):
            np.testing.assert_array_equal(infos[mask], ended)
        assert vec.single_observation_space.contains(infos["final_obs"][0]) or not ended[0]
    assert vec.get_attr("max_episode_steps") == (100,) * b
    assert vec.get_attr("possible_agents") == (AGENTS,) * b
    with pytest.raises(AttributeError, match="'agents'.*state"):
        vec.get_attr("agents")


def test_team_reward_is_the_mean_over_agents():
    per_agent, team = spa_marl.FlockingVecEnv(4, dtype=np.float64), spa_marl.FlockingVecEnv(4, dtype=np.float64, team_reward=True)
    per_agent.reset(seed=3)
    team.reset(seed=3)
    actions = np.random.default_rng(0).uniform(-1, 1, (4, 3, ACT))
    a, b = per_agent.step(actions), team.step(actions)
    assert b[1].shape == (4,)
    np.testing.assert_array_equal(b[1], a[1].mean(axis=1))


def test_vec_seeds_reset_and_options():
    vec, ref = spa_marl.FlockingVecEnv(3, seed=20), spa_marl.FlockingVecEnv(3)
    obs, infos = vec.reset()  # the constructor's seed
    assert infos["seed"].tolist() == [20, 21, 22]
    assert_same((obs, infos), ref.reset(seed=20))
    obs, infos = vec.reset()  # the counter goes on: no episode repeats
    assert infos["seed"].tolist() == [23, 24, 25]
    assert_same((obs, infos), ref.reset(seed=23))
    assert_same(vec.reset(seed=20), ref.reset(seed=20))  # a seed reproduces
    assert vec.np_random_seed == 20
    vec.reset(seed=0, options=None)
    vec.reset(seed=0, options={})
    with pytest.raises(ValueError, match="reset_mask.*reads no options"):
        vec.reset(seed=0, options={"reset_mask": np.ones(3, dtype=bool)})


def test_vec_call_state_and_render_match_single_envs():
    vec = spa_marl.FlockingVecEnv(2, dtype=np.float64, render_mode="rgb_array")
    with pytest.raises(RuntimeError, match="before reset"):
        vec.call("state")
    vec.reset(seed=4)
    envs = [spa_marl.FlockingEnv(render_mode="rgb_array") for _ in range(2)]
    for i, env in enumerate(envs):
        env.reset(seed=4 + i)
    states, frames = vec.call("state"), vec.render()
    assert len(states) == len(frames) == 2
    for i, env in enumerate(envs):
        np.testing.assert_array_equal(states[i], env.state())
        np.testing.assert_array_equal(frames[i], env.render())
    with pytest.warns(UserWarning, match="render_mode"):
        vec_none = spa_marl.FlockingVecEnv(1)
        vec_none.reset(seed=0)
        assert vec_none.render() is None


def test_vec_close():
    vec = spa_marl.FlockingVecEnv(2)
    vec.reset(seed=0)
    assert not vec.closed
    vec.close()
    vec.close()
    assert vec.closed
    for call in (lambda: vec.reset(seed=0), lambda: vec.step(np.zeros((2, 3, ACT))), vec.render,
                 lambda: vec.call("state"), lambda: vec.get_attr("metadata")):
        with pytest.raises(RuntimeError, match="close"):
            call()


def test_two_threads_stepping_one_vec_env_is_refused_not_a_race():
    vec = spa_marl.FlockingVecEnv(4096, dtype=np.float64)  # a step takes ~ms with the GIL released
    ref = spa_marl.FlockingVecEnv(4096, dtype=np.float64)
    vec.reset(seed=0)
    ref.reset(seed=0)
    actions = np.random.default_rng(1).uniform(-1, 1, (4096, 3, ACT))
    errors, done = [], threading.Event()
    steps = {"other": 0}

    def other():
        while not done.is_set():
            try:
                vec.step(actions)
                steps["other"] += 1
            except RuntimeError as e:
                errors.append(str(e))

    thread = threading.Thread(target=other)
    thread.start()
    mine = 0
    try:
        for _ in range(200):
            try:
                vec.step(actions)
                mine += 1
            except RuntimeError as e:
                errors.append(str(e))
            if errors and mine and steps["other"]:
                break
    finally:
        done.set()
        thread.join()
    assert errors and all("another thread" in e for e in errors)
    # every step that ran, ran whole: the envs are where as many serial steps put them
    for _ in range(mine + steps["other"]):
        ref.step(actions)
    np.testing.assert_array_equal(vec.call("state"), ref.call("state"))


# --- the real thing, where the packages are importable ----------------------------------------

def test_pettingzoo_own_api_tests_pass():
    run_pettingzoo_tests(spa_marl.FlockingEnv)


def test_gymnasium_vector_wrappers_accept_the_vec_env():
    gymnasium = pytest.importorskip("gymnasium")
    from gymnasium.wrappers.vector import DictInfoToList, RecordEpisodeStatistics

    vec = spa_marl.FlockingVecEnv(4, dtype=np.float64, team_reward=True)
    assert isinstance(vec, gymnasium.vector.VectorEnv)
    assert isinstance(vec.single_observation_space, gymnasium.spaces.Box)
    assert isinstance(spa_marl.FlockingEnv().observation_space("agent_0"), gymnasium.spaces.Box)
    stats = RecordEpisodeStatistics(vec)
    stats.reset(seed=0)
    stats.action_space.seed(0)
    returns = np.zeros(4)
    episodes = []
    for _ in range(250):
        _, rewards, terminated, truncated, infos = stats.step(stats.action_space.sample())
        returns += rewards
        for i in np.flatnonzero(terminated | truncated):
            assert infos["_episode"][i]
            assert infos["episode"]["r"][i] == pytest.approx(returns[i])
            assert infos["episode"]["l"][i] == infos["final_info"]["length"][i]
            episodes.append(i)
            returns[i] = 0.0
    assert len(episodes) >= 4 and len(stats.return_queue) == len(episodes)
    listed = DictInfoToList(spa_marl.FlockingVecEnv(2))
    _, infos = listed.reset(seed=0)
    _, _, _, _, infos = listed.step(np.zeros((2, 3, ACT), dtype=np.float32))
    assert isinstance(infos, list) and len(infos) == 2 and "outcome" in infos[0]


def test_without_the_packages_our_own_classes_have_the_members():
    """The package imports with NumPy alone: pettingzoo and gymnasium hidden from a child."""
    run_without_packages(
        "import numpy as np, spa_marl\n"
        "env = spa_marl.FlockingEnv()\n"
        "assert type(env).__mro__[1] is object and type(env.observation_space('agent_0')) is spa_marl.Box\n"
        "vec = spa_marl.FlockingVecEnv(2)\n"
        "assert type(vec).__mro__[1] is object and type(vec.observation_space) is spa_marl.Box\n"
        "assert vec.metadata['autoreset_mode'] is spa_marl.AutoresetMode.SAME_STEP\n"
        "obs, infos = vec.reset(seed=0)\n"
        "assert vec.observation_space.contains(obs) and vec.action_space.contains(vec.action_space.sample())\n"
        "print('ok')\n"
    )
