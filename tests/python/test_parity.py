"""design, operating_points and optimal_bound from Python give the files of `gainsched design`,
`gainsched analyze operating-points` and `gainsched analyze optimal` on the same experiment
(issue 30)."""

import csv

import numpy as np
import pytest

from conftest import PAPER, SOURCE, read_json, run_cli

FIRST_ORDER = SOURCE / "examples" / "first_order" / "dead_time.yaml"
CSTR = PAPER / "setpoint_tracking.yaml"

# first_order without dead time (the bound does not model loop.input_delay): two sub-episodes
# of 20 steps, a Newton-cheap Ipopt problem each.
TINY_BOUND = """
name: tiny_bound
plant:
  plugin: first_order
  parameters: {K: 1.0, tau: 0.5}
integrator: {method: dp45, rtol: 1.0e-8, atol: 1.0e-8}
loop:
  dt: 0.1
  controlled: [x]
  cost:
    setpoint_error: {x: 1.0}
    input_change: {u: 0.01}
scenarios:
  step:
    steps: 20
    sub_episodes:
      - setpoints: {x: {blocks: [1.0, -0.5], block_steps: 10}}
      - setpoints: {x: {blocks: [0.5], block_steps: 20}}
controllers:
  static_pid:
    plugin: pid
    settings:
      loops:
        - {measured: x, input: u, kp: 0.71, tau_i: 0.5, tau_d: 0.0,
           bounds: {kp: [0, 3], tau_i: [0.05, 3], tau_d: [0, 0.5]}}
simulate: {controller: static_pid, scenario: step}
"""


def read_csv(file):
    """A CSV as a dict of columns of str."""
    with open(file, newline="") as f:
        rows = list(csv.DictReader(f))
    return {name: [row[name] for row in rows] for name in rows[0]}


def test_design_gives_the_gains_of_report_json(gainsched, tmp_path):
    run_cli("design", FIRST_ORDER, "--controller", "static_pid", "--schedule-on", "x", "--grid",
            "1", "--out", tmp_path / "cli")
    result = gainsched.Experiment(FIRST_ORDER).design(controller="static_pid", schedule_on="x",
                                                      grid="1")
    assert result["report"] == read_json(tmp_path / "cli" / "report.json")
    written = result["report"]["points"][0]["loops"][0]["written"]
    # SIMC with theta = 0.3 + 0.05 (dead time and half a hold): kp = 0.5 / 0.7, tau_i = tau.
    assert written == {"kp": 0.7142857142856477, "tau_i": 0.4999999999999061, "tau_d": 0.0}
    np.testing.assert_array_equal(result["breakpoints"], [1.0])
    assert "kp: [0.7142857142856477]" in result["table"]
    assert result["table"].startswith("designed_simc_pi:\n")


