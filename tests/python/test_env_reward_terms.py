"""Env(reward=cost terms) (issue 30): loop.cost replaced by the terms given, from a dict or a
YAML file, checked against the closed form on the first-order lag; and VectorEnv.render."""

import math

import numpy as np
import pytest
from conftest import SOURCE

FILE = SOURCE / "examples" / "first_order" / "constraints.yaml"
DT = 0.1


def rewards(env, actions):
    env.reset(seed=0)
    return [env.step(np.array([a]))[1] for a in actions]


@pytest.fixture(scope="module")
def experiment(gainsched):
    return gainsched.Experiment(FILE)


def test_cost_terms_give_the_closed_form(gainsched, experiment):
    terms = {"setpoint_error": {"x": 2.0}, "input_change": {"u": 0.5}}
    env = gainsched.Env(experiment, scenario="step", noise=False, reward=terms)
    got = rewards(env, [1.5] * 30)
    for k, reward in enumerate(got):
        # cost_k = 2 (2.4 - x_k)^2 + 0.5 (u_k - u_{k-1})^2; x_k = 3 (1 - exp(-k dt / 0.5)),
        # u_{-1} = 0 (the plant's nominal input), u_k = 1.5.
        x = 3.0 * (1.0 - math.exp(-k * DT / 0.5))
        move = 1.5 if k == 0 else 0.0
        assert reward == pytest.approx(-(2.0 * (2.4 - x) ** 2 + 0.5 * move**2), abs=1e-9), k
    # The experiment's own cost (x weight 1, no input term) is not the one used.
    plain = rewards(gainsched.Env(experiment, scenario="step", noise=False), [1.5] * 30)
    assert plain[5] == pytest.approx(-(2.4 - 3.0 * (1.0 - math.exp(-1.0))) ** 2, abs=1e-9)
    assert env.experiment.simulate("hold", scenario="step")["total_cost"] == pytest.approx(
        -sum(got), abs=1e-9)


def test_cost_terms_from_a_yaml_file(gainsched, experiment, tmp_path):
    file = tmp_path / "reward.yaml"
    file.write_text("loop:\n  cost:\n    setpoint_error: {x: 2.0}\n    input_change: {u: 0.5}\n")
    from_file = rewards(gainsched.Env(experiment, scenario="step", noise=False,
                                      reward=str(file)), [1.5] * 30)
    terms = {"setpoint_error": {"x": 2.0}, "input_change": {"u": 0.5}}
    from_dict = rewards(gainsched.Env(experiment, scenario="step", noise=False,
                                      reward=terms), [1.5] * 30)
    assert from_file == from_dict
    vector = gainsched.VectorEnv(experiment, 2, scenario="step", noise=False, reward=terms)
    vector.reset(seed=0)
    assert list(vector.step(np.full((2, 1), 1.5))[1]) == [from_dict[0]] * 2


def test_cost_terms_refused(gainsched, experiment):
    with pytest.raises(ValueError, match="unknown cost term"):
        gainsched.Env(experiment, scenario="step", reward={"tracking": {"x": 1.0}})
    with pytest.raises(ValueError, match="must map names to weights"):
        gainsched.Env(experiment, scenario="step", reward={"setpoint_error": [1.0]})
    with pytest.raises(gainsched.ConfigError, match="loop.cost"):
        gainsched.Env(experiment, scenario="step", reward={"setpoint_error": {"y": 1.0}})
    with pytest.raises(TypeError, match="cost terms"):
        gainsched.Env(experiment, scenario="step", reward=3)


def test_vector_render_gives_each_copys_image(gainsched, experiment):
    plain = gainsched.VectorEnv(experiment, 2, scenario="step")
    assert plain.render() is None
    vector = gainsched.VectorEnv(experiment, 2, scenario="step", render_mode="rgb_array")
    assert vector.metadata["render_modes"] == ["rgb_array"]
    vector.reset(seed=0)
    for _ in range(5):
        vector.step(np.array([[1.5], [0.5]]))
    trajectory = vector.trajectory(1)
    np.testing.assert_array_equal(trajectory["u"], [0.5] * 5)
    assert len(vector.trajectory(0)["x"]) == 5
    pytest.importorskip("matplotlib")
    images = vector.render()
    assert isinstance(images, tuple) and len(images) == 2
    assert images[0].shape == (480, 640, 3) and images[0].dtype == np.uint8
    assert not np.array_equal(images[0], images[1])
