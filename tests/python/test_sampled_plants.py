"""Sampled plants from Python (issue 27, docs/python.md#sampled-plants): the draws of simulate,
evaluate and run, the param_<name> columns, a plant drawn at every Env.reset(seed=...), and the
nominal model's parameters and a scenario's distributions."""

import math
import pickle

import numpy as np
import pytest

from conftest import SOURCE, read_json, read_trajectory, run_cli

UNCERTAINTY = SOURCE / "examples" / "first_order" / "uncertainty.yaml"


@pytest.fixture(scope="module")
def uncertainty(gainsched):
    return gainsched.Experiment(UNCERTAINTY)


def study(gainsched, folder, scenario):
    """uncertainty.yaml's PI loop tested on `scenario`: 4 rollouts of 20 steps."""
    path = folder / "study.yaml"
    path.write_text(f"include: {UNCERTAINTY}\nname: sampled_study\n"
                    f"run: {{controllers: [pi], test_scenarios: [{scenario}], seed: 1, "
                    "reps: 4}\n")
    return gainsched.Experiment(path)


def test_simulate_records_the_drawn_plant_as_the_cli_does(uncertainty, tmp_path):
    run_cli("simulate", UNCERTAINTY, "--scenario", "drawn", "--seed", 3, "--out", tmp_path)
    cli = read_json(tmp_path / "summary.json")
    result = uncertainty.simulate(scenario="drawn", seed=3)
    assert result["drawn_parameters"] == cli["drawn_parameters"]
    assert result["drawn_parameters"]["names"] == ["tau", "K"]
    (tau, gain), = result["drawn_parameters"]["rollouts"]
    trajectory = result["trajectory"]
    # Every step of the rollout simulates the plant it drew, in the columns after the others.
    assert list(trajectory)[-2:] == ["param_K", "param_tau"]
    np.testing.assert_array_equal(trajectory["param_tau"], np.full(20, tau))
    np.testing.assert_array_equal(trajectory["param_K"], np.full(20, gain))
    for name, column in read_trajectory(tmp_path / "trajectory.csv").items():
        np.testing.assert_array_equal(trajectory[name], column, err_msg=name)
    assert result["total_cost"] == cli["total_cost"]


def test_a_scenario_that_draws_nothing_has_no_draws(uncertainty):
    result = uncertainty.simulate(scenario="nominal")
    assert result["drawn_parameters"] is None
    assert not [name for name in result["trajectory"] if name.startswith("param_")]
    slow = uncertainty.simulate(scenario="slow")
    assert slow["drawn_parameters"] is None
    np.testing.assert_array_equal(slow["trajectory"]["param_tau"], np.full(20, 0.8))
    np.testing.assert_array_equal(slow["trajectory"]["param_K"], np.full(20, 1.5))


def test_nmpc_says_which_model_it_planned_with(uncertainty, tmp_path):
    run_cli("simulate", UNCERTAINTY, "--controller", "nmpc_true", "--scenario", "slow", "--out",
            tmp_path)
    told = uncertainty.simulate("nmpc_true", scenario="slow")
    assert told["controller_statistics"]["model"] == "parameters: tau, K"
    assert told["controller_statistics"]["model"] == \
        read_json(tmp_path / "summary.json")["controller_statistics"]["model"]
    # docs/uncertainty.md: the nominal model costs NMPC 25 % more on the slow plant.
    nominal = uncertainty.evaluate("nmpc", scenario="slow", reps=1)
    assert nominal["controller_statistics"]["model"] == "nominal"
    assert f"{nominal['rewards'][0]:.10g}" == "-1.62742569"
    assert f"{told['total_cost']:.10g}" == "1.297590709"
    assert "controller_statistics" not in uncertainty.simulate("pi", scenario="slow")


