"""The Gymnasium 1.x contract of gainsched.Env and VectorEnv, tested without Gymnasium (CI has
none): the vector info layout and its masks, same-step autoreset against a hand-rolled loop over
Envs, per-copy seeds, pickling and deep copies that continue identically, dtype, action and
observation normalisation, the warm-up and clipping flags, custom rewards, render and the
registered ids. test_gymnasium.py runs Gymnasium's own checker and wrappers where it is
importable."""

import copy
import pickle

import numpy as np
import pytest
from conftest import PAPER, SOURCE

CIRL = dict(scenario="test_disturbance", action="pid_gains", like="cirl_dist")


def run(env, actions, seed):
    """Every (observation, reward, terminated, truncated, info) of an episode from reset(seed)."""
    first = env.reset(seed=seed)
    return first, [env.step(action) for action in actions]


def assert_same_steps(a, b):
    assert len(a) == len(b)
    for k, (x, y) in enumerate(zip(a, b)):
        np.testing.assert_array_equal(x[0], y[0], err_msg=f"observation {k}")
        assert x[1:4] == y[1:4], k
        assert x[4]["cost"] == y[4]["cost"] and x[4]["step"] == y[4]["step"], k
        np.testing.assert_array_equal(x[4]["state"], y[4]["state"])


def test_vector_env_is_a_gymnasium_1x_vector_env(gainsched, cirl):
    vector = gainsched.VectorEnv(cirl, 2, **CIRL)
    assert vector.metadata["autoreset_mode"] is gainsched.AutoresetMode.SAME_STEP
    assert gainsched.AutoresetMode.SAME_STEP.value == "SameStep"
    assert vector.spec is None and vector.render_mode is None and vector.closed is False
    assert vector.unwrapped is vector and vector.render() is None
    vector.reset(seed=4)
    assert vector.np_random_seed == 4
    np.testing.assert_array_equal(vector.np_random.integers(10, size=3),
                                  np.random.default_rng(4).integers(10, size=3))
    assert vector.get_attr("action_names") == (vector.action_names,) * 2
    assert vector.call("episode_seed") == (4, 5)
    vector.set_attr("label", ["a", "a"])
    assert vector.get_attr("label") == ("a", "a")
    with pytest.raises(ValueError, match="share their settings"):
        vector.set_attr("label", ["a", "b"])
    vector.close()
    assert vector.closed is True
    vector.close()  # a second close does nothing
    if gainsched.spaces.HAVE_GYMNASIUM:  # pragma: no cover
        import gymnasium

        assert isinstance(vector, gymnasium.vector.VectorEnv)


def test_env_has_the_gymnasium_1x_attributes(gainsched, cirl):
    env = gainsched.Env(cirl, **CIRL)
    assert env.spec is None and env.unwrapped is env and env.render_mode is None
    env.reset(seed=9)
    assert env.np_random_seed == 9
    assert env.render() is None
    assert env.metadata["render_modes"] == ["rgb_array"]


def test_vector_reset_seeds_each_copy(gainsched, cirl):
    vector = gainsched.VectorEnv(cirl, 3, **CIRL)
    env = gainsched.Env(cirl, **CIRL)
    observations, info = vector.reset(seed=[7, 100, 3])
    np.testing.assert_array_equal(info["seed"], [7, 100, 3])
    np.testing.assert_array_equal(info["_seed"], [True, True, True])
    for i, seed in enumerate([7, 100, 3]):
        np.testing.assert_array_equal(observations[i], env.reset(seed=seed)[0])
    _, info = vector.reset(seed=[None, 5, None])
    assert info["seed"][1] == 5 and info["seed"][0] != info["seed"][2]
    _, info = vector.reset(seed=np.int64(11))
    np.testing.assert_array_equal(info["seed"], [11, 12, 13])
    with pytest.raises(ValueError, match=r"2 seeds for 3 environments"):
        vector.reset(seed=[1, 2])


