"""PPO from Stable-Baselines3 on the CIRL action mode of the paper's disturbance rejection
(the network outputs the PID gains), on SubprocVecEnv workers, then evaluated as a Python
controller with Experiment.evaluate beside the authors' PSO-trained CIRL policy.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/sb3_ppo.py [--steps 200000]

Needs stable-baselines3 (with gymnasium and cloudpickle), which Debian does not package, and
torch (python3-torch: scripts/install-deps.sh --examples); not run in CI. What one run reached
is in docs/python.md#gymnasium-and-stable-baselines3. Each worker process builds its Env from the
experiment (an Env pickles, so SubprocVecEnv may carry it to the workers by cloudpickle).
"""

import argparse
import pathlib
import time

import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import SubprocVecEnv

import gainsched

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXPERIMENT = ROOT / "examples" / "cstr_paper" / "cirl_disturbance.yaml"
OPTIONS = dict(action="pid_gains", like="cirl_dist")


def make_env(scenario):
    # float32 observations and actions, as SB3 recommends; the actions are a in [-1, 1].
    return gainsched.Env(str(EXPERIMENT), scenario=scenario, dtype=np.float32, **OPTIONS)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=200_000, help="environment steps of PPO")
    parser.add_argument("--workers", type=int, default=4, help="SubprocVecEnv processes")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--reps", type=int, default=10, help="evaluation rollouts")
    parser.add_argument("--out", type=pathlib.Path, help="save the trained model here (.zip)")
    args = parser.parse_args()

    venv = make_vec_env(make_env, n_envs=args.workers, seed=args.seed,
                        env_kwargs=dict(scenario="training_disturbance"),
                        vec_env_cls=SubprocVecEnv)
    model = PPO("MlpPolicy", venv, seed=args.seed, verbose=0)
    start = time.perf_counter()
    model.learn(total_timesteps=args.steps)
    seconds = time.perf_counter() - start
    venv.close()
    if args.out:
        model.save(args.out)

    experiment = gainsched.Experiment(EXPERIMENT)

    def policy(observation):
        action, _ = model.predict(observation.astype(np.float32), deterministic=True)
        return np.asarray(action, dtype=np.float64)

    ppo = experiment.evaluate(policy, scenario="test_disturbance", reps=args.reps, **OPTIONS)
    pso = experiment.evaluate("cirl_dist", scenario="test_disturbance", reps=args.reps)
    print(f"PPO, {args.steps} env steps in {seconds:.0f} s ({args.steps / seconds:.0f} steps/s)")
    print(f"  test_disturbance reward {ppo['reward_mean']:.6g} +- {ppo['reward_std']:.2g}")
    print(f"PSO-trained CIRL (policies/cirl_dist0.json): reward {pso['reward_mean']:.6g} "
          f"+- {pso['reward_std']:.2g}")


if __name__ == "__main__":
    main()
