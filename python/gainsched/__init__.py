"""gainsched from Python: the C++ engine's experiments, plants, closed loops, training and
step-by-step environments (docs/python.md).

    import gainsched
    experiment = gainsched.Experiment("examples/cstr_paper/static_pid.yaml")
    result = experiment.simulate()               # dict: total_cost, reward, trajectory, ...
    env = gainsched.Env(experiment, action="inputs")
    observation, info = env.reset(seed=0)

Every command of the CLI has its method on Experiment (simulate, evaluate, train, run,
steady_states, rga, design, operating_points, optimal_bound), with the command's options as
keyword arguments; help(gainsched.Experiment) lists them.
"""

from ._gainsched import Experiment
from ._gainsched import Plant, __version__, derive_seed
from ._gainsched import estimate, linear_analysis
from .env import AutoresetMode, Env, VectorEnv
from .registration import env_ids, register_envs
from .exceptions import *  # noqa: F401,F403 (the engine's exception types)
from .exceptions import __all__ as _exception_names
from . import spaces


def trajectory_frame(trajectory):
    """A trajectory dict as a pandas DataFrame, one column per key.

    Args:
        trajectory (dict): columns of NumPy arrays, e.g. ``simulate(...)["trajectory"]`` or
            ``optimal_bound(...)["inputs"]``.

    Returns:
        pandas.DataFrame: the same columns, in the same order.

    Raises:
        ImportError: pandas is not installed.
    """
    import pandas

    return pandas.DataFrame(trajectory)


__all__ = _exception_names + [
    "AutoresetMode",
    "Env",
    "Experiment",
    "Plant",
    "VectorEnv",
    "__version__",
    "derive_seed",
    "env_ids",
    "estimate",
    "linear_analysis",
    "register_envs",
    "spaces",
    "trajectory_frame",
]