def test_evaluate_gives_each_rollout_its_plant(uncertainty, tmp_path):
    run_cli("evaluate", UNCERTAINTY, "--controller", "pi", "--scenario", "drawn", "--reps", 4,
            "--out", tmp_path)
    cli = read_json(tmp_path / "summary.json")
    result = uncertainty.evaluate("pi", scenario="drawn", reps=4, out=tmp_path / "python")
    assert result["drawn_parameters"] == cli["drawn_parameters"]
    assert read_json(tmp_path / "python" / "summary.json")["drawn_parameters"] == \
        cli["drawn_parameters"]
    assert result["rewards"] == cli["rewards"]
    # docs/uncertainty.md's four plants of seed 1 (tau, K).
    np.testing.assert_allclose(result["drawn_parameters"]["rollouts"],
                               [[0.6024, 1.7496], [0.3704, 2.0203], [0.6457, 2.0858],
                                [0.4132, 1.6627]], atol=5e-5)
    # The first rollout's trajectory is on rollout 0's plant.
    np.testing.assert_array_equal(result["trajectory"]["param_tau"],
                                  np.full(20, result["drawn_parameters"]["rollouts"][0][0]))
    assert uncertainty.evaluate("pi", scenario="nominal", reps=2)["drawn_parameters"] is None


def test_env_draws_a_plant_at_every_reset_from_its_seed(gainsched, uncertainty):
    env = gainsched.Env(uncertainty, scenario="drawn", noise=False)
    assert env.varied_parameters == ["K", "tau"]
    _, first = env.reset(seed=3)
    assert env.plant_parameters == first["plant_parameters"]
    _, other = env.reset(seed=4)
    _, again = env.reset(seed=3)
    assert again["plant_parameters"] == first["plant_parameters"]
    assert other["plant_parameters"]["K"] != first["plant_parameters"]["K"]
    assert other["plant_parameters"]["tau"] != first["plant_parameters"]["tau"]
    # The plant simulate(seed=3) draws, not the nominal model (K = 2, tau = 0.5).
    (tau, gain), = uncertainty.simulate(scenario="drawn", seed=3)["drawn_parameters"]["rollouts"]
    assert first["plant_parameters"] == {"K": gain, "tau": tau}
    assert (gain, tau) != (2.0, 0.5)
    # reset() without a seed draws the episode's seed, and so a plant, from np_random.
    env.reset(seed=None)
    assert env.plant_parameters != first["plant_parameters"]


def test_a_pickled_env_keeps_its_episodes_plant(gainsched, uncertainty):
    env = gainsched.Env(uncertainty, scenario="drawn", noise=False)
    _, info = env.reset(seed=7)
    env.step(np.array([0.5]))
    copy = pickle.loads(pickle.dumps(env))
    assert copy.plant_parameters == info["plant_parameters"]
    np.testing.assert_array_equal(copy.step(np.array([0.2]))[0], env.step(np.array([0.2]))[0])


def test_an_env_on_a_nominal_scenario_has_no_plant_parameters(gainsched, uncertainty):
    env = gainsched.Env(uncertainty, scenario="nominal", noise=False)
    _, info = env.reset(seed=0)
    assert env.varied_parameters == [] and env.plant_parameters == {}
    assert "plant_parameters" not in info


@pytest.mark.parametrize("scenario", ["slow", "drawn"])
def test_env_trajectory_equals_simulates_on_the_scenarios_plant(gainsched, uncertainty, scenario):
    cpp = uncertainty.simulate(scenario=scenario, seed=5)["trajectory"]
    env = gainsched.Env(uncertainty, scenario=scenario, noise=False, record=True)
    _, info = env.reset(seed=5)
    if scenario == "slow":
        assert info["plant_parameters"] == {"K": 1.5, "tau": 0.8}
    for u in cpp["u"]:
        env.step(np.array([u]))
    stepped = env.trajectory()
    # The PI loop's gains (kp_x, ...) are its own signals; the rest is the loop's record.
    assert [name for name in cpp if name not in stepped] == ["kp_x", "tau_i_x", "tau_d_x"]
    assert list(stepped)[-2:] == ["param_K", "param_tau"]
    for name in stepped:
        np.testing.assert_array_equal(stepped[name], cpp[name], err_msg=name)


