"""run, steady_states and rga from Python give `gainsched run` and `gainsched analyze`'s
numbers."""

import numpy as np

from conftest import PAPER, read_json, read_trajectory, run_cli
from test_train import TRAINED

STUDY = TRAINED + """
run:
  controllers: [static_pid]
  test_scenarios: [test]
  seeds: 2
  reps: 2
  seed: 4
"""


def test_rga_matches_the_cli(static_pid, tmp_path):
    run_cli("analyze", "rga", PAPER / "static_pid.yaml", "--out", tmp_path)
    cli = read_json(tmp_path / "rga.json")
    result = static_pid.rga()
    np.testing.assert_array_equal(result["gain"], cli["gain"])
    np.testing.assert_array_equal(result["rga"], cli["rga"])
    assert result["pairing"] == [p["input"] for p in cli["pairing"]] == ["Tc", "Fin"]
    assert result["outputs"] == ["Cb", "V"]


def test_steady_states_match_the_cli(static_pid, tmp_path):
    run_cli("analyze", "steady-state", PAPER / "static_pid.yaml", "--out", tmp_path)
    cli = read_trajectory(tmp_path / "steady_states.csv")
    result = static_pid.steady_states()
    for name in ["Tc", "Fin", "Ca", "Cb", "Cc", "T", "V"]:
        np.testing.assert_array_equal(result[name], cli[name], err_msg=name)
    np.testing.assert_array_equal(result["converged"], cli["converged"] == 1)


def test_run_trains_every_seed_and_tests_every_policy(gainsched, tmp_path):
    experiment = gainsched.Experiment(STUDY)
    lines = []
    result = experiment.run(threads=1, log=lines.append)
    assert [(p["controller"], p["seed_index"], p["trained"]) for p in result["policies"]] == [
        ("static_pid", 0, True), ("static_pid", 1, True)]
    assert [(e["seed_index"], e["scenario"], len(e["rewards"])) for e in result["evaluations"]] == [
        (0, "test", 2), (1, "test", 2)]
    assert lines, "the study reports its progress"
    again = experiment.run(threads=2, out=tmp_path / "study")
    assert [e["rewards"] for e in again["evaluations"]] == [e["rewards"] for e in result["evaluations"]]
    assert (tmp_path / "study" / "summary.json").exists()