def test_vector_info_layout_step_by_step_against_a_loop_over_envs(gainsched, cirl):
    count = 2
    vector = gainsched.VectorEnv(cirl, count, **CIRL)
    envs = [gainsched.Env(cirl, **CIRL) for _ in range(count)]
    steps = envs[0].steps_per_episode
    actions = np.random.default_rng(6).uniform(-1.2, 1.2, size=(steps + 3, count, 6))
    _, info = vector.reset(seed=[40, 41])
    for i, env in enumerate(envs):
        env.reset(seed=40 + i)
    step_keys = {"cost", "_cost", "warmup", "_warmup", "clipped", "_clipped"}
    for k, step_actions in enumerate(actions):
        observations, rewards, terminated, truncated, info = vector.step(step_actions)
        results = [env.step(step_actions[i]) for i, env in enumerate(envs)]
        for i, (observation, reward, env_terminated, env_truncated, env_info) in enumerate(results):
            assert rewards[i] == reward and terminated[i] == env_terminated, (k, i)
            assert truncated[i] == env_truncated is False
            for key in ("cost", "warmup", "clipped"):
                assert info[key][i] == env_info[key], (k, key)
                assert info[f"_{key}"][i]
        if k != steps - 1:
            assert set(info) == step_keys, k
            for i, result in enumerate(results):
                np.testing.assert_array_equal(observations[i], result[0])
            continue
        # The last step: every copy ended, was reset in the same step (same-step autoreset).
        assert set(info) == step_keys | {"final_obs", "_final_obs", "final_info", "_final_info",
                                         "final_observation", "seed", "_seed"}
        np.testing.assert_array_equal(info["_final_obs"], [True, True])
        np.testing.assert_array_equal(info["_final_info"], [True, True])
        assert info["final_obs"].dtype == object and info["final_obs"].shape == (count,)
        assert set(info["final_info"]) == step_keys
        for i, env in enumerate(envs):
            np.testing.assert_array_equal(info["final_obs"][i], results[i][0])
            assert info["final_info"]["cost"][i] == results[i][4]["cost"]
            first, _ = env.reset(seed=int(info["seed"][i]))
            np.testing.assert_array_equal(observations[i], first)


def test_warmup_steps_are_flagged_and_ignore_the_action(gainsched, cirl):
    # The paper preset: 2 warm-up steps of each sub-episode apply Tc = 302, Fin = 99.
    env = gainsched.Env(cirl, **CIRL)
    env.reset(seed=1)
    flags = []
    for _ in range(env.steps_per_episode):
        *_, info = env.step(np.zeros(6))
        flags.append(info["warmup"])
    assert flags[:3] == [True, True, False] and sum(flags) == 2 * len(
        cirl.scenario_steps("test_disturbance"))
    a = gainsched.Env(cirl, **CIRL)
    b = gainsched.Env(cirl, **CIRL)
    a.reset(seed=2)
    b.reset(seed=2)
    for _ in range(2):
        assert a.step(np.full(6, -1.0))[1] == b.step(np.full(6, 1.0))[1]
    assert a.step(np.full(6, -1.0))[1] != b.step(np.full(6, 1.0))[1]


def test_out_of_box_actions_are_clipped_and_flagged(gainsched, static_pid, cirl):
    env = gainsched.Env(static_pid, scenario="test", noise=False)
    twin = gainsched.Env(static_pid, scenario="test", noise=False)
    env.reset(seed=0)
    twin.reset(seed=0)
    for _ in range(3):
        beyond = env.step(np.array([500.0, 90.0]))
        bounds = twin.step(np.array([450.0, 99.0]))
        assert beyond[4]["clipped"] and not bounds[4]["clipped"]
        np.testing.assert_array_equal(beyond[0], bounds[0])
        assert beyond[1] == bounds[1]
    gains = gainsched.Env(cirl, **CIRL)
    gains_twin = gainsched.Env(cirl, **CIRL)
    gains.reset(seed=3)
    gains_twin.reset(seed=3)
    for _ in range(4):
        beyond, bounds = gains.step(np.full(6, 3.0)), gains_twin.step(np.full(6, 1.0))
        assert beyond[1] == bounds[1] and beyond[4]["clipped"] and not bounds[4]["clipped"]


