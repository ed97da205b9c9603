"""gainsched.linear_analysis gives `gainsched analyze linear`'s linear.json."""

import math

import pytest

from conftest import PAPER, read_json, run_cli


def test_linear_analysis_matches_the_cli(gainsched, tmp_path):
    experiment = gainsched.Experiment(PAPER / "setpoint_tracking.yaml")
    result = gainsched.linear_analysis(experiment, "static_pid", {"Cb": 0.7, "V": 100.0})
    run_cli("analyze", "linear", PAPER / "setpoint_tracking.yaml", "--controller", "static_pid",
            "--at", "Cb=0.7", "--at", "V=100", "--out", tmp_path)
    assert result == read_json(tmp_path / "linear.json")
    cb = result["margins"][0]
    assert (cb["measured"], cb["input"]) == ("Cb", "Tc")
    # static_pid is normalised: its gains come back from [-1, 1] to the last bits.
    assert cb["gains"] == pytest.approx({"kp": 3.09, "tau_i": 0.034, "tau_d": 0.83}, rel=1e-12)
    assert cb["closed_loop_stable"] is True
    assert 4.5 < cb["gain_margin"] < 5.1
    assert math.isclose(cb["delay_margin_steps"], cb["delay_margin"] / result["dt"])
    steps = result["step_responses"][0]
    assert len(steps["time"]) == len(steps["closed_loop_output"])
    assert abs(steps["closed_loop_output"][-1] - 1.0) < 1e-2


def test_linear_analysis_needs_every_loops_value(gainsched):
    experiment = gainsched.Experiment(PAPER / "setpoint_tracking.yaml")
    try:
        gainsched.linear_analysis(experiment, "static_pid", {"Cb": 0.7})
    except gainsched.ConfigError as error:
        assert "--at V=VALUE is needed" in str(error)
    else:
        raise AssertionError("expected a ConfigError")
