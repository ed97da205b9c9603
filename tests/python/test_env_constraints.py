"""gainsched.Env and VectorEnv with the scenario's constraints (issue 25): the margins in info
against simulate's trajectory, the penalty and the termination on a hard violation, step by
step on examples/first_order/constraints.yaml (x <= 2.5 hard; u in [-2, 2], |du| <= 2 soft)."""

import math
import pickle

import numpy as np
import pytest
from conftest import SOURCE

FILE = SOURCE / "examples" / "first_order" / "constraints.yaml"
DT = 0.1


def x_of(t):
    """The first-order lag (K = 2, tau = 0.5) from 0 under u = 1.5: 3 (1 - exp(-t / 0.5))."""
    return 3.0 * (1.0 - math.exp(-t / 0.5))


@pytest.fixture(scope="module")
def experiment(gainsched):
    return gainsched.Experiment(FILE)


def replay(actions):
    """A Python policy giving `actions` one after the other (for simulate)."""
    steps = iter(actions)
    return lambda observation: np.array([next(steps)])


def run(env, actions, seed=0):
    env.reset(seed=seed)
    out = []
    for a in actions:
        out.append(env.step(np.array([a])))
        if out[-1][2]:
            break
    return out


def test_margins_are_the_trajectorys_columns(gainsched, experiment):
    # A request of 3 at the start breaks the rate limit (the loop applies 2) and the level
    # limit of u; 1.5 afterwards drives x over 2.5, tightened to 2.0 in the second sub-episode.
    actions = [3.0, 1.5, 1.5, -1.0] + [1.5] * 26
    cpp = experiment.simulate(replay(actions), scenario="phases", noise=False, action="inputs")
    trajectory = cpp["trajectory"]
    env = gainsched.Env(experiment, scenario="phases", noise=False)
    assert env._stepper.margin_names == ["margin_x", "margin_u", "rate_margin_u"]
    steps = run(env, actions)
    assert len(steps) == 30 and steps[-1][2]
    for name in ("margin_x", "margin_u", "rate_margin_u"):
        margins = [info["constraints"]["margins"][name] for *_, info in steps]
        np.testing.assert_array_equal(margins, trajectory[name], err_msg=name)
        violated = [info["constraints"]["violated"][name] for *_, info in steps]
        np.testing.assert_array_equal(violated, trajectory[name] < 0, err_msg=name)
    assert steps[0][4]["constraints"]["margins"]["rate_margin_u"] == pytest.approx(-1.0)
    # No penalty asked: the reward stays minus the cost, the episode runs to its end.
    assert all(s[1] == -s[4]["cost"] and s[4]["constraints"]["penalty"] == 0.0 for s in steps)
    # The episode's four metrics on the last step, those of simulate's summary.
    metrics = steps[-1][4]["constraints"]["metrics"]
    assert [m["variable"] for m in metrics] == ["x", "u"]
    for m, summary in zip(metrics, cpp["summary"]["constraints"] if "summary" in cpp
                          else cpp["constraints"]):
        for part in ("level", "rate"):
            if part in m:
                for key, value in m[part].items():
                    assert summary[part][key]["worst"] == value, (m["variable"], part, key)
    assert "metrics" not in steps[-2][4]["constraints"]


def test_linear_and_quadratic_penalties_step_by_step(gainsched, experiment):
    actions = [1.5] * 30
    plain = run(gainsched.Env(experiment, scenario="step", noise=False), actions)
    linear = run(gainsched.Env(experiment, scenario="step", noise=False,
                               constraint_penalty=10.0), actions)
    quadratic = run(gainsched.Env(experiment, scenario="step", noise=False,
                                  constraint_penalty={"weight": 10.0, "form": "quadratic"}),
                    actions)
    for k in range(30):
        # Step k leads to x_{k+1} = x((k + 1) dt); u = 1.5 moves once by 1.5 < 2.
        violation = max(0.0, x_of((k + 1) * DT) - 2.5)
        assert plain[k][1] - linear[k][1] == pytest.approx(10.0 * violation * DT, abs=1e-9)
        assert plain[k][1] - quadratic[k][1] == pytest.approx(10.0 * violation**2 * DT,
                                                              abs=1e-9)
        assert linear[k][4]["constraints"]["penalty"] == pytest.approx(10.0 * violation * DT,
                                                                       abs=1e-9)
    # failure_cost: charged once, on the episode's first hard violation (step 8), again after
    # a reset.
    env = gainsched.Env(experiment, scenario="step", noise=False,
                        constraint_penalty={"weight": 0.0, "failure_cost": 5.0})
    for _ in range(2):
        failing = run(env, actions)
        extra = [plain[k][1] - failing[k][1] for k in range(30)]
        assert extra == pytest.approx([0.0] * 8 + [5.0] + [0.0] * 21, abs=1e-12)
    # x crosses 2.5 at t = 0.896: step 8 (to t = 0.9) is the first that violates.
    first = [k for k in range(30) if linear[k][4]["constraints"]["violated"]["margin_x"]][0]
    assert first == 8
    assert linear[8][4]["constraints"]["margins"]["margin_x"] == pytest.approx(
        2.5 - x_of(0.9), abs=1e-9)