def test_float32_observations_are_the_float64_ones_rounded(gainsched, cirl):
    env = gainsched.Env(cirl, **CIRL, dtype=np.float32)
    plain = gainsched.Env(cirl, **CIRL)
    assert env.observation_space.dtype == env.action_space.dtype == np.float32
    actions = np.random.default_rng(0).uniform(-1, 1, size=(env.steps_per_episode, 6))
    (first, _), steps = run(env, actions.astype(np.float32), 5)
    (plain_first, _), plain_steps = run(plain, actions.astype(np.float32).astype(np.float64), 5)
    assert first.dtype == np.float32
    np.testing.assert_array_equal(first, plain_first.astype(np.float32))
    for step, plain_step in zip(steps, plain_steps):
        assert step[0].dtype == np.float32
        np.testing.assert_array_equal(step[0], plain_step[0].astype(np.float32))
        assert step[1] == plain_step[1]
    assert steps[-1][2]  # the terminal observation too
    with pytest.raises(ValueError, match="expected a floating-point type"):
        gainsched.Env(cirl, **CIRL, dtype=np.int32)


def test_normalised_actions_map_onto_the_input_bounds(gainsched, static_pid):
    # Tc in [290, 450], Fin in [99, 105] (the CSTR's input bounds).
    env = gainsched.Env(static_pid, scenario="test", normalize_actions=True)
    plain = gainsched.Env(static_pid, scenario="test")
    np.testing.assert_array_equal(env.action_space.low, [-1, -1])
    np.testing.assert_array_equal(env.action_space.high, [1, 1])
    np.testing.assert_array_equal(env.physical_action([-1, 1]), [290.0, 105.0])
    np.testing.assert_array_equal(env.physical_action([0, 0]), [370.0, 102.0])
    np.testing.assert_array_equal(env.physical_action([0.5, -0.5]), [410.0, 100.5])
    a = np.random.default_rng(1).uniform(-1, 1, size=(20, 2))
    u = 370.0 + 80.0 * a[:, 0], 102.0 + 3.0 * a[:, 1]
    (_, _), steps = run(env, a, 3)
    (_, _), plain_steps = run(plain, np.column_stack(u), 3)
    assert_same_steps(steps, plain_steps)


