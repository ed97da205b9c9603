"""gainsched.Env under `loop.measurements:`: the agent sees what a controller sees."""

import numpy as np
import pytest
from conftest import PAPER


@pytest.fixture()
def sensed(gainsched, tmp_path):
    """The paper's static PID with Cb measured two steps late, T and V ideally, Ca and Cc not."""
    path = tmp_path / "sensed.yaml"
    path.write_text(f"include: {PAPER / 'static_pid.yaml'}\nname: sensed\n"
                    "loop: {measurements: {Cb: {delay: 2}, T: {}, V: {}}}\n")
    return gainsched.Experiment(path)


def test_the_observation_is_the_measured_states_then_the_setpoints(gainsched, sensed):
    env = gainsched.Env(sensed, scenario="test", noise=False)
    assert env.observation_names == ["Cb", "T", "V", "Cb_sp", "V_sp"]
    assert env.observation_space.shape == (5,)


def test_the_agent_is_given_the_controllers_measurements(gainsched, sensed):
    cpp = sensed.simulate(noise=False)["trajectory"]
    env = gainsched.Env(sensed, scenario="test", action="inputs", noise=False, record=True)
    observation, _ = env.reset(seed=0)
    seen = [observation]
    for tc, fin in zip(cpp["Tc"], cpp["Fin"]):
        observation, *_ = env.step(np.array([tc, fin]))
        seen.append(observation)
    seen = np.array(seen[:-1])
    # The controller's measurements (the _meas columns) are the agent's observations, bit for bit.
    for i, name in enumerate(["Cb", "T", "V"]):
        np.testing.assert_array_equal(seen[:, i], cpp[name + "_meas"], err_msg=name)
    # Cb two steps late: the observation at step k is the state after step k - 3 (x_{k-2}).
    np.testing.assert_array_equal(seen[3:, 0], env.trajectory()["Cb"][:-3])
    np.testing.assert_array_equal(seen[1:, 1], env.trajectory()["T"][:-1])
    assert "Ca_meas" not in cpp
