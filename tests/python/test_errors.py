"""Errors cross into Python as exceptions of distinct types, with the engine's messages, and
never take the interpreter down."""

import subprocess
import sys
import textwrap

import numpy as np
import pytest

from conftest import PAPER

BAD_KEY = textwrap.dedent(
    """\
    name: bad_key
    preset: paper
    loop:
      dtt: 0.1
    """
)


def test_config_error_names_file_line_and_key(gainsched, tmp_path):
    file = tmp_path / "bad.yaml"
    file.write_text(BAD_KEY)
    with pytest.raises(gainsched.ConfigError) as error:
        gainsched.Experiment(file)
    assert str(error.value).startswith(f"{file}:4:3: loop.dtt: unknown key 'dtt'")
    assert "did you mean 'dt'" in str(error.value)


def test_exception_types_are_distinct(gainsched):
    assert issubclass(gainsched.ConfigError, gainsched.Error)
    assert issubclass(gainsched.PluginNotFoundError, gainsched.PluginError)
    assert issubclass(gainsched.PluginFailure, gainsched.PluginError)
    assert issubclass(gainsched.Error, RuntimeError)
    assert not issubclass(gainsched.ConfigError, gainsched.PluginError)
    assert not issubclass(gainsched.IntegrationError, gainsched.ConfigError)


def test_missing_file(gainsched, tmp_path):
    with pytest.raises(gainsched.ConfigError, match="nowhere.yaml"):
        gainsched.Experiment(tmp_path / "nowhere.yaml")


def test_missing_plant_plugin_is_a_config_error_from_yaml_text(gainsched):
    with pytest.raises(gainsched.ConfigError, match=r"<string>:2:\d+: plant.plugin: no plant "
                                                    r"plugin named 'nope'"):
        gainsched.Experiment("name: x\nplant: {plugin: nope}\n")


def test_experiment_from_a_dict(gainsched):
    loop = {"measured": "Cb", "input": "Tc", "kp": 3.09, "tau_i": 0.034, "tau_d": 0.83}
    document = {"name": "from_dict", "preset": "paper",
                "controllers": {"pid": {"plugin": "pid", "settings": {"loops": [loop]}}}}
    with pytest.raises(gainsched.ConfigError, match=r"<dict>:\d+:\d+: controllers.pid.settings."
                                                    r"loops\[0\]: normalised gains need bounds.kp"):
        gainsched.Experiment(document)
    loop["bounds"] = {"kp": [-5, 25], "tau_i": [0, 20], "tau_d": [0.01, 10]}
    experiment = gainsched.Experiment(document)
    assert experiment.name == "from_dict"
    assert experiment.controllers == {"pid": "pid"}
    with pytest.raises(TypeError, match="expected a file name, YAML text or a dict, not int"):
        gainsched.Experiment(3)


def test_unknown_names(gainsched, static_pid):
    with pytest.raises(gainsched.ConfigError, match="nothing"):
        static_pid.simulate("nothing")
    with pytest.raises(gainsched.ConfigError, match="nowhere"):
        static_pid.simulate(scenario="nowhere")
    with pytest.raises(gainsched.ConfigError, match="training"):
        static_pid.train("static_pid")  # it has no training section


def test_a_failing_python_policy_is_a_plugin_failure(gainsched, static_pid):
    def policy(observation):
        raise ZeroDivisionError("the policy's own error")

    with pytest.raises(gainsched.PluginFailure) as error:
        static_pid.simulate(policy, noise=False)
    message = str(error.value)
    assert "plugin 'python' failed in scenario 'test', sub-episode 0, step 0" in message
    assert "the policy's own error" in message


def test_a_python_policy_with_the_wrong_size(gainsched, static_pid):
    with pytest.raises(gainsched.PluginFailure, match="returned 3 values where 2 numbers"):
        static_pid.simulate(lambda observation: [1.0, 2.0, 3.0], noise=False)


def test_a_python_policy_drives_the_loop(gainsched, static_pid):
    nominal = np.array([u["nominal"] for u in static_pid.plant.inputs])
    result = static_pid.simulate(lambda observation: nominal, noise=False)
    assert result["controller"] == "python"
    np.testing.assert_array_equal(result["trajectory"]["Tc"][-5:], nominal[0])


def test_bad_plant_arguments(gainsched, static_pid):
    plant = static_pid.plant
    with pytest.raises(ValueError, match=r"x: expected 5 values \(shape \(5,\) or \(batch, 5\)\), "
                                         r"got an array of shape \(4,\)"):
        plant.derivatives(0.0, np.zeros(4))
    with pytest.raises(ValueError, match="batches of 2 and 3 rows do not match"):
        plant.derivatives(0.0, np.ones((2, 5)), u=np.ones((3, 2)))


def test_the_interpreter_survives_an_integration_failure():
    # In a child interpreter, so that a crash would show as its exit status.
    script = textwrap.dedent(
        f"""\
        import gainsched
        e = gainsched.Experiment({str(PAPER / 'static_pid.yaml')!r})
        try:
            e.plant.derivatives(0.0, [float('nan')] * 5)
            e.simulate(lambda o: [float('nan'), 0.0], noise=False)
        except gainsched.Error as error:
            print(type(error).__name__)
        print("alive")
        """
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == "alive"