def test_normalised_observations_scale_the_declared_ranges(gainsched, static_pid, cirl):
    # The CSTR declares only physical ranges ([0, inf) and T unbounded): nothing to scale by.
    unbounded = gainsched.Env(static_pid, scenario="test", normalize_observations=True)
    np.testing.assert_array_equal(unbounded.observation_space.low, np.full(7, -np.inf))
    ranges = {"Ca": (0, 1), "Cb": (0, 1), "T": (350, 390), "V": (90, 102)}
    env = gainsched.Env(static_pid, scenario="test", normalize_observations=ranges)
    plain = gainsched.Env(static_pid, scenario="test")
    assert env.observation_names == ["Ca", "Cb", "Cc", "T", "V", "Cb_sp", "V_sp"]
    lower = np.array([0, 0, -np.inf, 350, 90, 0, 90])
    upper = np.array([1, 1, np.inf, 390, 102, 1, 102])
    finite = np.isfinite(lower)
    np.testing.assert_array_equal(env.observation_space.low, np.where(finite, -1.0, -np.inf))
    np.testing.assert_array_equal(env.observation_space.high, np.where(finite, 1.0, np.inf))
    actions = np.tile([300.0, 100.0], (plain.steps_per_episode, 1))
    (first, _), steps = run(env, actions, 2)
    (plain_first, _), plain_steps = run(plain, actions, 2)
    for seen, raw in [(first, plain_first)] + [(s[0], p[0]) for s, p in zip(steps, plain_steps)]:
        scaled = np.where(finite, 2 * (raw - lower) / np.where(finite, upper - lower, 1) - 1, raw)
        np.testing.assert_allclose(seen, np.clip(scaled, env.observation_space.low,
                                                 env.observation_space.high), rtol=0, atol=1e-12)
        assert env.observation_space.contains(seen)
    np.testing.assert_allclose(steps[0][0][3], np.clip((plain_steps[0][0][3] - 370) / 20, -1, 1),
                               rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="'X' is not a state or input of the plant"):
        gainsched.Env(static_pid, normalize_observations={"X": (0, 1)})
    # cirl's features are (x - low) / (high - low) of their declared ranges: 2 f - 1.
    features = gainsched.Env(cirl, **CIRL, normalize_observations=True)
    raw_features = gainsched.Env(cirl, **CIRL)
    np.testing.assert_array_equal(features.observation_space.low, np.full(15, -1.0))
    seen, _ = features.reset(seed=1)
    raw, _ = raw_features.reset(seed=1)
    np.testing.assert_allclose(seen, np.clip(2 * raw - 1, -1, 1), rtol=0, atol=1e-15)


def test_reward_callable_sees_what_the_agent_saw(gainsched, cirl):
    calls = []

    def reward(obs, action, next_obs, info):
        calls.append((obs.copy(), np.array(action), next_obs.copy(), dict(info)))
        return -2.0 * info["cost"] + 1.0

    env = gainsched.Env(cirl, **CIRL, reward=reward)
    observation, _ = env.reset(seed=0)
    actions = [np.full(6, 0.1), np.full(6, -0.2), np.full(6, 0.3)]
    for action in actions:
        next_observation, r, _, _, info = env.step(action)
        obs, seen_action, seen_next, seen_info = calls[-1]
        np.testing.assert_array_equal(obs, observation)
        np.testing.assert_array_equal(seen_action, action)
        np.testing.assert_array_equal(seen_next, next_observation)
        assert r == -2.0 * info["cost"] + 1.0 and seen_info["cost"] == info["cost"]
        observation = next_observation
    vector = gainsched.VectorEnv(cirl, 2, **CIRL, reward=lambda o, a, n, i: i["cost"])
    vector.reset(seed=0)
    _, rewards, *_, info = vector.step(np.zeros((2, 6)))
    np.testing.assert_array_equal(rewards, info["cost"])
    with pytest.raises(TypeError, match="expected None or a callable"):
        gainsched.Env(cirl, **CIRL, reward="cost")


def test_experiment_pickles_and_deep_copies(gainsched, static_pid):
    text = (PAPER / "static_pid.yaml").read_text()
    experiments = [
        static_pid,
        gainsched.Experiment.parse(text, source=str(PAPER / "static_pid.yaml")),
        gainsched.Experiment(text.replace("name: cstr_static_pid", "name: from_text")),
        gainsched.Experiment.load(PAPER / "static_pid.yaml"),
    ]
    expected = static_pid.simulate(noise=False)["total_cost"]
    for experiment in experiments:
        for twin in (pickle.loads(pickle.dumps(experiment)), copy.deepcopy(experiment)):
            assert twin is not experiment and twin.name == experiment.name
            assert twin.simulate(noise=False)["total_cost"] == expected


