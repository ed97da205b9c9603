"""A PyTorch policy plugged into simulate() and into the Env gives the same episode (skipped
without torch: CI does not install it)."""

import numpy as np
import pytest

torch = pytest.importorskip("torch")


def test_torch_policy_in_simulate_and_env(gainsched, cirl):
    torch.manual_seed(0)
    network = torch.nn.Sequential(torch.nn.Linear(15, 8), torch.nn.ReLU(), torch.nn.Linear(8, 6),
                                  torch.nn.Tanh()).double()

    def policy(observation):
        with torch.no_grad():
            return network(torch.from_numpy(observation)).numpy()

    options = dict(scenario="test_disturbance", action="pid_gains", like="cirl_dist")
    result = cirl.simulate(policy, seed=2, noise=True, **options)
    env = gainsched.Env(cirl, noise=True, **options)
    observation, _ = env.reset(seed=2)
    total, terminated = 0.0, False
    while not terminated:
        observation, reward, terminated, _, _ = env.step(policy(observation))
        total -= reward
    assert total == result["total_cost"]
    assert np.isfinite(total) and total > 0.0