def test_vector_env_copies_draw_the_plants_of_their_seeds(gainsched, uncertainty):
    vector = gainsched.VectorEnv(uncertainty, 3, scenario="drawn", noise=False)
    _, info = vector.reset(seed=[3, 4, 3])
    drawn = info["plant_parameters"]
    assert sorted(drawn) == ["K", "_K", "_tau", "tau"]
    assert info["_plant_parameters"].tolist() == [True, True, True]
    env = gainsched.Env(uncertainty, scenario="drawn", noise=False)
    for i, seed in enumerate([3, 4, 3]):
        _, single = env.reset(seed=seed)
        assert {name: drawn[name][i] for name in ("K", "tau")} == single["plant_parameters"]
    # Same-step autoreset: the new episodes' plants come with the seeds they were drawn from.
    for _ in range(vector.steps_per_episode):
        _, _, terminated, _, info = vector.step(np.zeros((3, 1)))
    assert terminated.all()
    for i, seed in enumerate(info["seed"]):
        _, single = env.reset(seed=int(seed))
        assert info["plant_parameters"]["K"][i] == single["plant_parameters"]["K"]


def test_the_nominal_model_and_a_scenarios_distributions(gainsched, uncertainty):
    parameters = {p["name"]: p for p in uncertainty.plant.parameters}
    assert (parameters["K"]["value"], parameters["tau"]["value"]) == (2.0, 0.5)
    # first_order's tau is unbounded (tau < 0 is an unstable lag); cstr's UA is not negative.
    assert (parameters["tau"]["lower"], parameters["tau"]["upper"]) == (-math.inf, math.inf)
    cstr = gainsched.Experiment(SOURCE / "examples" / "cstr_paper" / "static_pid.yaml")
    ua = next(p for p in cstr.plant.parameters if p["name"] == "UA")
    assert (ua["lower"], ua["upper"]) == (0.0, math.inf)

    drawn = uncertainty.scenario_parameters("drawn")
    assert drawn["values"] == [{}]
    assert drawn["varied"] == ["K", "tau"]
    # relative: 0.2 is the normal of std 0.2 x |0.5| around the nominal, truncated to the range.
    assert drawn["distributions"] == {
        "tau": {"distribution": "normal", "mean": 0.5, "std": 0.1, "low": -math.inf,
                "high": math.inf},
        "K": {"distribution": "uniform", "low": 1.6, "high": 2.4}}
    slow = uncertainty.scenario_parameters("slow")
    assert slow == {"values": [{"K": 1.5, "tau": 0.8}], "distributions": {},
                    "varied": ["K", "tau"]}
    assert uncertainty.scenario_parameters("nominal")["varied"] == []


def test_run_reports_robustness_over_the_drawn_plants(gainsched, uncertainty, tmp_path):
    result = study(gainsched, tmp_path, "drawn").run(threads=2)
    evaluation, = result["evaluations"]
    rewards = np.array(evaluation["rewards"])
    assert evaluation["reward_reps"] == [0, 1, 2, 3]
    single = uncertainty.evaluate("pi", scenario="drawn", reps=4)
    # Rollout r of run and of evaluate has the seed derive_seed(seed, [r]): the same plants.
    assert evaluation["drawn_parameters"] == single["drawn_parameters"]["rollouts"]
    assert result["drawn_parameters"] == {"drawn": single["drawn_parameters"]}
    assert evaluation["rewards"] == single["rewards"]
    robust = result["robustness"]["pi"]["drawn"]
    assert robust == result["summary"]["robustness"]["pi"]["drawn"]
    assert robust["rollouts"] == 4 and robust["failed"] == 0 and robust["violated"] == 0
    assert robust["median"] == pytest.approx(np.median(rewards), rel=1e-15)
    assert robust["p10"] == pytest.approx(np.percentile(rewards, 10), rel=1e-15)
    assert robust["worst"] == rewards.min()
    # docs/uncertainty.md's worst of the PI loop over these plants.
    assert robust["worst"] == pytest.approx(-4.88079, abs=5e-6)


def test_a_study_without_drawn_plants_has_no_robustness(gainsched, tmp_path):
    result = study(gainsched, tmp_path, "slow").run(threads=1)
    assert result["robustness"] == {} and result["drawn_parameters"] == {}
    assert result["evaluations"][0]["drawn_parameters"] == [[], [], [], []]