@pytest.mark.parametrize("use", ["pickle", "deepcopy"])
def test_env_copies_continue_exactly(gainsched, cirl, use):
    env = gainsched.Env(cirl, **CIRL, dtype=np.float32, normalize_observations=True, record=True)
    actions = np.random.default_rng(3).uniform(-1, 1, size=(env.steps_per_episode, 6))
    env.reset(seed=12)
    env.action_space.seed(5)
    for action in actions[:50]:
        env.step(action)
    twin = pickle.loads(pickle.dumps(env)) if use == "pickle" else copy.deepcopy(env)
    assert twin.observation_space == env.observation_space and twin.episode_seed == 12
    assert_same_steps([twin.step(a) for a in actions[50:]], [env.step(a) for a in actions[50:]])
    for name, column in env.trajectory().items():
        np.testing.assert_array_equal(twin.trajectory()[name], column, err_msg=name)
    # The generators travel too: the next unseeded episodes and samples are the same.
    assert twin.reset()[1]["seed"] == env.reset()[1]["seed"]
    np.testing.assert_array_equal(twin.action_space.sample(), env.action_space.sample())
    fresh = pickle.loads(pickle.dumps(gainsched.Env(cirl, **CIRL)))  # never reset
    assert fresh.episode_seed is None


def test_vector_env_copies_continue_exactly(gainsched, cirl):
    vector = gainsched.VectorEnv(cirl, 2, **CIRL)
    steps = vector.steps_per_episode
    actions = np.random.default_rng(4).uniform(-1, 1, size=(steps + 10, 2, 6))
    vector.reset(seed=[3, 8])
    for a in actions[:30]:
        vector.step(a)
    twin = pickle.loads(pickle.dumps(vector))
    deep = copy.deepcopy(vector)
    for a in actions[30:]:
        results = [v.step(a) for v in (vector, twin, deep)]
        for other in results[1:]:
            for x, y in zip(results[0][:4], other[:4]):
                np.testing.assert_array_equal(x, y)
            assert set(results[0][4]) == set(other[4])


def test_a_reward_that_does_not_pickle_is_named(gainsched, cirl):
    env = gainsched.Env(cirl, **CIRL, reward=lambda o, a, n, i: 0.0)
    try:
        import cloudpickle  # noqa: F401
    except ImportError:
        with pytest.raises(TypeError, match=r"cannot pickle Env\(reward=...\) <function"):
            pickle.dumps(env)
    else:  # pragma: no cover - cloudpickle carries the lambda
        assert pickle.loads(pickle.dumps(env)).step is not None


def test_render(gainsched, cirl):
    env = gainsched.Env(cirl, **CIRL, render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(5):
        env.step(np.zeros(6))
    with pytest.raises(ValueError, match="expected None or 'rgb_array'"):
        gainsched.Env(cirl, **CIRL, render_mode="human")
    with pytest.raises(ValueError, match="make the Env with render_mode='rgb_array'"):
        gainsched.Env(cirl, **CIRL).render(mode="rgb_array")
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="Env.render\\(\\) draws with matplotlib"):
            env.render()
        return
    image = env.render()  # pragma: no cover - matplotlib is optional
    assert image.shape == (480, 640, 3) and image.dtype == np.uint8
    assert image.min() < image.max()


def test_registered_ids_are_the_shipped_case_studies(gainsched):
    ids = gainsched.env_ids(SOURCE / "examples")
    assert list(ids)[:3] == ["gainsched/CSTR-SetpointTracking-v0",
                             "gainsched/CSTR-SetpointTracking-CIRL-v0",
                             "gainsched/CSTR-DisturbanceRejection-v0"]
    assert len(ids) == 13 and "gainsched/VanDeVusse-v0" in ids
    for env_id, kwargs in ids.items():
        env = gainsched.Env(**kwargs)
        observation, _ = env.reset(seed=0)
        assert env.observation_space.contains(observation), env_id
        assert env.step(env.action_space.sample())[1] <= 0.0, env_id
    with pytest.raises(FileNotFoundError, match="not gainsched's examples folder"):
        gainsched.env_ids(SOURCE / "docs")
    if not gainsched.spaces.HAVE_GYMNASIUM:
        with pytest.raises(ImportError, match="register_envs\\(\\) registers with Gymnasium"):
            gainsched.register_envs(SOURCE / "examples")