def test_terminate_on_a_hard_violation(gainsched, experiment):
    env = gainsched.Env(experiment, scenario="step", noise=False, terminate_on_violation=True)
    steps = run(env, [1.5] * 30)
    assert len(steps) == 9  # steps 0..8; step 8 leads to x(0.9) = 2.504 > 2.5
    assert [s[2] for s in steps] == [False] * 8 + [True]
    assert not any(s[3] for s in steps)
    info = steps[-1][4]["constraints"]
    assert info["hard_violation"] and "metrics" in info
    with pytest.raises(RuntimeError, match="after the episode's end"):
        env.step(np.array([1.5]))
    env.reset(seed=0)
    env.step(np.array([1.5]))
    # A soft limit never ends the episode: asking u = 3 breaks u's (soft) rate limit; the loop
    # applies 2, on u's level limit.
    steps = run(env, [3.0] + [0.0] * 29)
    first = steps[0][4]["constraints"]
    assert len(steps) == 30 and first["violated"]["rate_margin_u"]
    assert first["margins"]["rate_margin_u"] == -1.0 and first["margins"]["margin_u"] == 0.0
    assert not first["hard_violation"]


def test_pickled_env_continues_with_its_constraints(gainsched, experiment):
    env = gainsched.Env(experiment, scenario="step", noise=False, constraint_penalty=10.0,
                        terminate_on_violation=True)
    run(env, [1.5] * 5)
    copy = pickle.loads(pickle.dumps(env))
    for _ in range(4):
        a, b = env.step(np.array([1.5])), copy.step(np.array([1.5]))
        assert a[1] == b[1] and a[2] == b[2]
        assert a[4]["constraints"]["margins"] == b[4]["constraints"]["margins"]
    assert a[2]  # step 8 ended both


def test_refusals(gainsched, experiment):
    for bad, message in [(-1.0, "must be finite and >= 0"),
                         ({"weight": 1.0, "form": "cubic"}, "expected 'linear' or 'quadratic'"),
                         ({"form": "linear"}, "'weight' is missing"),
                         ({"weight": 1.0, "shape": 2}, "unknown key"),
                         ({"weight": 1.0, "failure_cost": -2}, "failure_cost -2.0 must be"),
                         ("heavy", "is not a number")]:
        with pytest.raises(ValueError, match=message):
            gainsched.Env(experiment, scenario="step", constraint_penalty=bad)
    paper = gainsched.Experiment(SOURCE / "examples" / "cstr_paper" / "static_pid.yaml")
    with pytest.raises(ValueError, match="has no constraints"):
        gainsched.Env(paper, terminate_on_violation=True)
    plain = gainsched.Env(paper)
    plain.reset(seed=0)
    assert "constraints" not in plain.step(np.zeros(len(plain.action_names)))[4]


def test_vector_copies_end_apart_and_restart(gainsched, experiment):
    vector = gainsched.VectorEnv(experiment, 2, scenario="step", noise=False,
                                 constraint_penalty=10.0, terminate_on_violation=True)
    single = gainsched.Env(experiment, scenario="step", noise=False, constraint_penalty=10.0)
    expected = run(single, [1.5] * 30)
    vector.reset(seed=3)
    # Copy 0 drives x over the limit (ends at step 8), copy 1 holds u = 0 to the end (30).
    actions = np.array([[1.5], [0.0]])
    for k in range(9):
        observations, rewards, terminated, truncated, info = vector.step(actions)
        assert rewards[0] == expected[k][1]
        assert info["constraints"]["margins"]["margin_x"][0] == \
            expected[k][4]["constraints"]["margins"]["margin_x"]
    assert list(terminated) == [True, False]
    assert list(info["_final_obs"]) == [True, False] and info["final_obs"][1] is None
    assert list(info["_seed"]) == [True, False]
    assert info["constraints"]["metrics"][1] is None
    assert info["constraints"]["metrics"][0][0]["variable"] == "x"
    assert list(vector._steps) == [0, 9]
    copy = pickle.loads(pickle.dumps(vector))
    for k in range(21):
        a, b = vector.step(actions), copy.step(actions)
        np.testing.assert_array_equal(a[0], b[0])
        np.testing.assert_array_equal(a[1], b[1])
        np.testing.assert_array_equal(a[2], b[2])
    # Copy 1 ended with the scenario (step 30); copy 0 ended twice more (every 9 steps).
    assert list(a[2]) == [False, True] and list(vector._steps) == [21 - 2 * 9, 0]
