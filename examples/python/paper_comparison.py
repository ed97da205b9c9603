"""The paper's disturbance-rejection comparison from Python: the static PID, the authors' CIRL
policy and their pure-RL policy on the test_disturbance scenario, as a table and (with
matplotlib) a figure of Cb and the cooling temperature Tc.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/paper_comparison.py [--out FILE.png]
"""

import argparse
import pathlib

import gainsched

ROOT = pathlib.Path(__file__).resolve().parents[2]
PAPER = ROOT / "examples" / "cstr_paper"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/python/paper_comparison.png")
    parser.add_argument("--reps", type=int, default=10)
    args = parser.parse_args()

    runs = {
        "static PID": (gainsched.Experiment(PAPER / "static_pid.yaml"), "static_pid"),
        "CIRL": (gainsched.Experiment(PAPER / "cirl_disturbance.yaml"), "cirl_dist"),
        "pure RL": (gainsched.Experiment(PAPER / "pure_rl_disturbance.yaml"), "rl_dist"),
    }
    results = {}
    print(f"{'controller':<12} {'reward (mean +- std over ' + str(args.reps) + ' rollouts)':<40}")
    for label, (experiment, controller) in runs.items():
        result = experiment.evaluate(controller, scenario="test_disturbance", reps=args.reps)
        results[label] = result
        print(f"{label:<12} {result['reward_mean']:.6g} +- {result['reward_std']:.2g}")

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no figure (apt-get install python3-matplotlib)")
        return
    figure, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    for label, result in results.items():
        trajectory = result["trajectory"]
        time = trajectory["time [min]"]
        top.plot(time, trajectory["Cb"], label=label)
        bottom.plot(time, trajectory["Tc"], label=label)
    first = next(iter(results.values()))["trajectory"]
    top.step(first["time [min]"], first["Cb_sp"], "k--", where="post", label="setpoint")
    top.set_ylabel("Cb [mol/m3]")
    bottom.set_ylabel("Tc [K]")
    bottom.set_xlabel("time [min]")
    top.legend()
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(out, dpi=120, bbox_inches="tight")
    print(f"figure in {out}")


if __name__ == "__main__":
    main()
