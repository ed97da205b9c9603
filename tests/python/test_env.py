"""gainsched.Env: the Gymnasium contract, and the C++ closed loop reproduced step by step."""

import numpy as np
import pytest
from conftest import PAPER


def cirl_env(gainsched, cirl, **options):
    return gainsched.Env(cirl, scenario="test_disturbance", action="pid_gains", like="cirl_dist",
                         **options)


def rollout(env, actions, seed):
    observation, info = env.reset(seed=seed)
    rewards, observations = [], [observation]
    for action in actions:
        observation, reward, terminated, truncated, info = env.step(action)
        rewards.append(reward)
        observations.append(observation)
    return np.array(rewards), np.array(observations), terminated, truncated


def test_cirl_actions_reproduce_the_cpp_trajectory(gainsched, cirl):
    seed = 5
    cpp = cirl.simulate("cirl_dist", scenario="test_disturbance", seed=seed, noise=True)
    trajectory = cpp["trajectory"]
    actions = np.column_stack([trajectory[f"a{i}"] for i in range(6)])
    env = cirl_env(gainsched, cirl, record=True)
    assert env.action_names == ["kp_Cb", "tau_i_Cb", "tau_d_Cb", "kp_V", "tau_i_V", "tau_d_V"]
    rewards, _, terminated, truncated = rollout(env, actions, seed)
    assert terminated and not truncated
    assert len(rewards) == cpp["steps"] == env.steps_per_episode
    stepped = env.trajectory()
    assert list(stepped) == list(trajectory)
    for name in trajectory:
        np.testing.assert_array_equal(stepped[name], trajectory[name], err_msg=name)
    # Summed in the loop's order, the rewards are the run's total, to the bit.
    total = 0.0
    for reward in rewards:
        total += -reward
    assert total == cpp["total_cost"]


def test_cirl_observation_is_the_networks_input(gainsched, cirl):
    env = cirl_env(gainsched, cirl)
    assert env.observation_space.shape == (15,)
    assert env.observation_names[:4] == ["Cb[k]", "T[k]", "V[k]", "Cb[k-1]"]
    assert env.observation_names[-1] == "V_sp[k-2]"
    low, high = env.gain_bounds
    np.testing.assert_array_equal(low, [-5, 0, 0.01, 0, 0, 0.01])
    np.testing.assert_array_equal(high, [25, 20, 10, 1, 2, 1])


def test_plant_inputs_as_actions_reproduce_a_pid_run(gainsched, static_pid):
    cpp = static_pid.simulate(noise=False)["trajectory"]
    env = gainsched.Env(static_pid, scenario="test", action="inputs", noise=False, record=True)
    assert env.action_names == ["Tc", "Fin"]
    actions = np.column_stack([cpp["Tc"], cpp["Fin"]])
    rollout(env, actions, seed=0)
    stepped = env.trajectory()
    for name in ["Ca", "Cb", "Cc", "T", "V", "Tc", "Fin", "cost"]:
        np.testing.assert_array_equal(stepped[name], cpp[name], err_msg=name)


def test_reset_with_a_seed_twice_gives_the_same_episode(gainsched, cirl):
    env = cirl_env(gainsched, cirl)
    actions = np.random.default_rng(0).uniform(-1, 1, size=(env.steps_per_episode, 6))
    first = rollout(env, actions, seed=11)
    second = rollout(env, actions, seed=11)
    other = rollout(env, actions, seed=12)
    np.testing.assert_array_equal(first[0], second[0])
    np.testing.assert_array_equal(first[1], second[1])
    assert not np.array_equal(first[0], other[0])  # the noise differs with the seed


def test_gymnasium_contract(gainsched, cirl):
    env = cirl_env(gainsched, cirl)
    observation, info = env.reset(seed=1, options=None)
    assert isinstance(info, dict) and info["step"] == 0 and info["seed"] == 1
    assert observation.shape == env.observation_space.shape
    assert observation.dtype == env.observation_space.dtype == np.float64
    assert env.observation_space.contains(observation)
    space = env.action_space
    assert space.shape == (6,)
    assert np.all(space.low == -1.0) and np.all(space.high == 1.0)
    space.seed(3)
    action = space.sample()
    assert space.contains(action) and action in space
    assert not space.contains(np.full(6, 2.0))
    result = env.step(action)
    assert len(result) == 5
    observation, reward, terminated, truncated, info = result
    assert isinstance(reward, float) and reward < 0.0 and reward == -info["cost"]
    assert terminated is False and truncated is False
    assert info["step"] == 1
    if gainsched.spaces.HAVE_GYMNASIUM:  # pragma: no cover
        import gymnasium

        assert isinstance(env, gymnasium.Env)


