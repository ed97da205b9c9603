"""gainsched from Python: the C++ engine's experiments, plants, closed loops, training and
step-by-step environments (docs/python.md).

    import gainsched
    experiment = gainsched.Experiment("examples/cstr_paper/static_pid.yaml")
    result = experiment.simulate()               # dict: total_cost, reward, trajectory, ...
    env = gainsched.Env(experiment, action="inputs")
    observation, info = env.reset(seed=0)
"""

from ._gainsched import Experiment
from ._gainsched import Plant, __version__, derive_seed
from ._gainsched import linear_analysis
from .env import Env, VectorEnv
from .exceptions import *  # noqa: F401,F403 (the engine's exception types)
from .exceptions import __all__ as _exception_names
from . import spaces


def trajectory_frame(trajectory):
    """A trajectory dict (``simulate(...)["trajectory"]``) as a pandas DataFrame (needs pandas)."""
    import pandas

    return pandas.DataFrame(trajectory)


__all__ = _exception_names + [
    "Env",
    "Experiment",
    "Plant",
    "VectorEnv",
    "__version__",
    "derive_seed",
    "linear_analysis",
    "spaces",
    "trajectory_frame",
]
