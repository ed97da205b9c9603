"""gainsched.estimate gives `gainsched analyze estimate`'s summary.json and trajectory."""

import csv

from conftest import PAPER, read_json, run_cli


def test_estimate_matches_the_cli(gainsched, tmp_path):
    source = PAPER / "disturbance_rejection.yaml"
    run_cli("simulate", source, "--controller", "cirl", "--scenario", "test_disturbance",
            "--noise", "off", "--out", tmp_path / "sim")
    settings = tmp_path / "ekf.yaml"
    settings.write_text("augment: [Caf]\nobservability: off\n")
    run_cli("analyze", "estimate", source, "--scenario", "test_disturbance", "--trajectory",
            tmp_path / "sim" / "trajectory.csv", "--measure", "Cb,T,V", "--sensor-noise",
            "0.001,0.1,0.01", "--settings", settings, "--out", tmp_path / "est")
    experiment = gainsched.Experiment(source)
    result = gainsched.estimate(experiment, str(tmp_path / "sim" / "trajectory.csv"),
                                settings="augment: [Caf]\nobservability: off", measure=["Cb", "T", "V"],
                                sensor_noise=[0.001, 0.1, 0.01], scenario="test_disturbance")
    expected = read_json(tmp_path / "est" / "summary.json")
    for key in ("experiment", "trajectory"):
        expected.pop(key)
    assert result["summary"] == expected
    with open(tmp_path / "est" / "trajectory.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [float(r["Caf_hat"]) for r in rows] == result["columns"]["Caf_hat"]
    # Caf steps to 1.75 at step 71: the estimate follows it by the end of the test.
    assert abs(result["columns"]["Caf_hat"][-1] - 1.75) < 0.05