def test_reset_without_a_seed_draws_it_from_np_random(gainsched, cirl):
    env = cirl_env(gainsched, cirl)
    env.reset(seed=7)
    _, info_a = env.reset()
    env.reset(seed=7)
    _, info_b = env.reset()
    assert info_a["seed"] == info_b["seed"] != 7


def test_inputs_action_space_is_the_input_bounds(gainsched, static_pid):
    env = gainsched.Env(static_pid, scenario="test")
    inputs = static_pid.plant.inputs
    np.testing.assert_array_equal(env.action_space.low, [u["lower"] for u in inputs])
    np.testing.assert_array_equal(env.action_space.high, [u["upper"] for u in inputs])
    assert env.observation_names == ["Ca", "Cb", "Cc", "T", "V", "Cb_sp", "V_sp"]


@pytest.mark.parametrize(
    "action, message",
    [
        (np.zeros(3), r"an action has shape \(6,\), not \(3,\)"),
        (np.zeros((1, 6)), r"an action has shape \(6,\), not \(1, 6\)"),
        (np.array([0, 0, np.nan, 0, 0, 0.0]), r"action 2 \(tau_d_Cb\) is nan: expected a finite"),
        (np.array([0, 0, 0, np.inf, 0, 0.0]), r"action 3 \(kp_V\) is inf: expected a finite"),
        (["a", "b", "c", "d", "e", "f"], r"an action must be an array of numbers"),
    ],
)
def test_bad_actions_raise_value_errors(gainsched, cirl, action, message):
    env = cirl_env(gainsched, cirl)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        env.step(action)
    env.step(np.zeros(6))  # the environment is still usable


def test_stepping_outside_an_episode_is_refused(gainsched, static_pid):
    env = gainsched.Env(static_pid, scenario="test", noise=False)
    with pytest.raises(RuntimeError, match=r"step\(\) before reset\(\)"):
        env.step(np.array([300.0, 100.0]))
    env.reset(seed=0)
    for _ in range(env.steps_per_episode):
        *_, terminated, _, _ = env.step(np.array([300.0, 100.0]))
    assert terminated
    with pytest.raises(RuntimeError, match=r"step\(\) after the episode's end"):
        env.step(np.array([300.0, 100.0]))


def test_pid_gains_need_a_controller_with_loops(gainsched, static_pid):
    with pytest.raises(gainsched.ConfigError, match="actions as PID gains need a controller"):
        gainsched.Env(static_pid, action="pid_gains")
    with pytest.raises(gainsched.ConfigError, match="action mode 'gains': expected 'inputs'"):
        gainsched.Env(static_pid, action="gains")


def test_vector_env_steps_like_separate_envs(gainsched, cirl):
    count = 3
    vector = gainsched.VectorEnv(cirl, count, scenario="test_disturbance", action="pid_gains",
                                 like="cirl_dist")
    assert vector.single_action_space.shape == (6,)
    assert vector.action_space.shape == (count, 6)
    single = cirl_env(gainsched, cirl)
    steps = single.steps_per_episode
    actions = np.random.default_rng(1).uniform(-1, 1, size=(steps, count, 6))
    observations, info = vector.reset(seed=20)
    assert observations.shape == (count, 15)
    rewards = []
    for k in range(steps):
        observations, reward, terminated, truncated, info = vector.step(actions[k])
        rewards.append(reward)
    assert terminated.all() and not truncated.any()
    assert "final_observation" in info  # and it reset itself
    rewards = np.array(rewards)
    for i in range(count):
        separate, *_ = rollout(single, actions[:, i, :], seed=20 + i)
        np.testing.assert_array_equal(rewards[:, i], separate)
    with pytest.raises(ValueError, match=r"the actions have shape \(3, 6\), not \(6,\)"):
        vector.step(np.zeros(6))


# The paper's disturbance test with one step more: what a controller sees at step 119 of it is
# what the 119-step scenario's terminal observation must be (the same schedules, the same noise).
LONGER = """\
name: longer
preset: paper
scenarios:
  longer:
    steps: 120
    setpoints: {Cb: 0.4, V: 100}
    disturbances: {Caf: {steps: [0, 71], values: [1.0, 1.75]}}
controllers:
  cirl_dist:
    plugin: cirl
    settings: {policy: policies/cirl_dist0.json}
"""

