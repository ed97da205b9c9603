"""gainsched's environments under the real Gymnasium 1.x: its env checker, gymnasium.make on the
registered ids, and its vector wrappers over VectorEnv (skipped without gymnasium: Debian does
not package it, so CI does not have it; test_env_gymnasium_contract.py tests the contract)."""

import warnings

import numpy as np
import pytest
from conftest import SOURCE

gymnasium = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402
from gymnasium.wrappers import vector as vector_wrappers  # noqa: E402

CIRL = dict(scenario="test_disturbance", action="pid_gains", like="cirl_dist")


@pytest.mark.parametrize("options", [
    dict(CIRL),
    dict(scenario="test_disturbance", action="inputs", like="cirl_dist"),
    dict(scenario="test_disturbance", action="inputs", like="cirl_dist", dtype=np.float32,
         normalize_actions=True, normalize_observations=True),
])
def test_check_env_passes(gainsched, cirl, options):
    env = gainsched.Env(cirl, **options)
    assert isinstance(env, gymnasium.Env)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env, skip_render_check=True)
    if options.get("normalize_observations"):  # then nothing is left to warn about
        assert [str(w.message) for w in caught] == []


def test_registered_ids_make_checked_envs(gainsched):
    ids = gainsched.register_envs(SOURCE / "examples")
    assert "gainsched/CSTR-SetpointTracking-CIRL-v0" in ids
    env = gymnasium.make("gainsched/CSTR-DisturbanceRejection-CIRL-v0", dtype=np.float32)
    assert env.unwrapped.spec.id == "gainsched/CSTR-DisturbanceRejection-CIRL-v0"
    observation, _ = env.reset(seed=0)
    terminated = False
    while not terminated:  # the passive checker watches the whole episode
        observation, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert not truncated and observation.dtype == np.float32


def test_vector_wrappers_accept_vector_env(gainsched, cirl):
    vector = gainsched.VectorEnv(cirl, 3, **CIRL)
    assert isinstance(vector, gymnasium.vector.VectorEnv)
    wrapped = vector_wrappers.RecordEpisodeStatistics(vector_wrappers.ClipAction(vector))
    wrapped.reset(seed=[1, 2, 3])
    totals = np.zeros(3)
    for _ in range(vector.steps_per_episode):
        _, rewards, terminated, truncated, info = wrapped.step(np.full((3, 6), 5.0))
        totals += rewards
    assert terminated.all() and "episode" in info
    np.testing.assert_allclose(info["episode"]["r"], totals, rtol=1e-12)
    np.testing.assert_array_equal(info["episode"]["l"], [vector.steps_per_episode] * 3)
    assert not info["clipped"].any()  # ClipAction clipped 5.0 to 1.0 before the env saw it


def test_vector_env_equals_sync_vector_env_over_envs(gainsched, cirl):
    count = 2
    vector = gainsched.VectorEnv(cirl, count, **CIRL)
    sync = gymnasium.vector.SyncVectorEnv(
        [lambda: gainsched.Env(cirl, **CIRL) for _ in range(count)],
        autoreset_mode=gymnasium.vector.AutoresetMode.SAME_STEP)
    actions = np.random.default_rng(0).uniform(-1, 1, size=(vector.steps_per_episode + 2, 2, 6))
    a, _ = vector.reset(seed=5)
    b, _ = sync.reset(seed=5)
    np.testing.assert_array_equal(a, b)
    for k, step_actions in enumerate(actions):
        ours = vector.step(step_actions)
        theirs = sync.step(step_actions)
        for x, y in zip(ours[:4], theirs[:4]):
            np.testing.assert_array_equal(x, y, err_msg=f"step {k}")
        if "final_obs" in theirs[4]:
            for i in range(count):
                np.testing.assert_array_equal(ours[4]["final_obs"][i], theirs[4]["final_obs"][i])
            np.testing.assert_array_equal(ours[4]["_final_obs"], theirs[4]["_final_obs"])
            np.testing.assert_array_equal(ours[4]["final_info"]["cost"],
                                          theirs[4]["final_info"]["cost"])


def test_constrained_env_under_the_checkers_and_wrappers(gainsched):
    constrained = gainsched.Experiment(SOURCE / "examples" / "first_order" / "constraints.yaml")
    options = dict(scenario="step", noise=False, constraint_penalty=10.0,
                   terminate_on_violation=True)
    check_env(gainsched.Env(constrained, **options), skip_render_check=True)
    # Copies that end apart (copy 0 on its violation at step 8, copy 1 at the scenario's end)
    # give RecordEpisodeStatistics one episode each, of their own lengths.
    vector = vector_wrappers.RecordEpisodeStatistics(
        gainsched.VectorEnv(constrained, 2, **options))
    vector.reset(seed=0)
    lengths = {}
    for _ in range(30):
        *_, info = vector.step(np.array([[1.5], [0.0]]))
        if "episode" in info:
            for i in np.flatnonzero(info["_episode"]):
                lengths.setdefault(int(i), int(info["episode"]["l"][i]))
    assert lengths == {0: 9, 1: 30}
