"""A controller's `estimator:` from Python: simulate's trajectory gains the `_hat` columns, and
the Env's recorded trajectory the `_meas` ones, as `gainsched simulate` writes them."""

import numpy as np
import pytest
from conftest import SOURCE


@pytest.fixture()
def filtered(gainsched, tmp_path):
    """The dead-time example's PID, measured with noise, and the same PID behind an ekf."""
    path = tmp_path / "filtered.yaml"
    path.write_text(
        f"include: {SOURCE / 'examples' / 'first_order' / 'dead_time.yaml'}\nname: filtered\n"
        "loop: {measurements: {x: {std_dev: 0.1}}}\n"
        "scenarios: {short: {steps: 20, setpoints: {x: 1.0}}}\n"
        "controllers:\n  filtered_pid:\n    plugin: pid\n"
        "    settings: {loops: [{measured: x, input: u, kp: 0.71, tau_i: 0.5, tau_d: 0}]}\n"
        "    estimator: {plugin: ekf}\n")
    return gainsched.Experiment(path)


def test_simulate_gives_the_estimate(filtered):
    plain = filtered.simulate("static_pid", scenario="short", seed=1)["trajectory"]
    estimated = filtered.simulate("filtered_pid", scenario="short", seed=1)["trajectory"]
    assert "x_hat" not in plain
    assert list(estimated)[-2:] == ["x_meas", "x_hat"]
    # The same sensor noise for both; the filtered PID acts on the estimate, so the runs differ.
    assert not np.array_equal(plain["u"], estimated["u"])
    assert np.all(np.abs(estimated["x_hat"] - estimated["x_meas"]) < 0.5)


def test_the_env_trajectory_has_the_measured_columns(gainsched, filtered):
    env = gainsched.Env(filtered, scenario="short", action="inputs", noise=True, record=True)
    env.reset(seed=0)
    for _ in range(20):
        env.step(np.array([0.5]))
    trajectory = env.trajectory()
    assert "x_meas" in trajectory
    assert len(trajectory["x_meas"]) == 20
