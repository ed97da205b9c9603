"""The authors' CIRL policy driving gainsched.Env step by step, in NumPy, reproducing the reward
`gainsched evaluate` prints for it (README, "Reproducing the paper's policies").

    PYTHONPATH=build/python /usr/bin/python3 examples/python/cirl_policy_env.py

The network is the policy file's own (examples/cstr_paper/policies/cirl_dist0.json, PyTorch's
layout: weight[out][in], then bias), evaluated here with NumPy; the environment gives it the
15 features the cirl controller reads and maps its 6 outputs onto the PID gains.
"""

import json
import pathlib

import numpy as np

import gainsched

ROOT = pathlib.Path(__file__).resolve().parents[2]
PAPER = ROOT / "examples" / "cstr_paper"
ACTIVATIONS = {"relu": lambda z: np.maximum(z, 0.0), "tanh": np.tanh, "identity": lambda z: z}


def numpy_policy(file):
    policy = json.loads(pathlib.Path(file).read_text())
    layers = [(np.array(layer["weight"]), np.array(layer["bias"])) for layer in policy["layers"]]
    hidden, output = ACTIVATIONS[policy["activation"]], ACTIVATIONS[policy["output_activation"]]

    def act(observation):
        z = observation
        for i, (weight, bias) in enumerate(layers):
            z = weight @ z + bias
            z = output(z) if i == len(layers) - 1 else hidden(z)
        return z

    return act


def main():
    experiment = gainsched.Experiment(PAPER / "cirl_disturbance.yaml")
    env = gainsched.Env(experiment, scenario="test_disturbance", action="pid_gains",
                        like="cirl_dist")
    policy = numpy_policy(PAPER / "policies" / "cirl_dist0.json")
    # gainsched evaluate's 10 rollouts: rollout r has the seed derive_seed(seed, [r]).
    reference = experiment.evaluate("cirl_dist", scenario="test_disturbance", reps=10)
    rewards = []
    for rep in range(10):
        observation, _ = env.reset(seed=gainsched.derive_seed(reference["seed"], [rep]))
        total, terminated = 0.0, False
        while not terminated:
            observation, reward, terminated, _, _ = env.step(policy(observation))
            total += reward
        rewards.append(total)
    print(f"Env + NumPy policy: reward {np.mean(rewards):.6g} over 10 rollouts")
    print(f"gainsched evaluate: reward {reference['reward_mean']:.6g}")
    print(f"largest difference of a rollout: {np.max(np.abs(np.subtract(rewards, reference['rewards']))):.1e}")


if __name__ == "__main__":
    main()
