"""A PyTorch policy trained on gainsched.VectorEnv by an evolution strategy (antithetic
sampling, rank-shaped returns, Adam), the CIRL way: the network outputs the PID gains.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/train_torch_es.py [--minutes 3]

Needs python3-torch (scripts/install-deps.sh --examples). A population of P perturbed policies
runs as P environments stepped in one C++ call per step; the network is evaluated for all of
them at once (one batched matrix product per layer). At the end the trained policy is plugged
into Experiment.evaluate as a Python controller and compared with the authors' CIRL policy.
"""

import argparse
import pathlib
import time

import numpy as np
import torch

import gainsched

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXPERIMENT = ROOT / "examples" / "cstr_paper" / "cirl_disturbance.yaml"
OPTIONS = dict(action="pid_gains", like="cirl_dist")


class Policy(torch.nn.Module):
    """15 features -> hidden (ReLU) -> 6 actions in [-1, 1] (tanh), from a flat parameter vector
    so that a whole population is evaluated with batched matrix products."""

    def __init__(self, inputs, hidden, outputs):
        super().__init__()
        self.shapes = [(hidden, inputs), (hidden,), (outputs, hidden), (outputs,)]
        self.size = sum(int(np.prod(s)) for s in self.shapes)
        self.theta = torch.nn.Parameter(0.1 * torch.randn(self.size, dtype=torch.float64))

    def unpack(self, flat):  # flat: (P, size)
        parts, start = [], 0
        for shape in self.shapes:
            count = int(np.prod(shape))
            parts.append(flat[:, start:start + count].reshape(flat.shape[0], *shape))
            start += count
        return parts

    def forward(self, flat, observations):  # observations: (P, inputs)
        w1, b1, w2, b2 = self.unpack(flat)
        h = torch.relu(torch.bmm(w1, observations.unsqueeze(2)).squeeze(2) + b1)
        return torch.tanh(torch.bmm(w2, h.unsqueeze(2)).squeeze(2) + b2)


def episode_returns(env, policy, flat, seed):
    observations, _ = env.reset(seed=seed)
    returns = np.zeros(env.num_envs)
    with torch.no_grad():
        for _ in range(env.steps_per_episode):
            actions = policy(flat, torch.from_numpy(observations)).numpy()
            observations, rewards, terminated, _, _ = env.step(actions)
            returns += rewards
    return returns


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=3.0, help="training time")
    parser.add_argument("--iterations", type=int, default=0, help="stop after N (0: by time)")
    parser.add_argument("--population", type=int, default=24, help="even")
    parser.add_argument("--sigma", type=float, default=0.05)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    torch.manual_seed(args.seed)
    experiment = gainsched.Experiment(EXPERIMENT)
    env = gainsched.VectorEnv(experiment, args.population, scenario="training_disturbance",
                              **OPTIONS)
    policy = Policy(env.single_observation_space.shape[0], 16, env.single_action_space.shape[0])
    optimizer = torch.optim.Adam(policy.parameters(), lr=0.02)
    half = args.population // 2
    started, iteration = time.monotonic(), 0
    while True:
        elapsed = time.monotonic() - started
        if (args.iterations and iteration >= args.iterations) or (
                not args.iterations and elapsed > 60 * args.minutes):
            break
        noise = torch.randn(half, policy.size, dtype=torch.float64)
        noise = torch.cat([noise, -noise])
        flat = policy.theta.detach() + args.sigma * noise
        returns = episode_returns(env, policy, flat, seed=args.seed * 100003 + iteration)
        ranks = np.argsort(np.argsort(returns)) / (len(returns) - 1) - 0.5
        gradient = (torch.from_numpy(ranks) @ noise) / (len(returns) * args.sigma)
        optimizer.zero_grad()
        policy.theta.grad = -gradient  # Adam minimises; the ES gradient ascends the return
        optimizer.step()
        print(f"iteration {iteration:3d}  {elapsed:6.1f} s  mean return {returns.mean():.4f}  "
              f"best {returns.max():.4f}")
        iteration += 1

    theta = policy.theta.detach().unsqueeze(0)

    def trained(observation):
        with torch.no_grad():
            return policy(theta, torch.from_numpy(observation).unsqueeze(0))[0].numpy()

    mine = experiment.evaluate(trained, scenario="test_disturbance", reps=10, **OPTIONS)
    authors = experiment.evaluate("cirl_dist", scenario="test_disturbance", reps=10)
    print(f"trained policy on test_disturbance: reward {mine['reward_mean']:.5g} "
          f"(the authors' CIRL policy: {authors['reward_mean']:.5g})")


if __name__ == "__main__":
    main()