MODES = [
    ("pid_gains", "cirl_dist", [f"a{i}" for i in range(6)]),
    ("inputs", "cirl_dist", ["Tc", "Fin"]),
    ("inputs", "", ["Tc", "Fin"]),
]


@pytest.fixture(scope="module")
def longer(gainsched):
    return gainsched.Experiment.parse(LONGER, source=str(PAPER / "longer.yaml"))


def cirl_actions(cirl, columns, seed):
    trajectory = cirl.simulate("cirl_dist", scenario="test_disturbance", seed=seed,
                               noise=True)["trajectory"]
    return np.column_stack([trajectory[name] for name in columns])


@pytest.mark.parametrize("action, like, columns", MODES)
def test_terminal_observation_is_the_final_states(gainsched, cirl, longer, action, like, columns):
    seed = 3
    actions = cirl_actions(cirl, columns, seed)
    env = gainsched.Env(cirl, scenario="test_disturbance", action=action, like=like)
    twin = gainsched.Env(longer, scenario="longer", action=action, like=like)
    rewards, observations, terminated, _ = rollout(env, actions, seed)
    twin_rewards, twin_observations, twin_terminated, _ = rollout(twin, actions, seed)
    assert terminated and not twin_terminated
    np.testing.assert_array_equal(rewards, twin_rewards)
    np.testing.assert_array_equal(observations, twin_observations)
    # Neither zeros nor the observation the last action answered.
    assert np.any(observations[-1] != 0.0)
    assert np.any(observations[-1] != observations[-2])
    assert env.observation_space.contains(observations[-1])


def test_terminal_observation_without_features_is_the_last_rows_states_and_setpoints(
        gainsched, cirl):
    seed = 8
    env = gainsched.Env(cirl, scenario="test_disturbance", record=True)
    _, observations, terminated, _ = rollout(env, cirl_actions(cirl, ["Tc", "Fin"], seed), seed)
    assert terminated
    trajectory = env.trajectory()
    # The paper's noise enters the state, so the measurement is the recorded state.
    last_row = [trajectory[name][-1] for name in env.observation_names]
    np.testing.assert_array_equal(observations[-1], last_row)
    assert env.observation_names[-2:] == ["Cb_sp", "V_sp"]


@pytest.mark.parametrize("action, like, columns", MODES[:2])
def test_vector_env_final_obs_is_what_separate_envs_end_with(gainsched, cirl, action, like,
                                                             columns):
    count = 3
    vector = gainsched.VectorEnv(cirl, count, scenario="test_disturbance", action=action,
                                 like=like)
    envs = [gainsched.Env(cirl, scenario="test_disturbance", action=action, like=like)
            for _ in range(count)]
    steps = envs[0].steps_per_episode
    if action == "pid_gains":
        rng = np.random.default_rng(2)
        actions = rng.uniform(-1, 1, size=(2 * steps + 5, count, 6))
    else:
        taken = cirl_actions(cirl, columns, 1)
        actions = np.stack([np.tile(taken[k % steps], (count, 1)) for k in range(2 * steps + 5)])
    observations, info = vector.reset(seed=30)
    expected = [env.reset(seed=30 + i)[0] for i, env in enumerate(envs)]
    np.testing.assert_array_equal(observations, expected)
    ends = 0
    for k, step_actions in enumerate(actions):
        observations, rewards, terminated, truncated, info = vector.step(step_actions)
        ended = np.zeros(count, dtype=bool)
        finals = [None] * count
        for i, env in enumerate(envs):
            observation, reward, env_terminated, env_truncated, _ = env.step(step_actions[i])
            assert reward == rewards[i] and env_terminated == terminated[i], (k, i)
            assert env_truncated == truncated[i]
            ended[i] = env_terminated or env_truncated
            if ended[i]:
                finals[i] = observation
                observation, _ = env.reset(seed=int(info["seed"][i]))
            np.testing.assert_array_equal(observations[i], observation, err_msg=f"step {k}")
        if not ended.any():
            assert "final_obs" not in info and "_final_obs" not in info, k
            assert "final_observation" not in info, k
            continue
        ends += 1
        mask = info["_final_obs"]
        assert mask.dtype == np.bool_ and mask.shape == (count,)
        np.testing.assert_array_equal(mask, ended)
        final = info["final_obs"]
        assert final.dtype == object and final.shape == (count,)
        for i in range(count):
            if ended[i]:
                np.testing.assert_array_equal(final[i], finals[i], err_msg=f"step {k}")
                np.testing.assert_array_equal(info["final_observation"][i], finals[i])
            else:
                assert final[i] is None
    assert ends == 2