def test_design_on_the_paper_cstr_writes_the_cli_files(gainsched, tmp_path):
    args = ["--controller", "static_pid", "--schedule-on", "Cb", "--grid", "0.1:0.85:6", "--at",
            "V=100"]
    run_cli("design", CSTR, *args, "--out", tmp_path / "cli")
    experiment = gainsched.Experiment(CSTR)
    result = experiment.design(controller="static_pid", schedule_on="Cb", grid="0.1:0.85:6",
                               at={"V": 100}, out=tmp_path / "python")
    for name in ["report.json", "local_designs.csv", "operating_points.csv"]:
        assert (tmp_path / "python" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes()
    assert result["report"] == read_json(tmp_path / "cli" / "report.json")
    # The files differ only by the experiment's path: the CLI's as typed, Python's absolute.
    cli_table = (tmp_path / "cli" / "controller.yaml").read_text().split("\n", 1)[1]
    python_table = (tmp_path / "python" / "controller.yaml").read_text()
    assert python_table.startswith(f"# gainsched design {CSTR} --controller static_pid")
    assert python_table.split("\n", 1)[1] == cli_table
    np.testing.assert_array_equal(result["breakpoints"], [0.1, 0.25, 0.4, 0.55, 0.7, 0.85])
    kp = [p["loops"][0]["written"]["kp"] for p in result["report"]["points"]]
    assert [float(f"{k:.4g}") for k in kp] == [137.9, 60.0, 41.7, 36.27, 39.53, 82.14]
    # A list grid and "VAR=VALUE" strings are the same request.
    same = experiment.design(controller="static_pid", schedule_on="Cb",
                             grid=[0.1, 0.25, 0.4, 0.55, 0.7, 0.85], at=["V=100"])
    assert same["report"] == result["report"]
    with pytest.raises(gainsched.ConfigError, match="controller.yaml exists: pass force=True"):
        experiment.design(controller="static_pid", schedule_on="Cb", grid="0.1:0.85:6",
                          at={"V": 100}, out=tmp_path / "python")


def test_design_verdicts_and_thresholds_as_on_the_command_line(gainsched):
    experiment = gainsched.Experiment(CSTR)
    request = dict(controller="static_pid", schedule_on="Cb", grid="0.1:0.85:6", at={"V": 100})
    verdicts = [p["verdict"] for p in experiment.design(**request)["report"]["points"]]
    assert verdicts == ["passed"] * 5 + ["failed"]
    lenient = experiment.design(
        **request, thresholds=["overshoot_failed=1000", "final_error_failed=10"])
    assert [p["verdict"] for p in lenient["report"]["points"]] == ["passed"] * 5 + ["warning"]
    with pytest.raises(gainsched.ConfigError, match="unknown threshold 'bogus'"):
        experiment.design(**request, thresholds=["bogus=1"])


def test_design_refuses_arguments_by_their_python_names(gainsched):
    experiment = gainsched.Experiment(CSTR)
    with pytest.raises(gainsched.ConfigError, match=r"^grid='1:0:3': expected LO:HI:N"):
        experiment.design(controller="static_pid", schedule_on="Cb", grid="1:0:3")
    with pytest.raises(gainsched.ConfigError, match=r"^at='V': expected VARIABLE=VALUE"):
        experiment.design(controller="static_pid", schedule_on="Cb", grid="0.5", at=["V"])
    with pytest.raises(gainsched.ConfigError, match=r"^tau_c='-1': expected a positive"):
        experiment.design(controller="static_pid", schedule_on="Cb", grid="0.5", tau_c=-1)
    with pytest.raises(gainsched.ConfigError, match=r"^response='cubic': expected linear or"):
        experiment.design(controller="static_pid", schedule_on="Cb", grid="0.5",
                          response="cubic")
    with pytest.raises(gainsched.ConfigError,
                       match=r"^name='static_pid': experiment 'cstr_setpoint_tracking' already"):
        experiment.design(controller="static_pid", schedule_on="Cb", grid="0.5",
                          name="static_pid")
    with pytest.raises(gainsched.ConfigError,
                       match=r"^operating_points\(\) needs controller=NAME: .* has cirl, "
                             r"static_pid$"):
        experiment.operating_points(schedule_on="Cb", grid="0.5")


def test_operating_points_match_operating_points_csv(gainsched, tmp_path):
    run_cli("analyze", "operating-points", CSTR, "--controller", "static_pid", "--schedule-on",
            "Cb", "--grid", "0.8:0.9:3", "--at", "V=100", "--out", tmp_path)
    cli = read_csv(tmp_path / "operating_points.csv")
    with pytest.warns(UserWarning, match=r"^Cb = 0.9: no operating point with Cb = 0.9, V = 100"):
        points = gainsched.Experiment(CSTR).operating_points(
            controller="static_pid", schedule_on="Cb", grid="0.8:0.9:3", at={"V": 100})
    assert list(points) == list(cli)
    for name in ["Cb_sp", "V_sp", "Tc", "Fin", "Ca", "Cb", "Cc", "T", "V"]:
        np.testing.assert_array_equal(points[name], np.array(cli[name], dtype=float), err_msg=name)
    assert points["status"] == cli["status"] == ["found", "found", "not converged"]
    assert points["problem"] == cli["problem"]
    np.testing.assert_array_equal(points["iterations"], [6, 7, 19])
    assert [f"{r:.3g}" for r in points["rcond"]] == cli["rcond"] == ["0.00881", "0.00265",
                                                                       "6.88e-09"]
    assert f"{points['Tc'][0]:.10g}" == "374.9370831"


def test_optimal_bound_equals_analyze_optimal(gainsched, tmp_path):
    (tmp_path / "tiny.yaml").write_text(TINY_BOUND)
    printed = run_cli("analyze", "optimal", tmp_path / "tiny.yaml", "--out", tmp_path / "cli")
    assert printed.splitlines()[0] == (
        "optimal bound on step (40 steps, noise off): total cost 2.000802485, "
        "reward -2.000802485")
    cli = read_json(tmp_path / "cli" / "summary.json")
    bound = gainsched.Experiment(tmp_path / "tiny.yaml").optimal_bound(out=tmp_path / "python")
    assert f"{bound['total_cost']:.10g}" == "2.000802485"
    assert bound["total_cost"] == cli["total_cost"]
    assert bound["sub_episode_costs"] == cli["sub_episode_costs"]
    assert [s["status"] for s in bound["solves"]] == ["solved", "solved"]
    assert bound["scenario"] == "step" and bound["steps"] == 40
    inputs = read_csv(tmp_path / "cli" / "inputs.csv")
    np.testing.assert_array_equal(bound["inputs"]["u"], np.array(inputs["u"], dtype=float))
    np.testing.assert_array_equal(bound["inputs"]["sub_episode"], [0] * 20 + [1] * 20)
    np.testing.assert_array_equal(bound["inputs"]["step"], list(range(20)) * 2)
    # The bound's exact Hessian (second-order sensitivities, issue 29) moved this by 7e-16.
    assert bound["inputs"]["u"][0] == 3.80700877075665
    assert len(bound["trajectory"]["x"]) == 40
    for name in ["inputs.csv", "trajectory.csv"]:
        assert (tmp_path / "python" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes()
    written = read_json(tmp_path / "python" / "summary.json")
    for key in ["total_cost", "reward", "sub_episode_costs", "solves", "experiment_file"]:
        assert written[key] == cli[key], key


def test_optimal_bound_refuses_what_the_command_refuses(gainsched):
    with pytest.raises(gainsched.ConfigError, match="does not model loop.input_delay"):
        gainsched.Experiment(FIRST_ORDER).optimal_bound()


def test_run_returns_the_study_report(gainsched, tmp_path):
    # static_pid has no training: section, so the study evaluates it as configured: two
    # noise-free rollouts of the tiny scenario, each the simulate episode.
    (tmp_path / "tiny.yaml").write_text(
        TINY_BOUND + "run: {controllers: [static_pid], test_scenarios: [step], reps: 2, "
        "noise: false}\n")
    experiment = gainsched.Experiment(tmp_path / "tiny.yaml")
    result = experiment.run(threads=1, out=tmp_path / "study")
    written = read_json(tmp_path / "study" / "summary.json")
    summary = result["summary"]
    assert summary.pop("wall_seconds") == written.pop("wall_seconds")
    assert summary == written
    reward = -experiment.simulate(noise=False)["total_cost"]
    assert summary["test_reward"]["static_pid"]["step"]["per_seed"] == [reward]
    assert f"{reward:.10g}" == "-11.43089044"
    markdown = (tmp_path / "study" / "summary.md").read_text()
    assert markdown.startswith(result["summary_md"])
    assert markdown[len(result["summary_md"]):] in ("", markdown[markdown.find("\nPlots:"):])
    assert "| static_pid | -11.43 |" in result["summary_md"]
    # Without out=, the same report.
    again = experiment.run(threads=1)
    again["summary"].pop("wall_seconds")
    assert again["summary"] == summary
