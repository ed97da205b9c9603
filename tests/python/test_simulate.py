"""simulate and evaluate from Python give the C++ engine's numbers: the golden static PID and
the authors' CIRL policy, bit for bit against the CLI."""

import numpy as np
import pytest

from conftest import PAPER, read_json, read_trajectory, run_cli

# The reference implementation's total of the static PID on the normal test scenario, and the
# tolerance of the C++ test of the same run (tests/cli/cli_test.cpp).
REFERENCE_TOTAL = 1.8639925169441969


def test_static_pid_golden_total(static_pid):
    result = static_pid.simulate(noise=False)
    assert result["controller"] == "static_pid"
    assert result["scenario"] == "test"
    assert result["steps"] == 119
    assert result["total_cost"] == pytest.approx(REFERENCE_TOTAL, rel=1e-6)
    assert result["reward"] == -result["total_cost"]


def test_simulate_matches_the_cli_bit_for_bit(static_pid, tmp_path):
    run_cli("simulate", PAPER / "static_pid.yaml", "--out", tmp_path / "cli", "--seed", 4)
    cli = read_json(tmp_path / "cli" / "summary.json")
    result = static_pid.simulate(seed=4)
    assert result["total_cost"] == cli["total_cost"]
    cli_trajectory = read_trajectory(tmp_path / "cli" / "trajectory.csv")
    assert list(result["trajectory"]) == list(cli_trajectory)
    for name, column in cli_trajectory.items():
        np.testing.assert_array_equal(result["trajectory"][name], column, err_msg=name)


def test_trajectory_is_a_dict_of_numpy_columns(static_pid):
    trajectory = static_pid.simulate(noise=False)["trajectory"]
    assert list(trajectory)[:5] == ["sub_episode", "step", "time [min]", "Cb_sp", "V_sp"]
    assert trajectory["cost"].shape == (119,)
    assert trajectory["cost"].dtype == np.float64
    assert trajectory["step"][-1] == 118.0
    assert trajectory["cost"].sum() == pytest.approx(REFERENCE_TOTAL, rel=1e-6)


def test_files_are_written_only_when_asked(static_pid, tmp_path, gainsched):
    static_pid.simulate(noise=False)
    assert list(tmp_path.iterdir()) == []
    static_pid.simulate(noise=False, out=tmp_path / "run")
    assert sorted(p.name for p in (tmp_path / "run").iterdir()) == ["summary.json", "trajectory.csv"]
    with pytest.raises(gainsched.ConfigError, match="exists: pass force=True"):
        static_pid.simulate(noise=False, out=tmp_path / "run")
    static_pid.simulate(noise=False, out=tmp_path / "run", force=True)


@pytest.mark.parametrize(
    "experiment, controller, scenario, readme_mean",
    [
        ("cirl_disturbance.yaml", "cirl_dist", "test_disturbance", -1.37845),
        ("cirl_disturbance.yaml", "cirl_highop", "test_high_op", -2.06649),
        ("pure_rl_disturbance.yaml", "rl_dist", "test_disturbance", -1.76561),
    ],
)
def test_authors_policies_give_the_cli_rewards(gainsched, tmp_path, experiment, controller,
                                               scenario, readme_mean):
    run_cli("evaluate", PAPER / experiment, "--controller", controller, "--scenario", scenario,
            "--reps", 10, "--out", tmp_path / "cli")
    cli = read_json(tmp_path / "cli" / "summary.json")
    result = gainsched.Experiment(PAPER / experiment).evaluate(controller, scenario=scenario, reps=10)
    assert result["rewards"] == cli["rewards"]
    assert result["reward_mean"] == cli["reward_mean"]
    assert result["reward_std"] == cli["reward_std"]
    # The README's table (6 significant digits) comes from the same command.
    assert result["reward_mean"] == pytest.approx(readme_mean, abs=5e-6)


def test_policy_file_replaces_the_weights(cirl, tmp_path):
    policy = PAPER / "policies"
    files = sorted(policy.glob("*.json"))
    assert files, "examples/cstr_paper/policies holds the authors' policies"
    result = cirl.evaluate("cirl_dist", scenario="test_disturbance", reps=2)
    run_cli("evaluate", PAPER / "cirl_disturbance.yaml", "--controller", "cirl_dist", "--scenario",
            "test_disturbance", "--reps", 2, "--policy", files[0], "--allow-foreign-policy",
            "--out", tmp_path / "cli")
    cli = read_json(tmp_path / "cli" / "summary.json")
    with pytest.warns(UserWarning, match="has no record of what it was trained for"):
        loaded = cirl.evaluate("cirl_dist", scenario="test_disturbance", reps=2,
                               policy=str(files[0]), allow_foreign_policy=True)
    assert loaded["rewards"] == cli["rewards"]
    assert len(result["rewards"]) == 2
