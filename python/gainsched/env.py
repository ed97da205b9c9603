"""Step-by-step environments over an experiment's closed loop, with the Gymnasium API.

``Env`` is a ``gymnasium.Env`` when gymnasium is importable, and otherwise a stand-in with the
same contract: ``reset(seed=None, options=None) -> (observation, info)`` and
``step(action) -> (observation, reward, terminated, truncated, info)``.
"""

import threading

import numpy as np

from . import _gainsched
from .spaces import HAVE_GYMNASIUM, Box

if HAVE_GYMNASIUM:  # pragma: no cover - gymnasium is not packaged by Debian
    import gymnasium

    _EnvBase = gymnasium.Env
else:

    class _EnvBase:
        """What gymnasium.Env gives its subclasses: np_random, reset(seed=) seeding it, close()."""

        metadata = {"render_modes": []}
        render_mode = None
        spec = None
        _np_random = None

        @property
        def np_random(self):
            if self._np_random is None:
                self._np_random = np.random.default_rng()
            return self._np_random

        @np_random.setter
        def np_random(self, value):
            self._np_random = value

        @property
        def unwrapped(self):
            return self

        def reset(self, *, seed=None, options=None):
            if seed is not None:
                self._np_random = np.random.default_rng(seed)

        def render(self):
            return None

        def close(self):
            pass

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.close()
            return False


_SEED_LIMIT = 2**63


def _experiment(source):
    return source if isinstance(source, _gainsched.Experiment) else _gainsched.Experiment(source)


def _spaces(stepper):
    observation_space = Box(-np.inf, np.inf, (len(stepper.observation_names),), np.float64)
    if stepper.action_mode == "pid_gains":
        # a in [-1, 1] per gain, mapped onto the gain's bounds (gain_bounds) as cirl does.
        size = len(stepper.action_names)
        action_space = Box(-1.0, 1.0, (size,), np.float64)
    else:
        action_space = Box(stepper.action_lower, stepper.action_upper, None, np.float64)
    return observation_space, action_space


def _per_env(observations, present):
    """Row i of `observations` where present[i], None elsewhere: Gymnasium 1.x's final_obs."""
    rows = np.full(len(observations), None, dtype=object)
    for i in np.flatnonzero(present):
        rows[i] = observations[i].copy()
    return rows


class Env(_EnvBase):
    """One scenario of an experiment as an environment.

    experiment: an Experiment, a file name, YAML text or a dict.
    scenario:   the scenario an episode runs ("" for the experiment's simulate: default); its
                sub-episodes follow one another, each from its reset.
    action:     "inputs" (the plant's inputs, in their units: pure RL) or "pid_gains" (one
                a in [-1, 1] per gain of the PID loops of controller `like`, through a PID layer:
                control-informed RL).
    like:       a controller of the experiment whose `observation:` settings (cirl, mlp) give the
                observation (otherwise: every measured state, then every setpoint) and, with
                "pid_gains", whose `loops:` give the loops and the gains' bounds.
    noise:      the loop's noise, when the experiment has any.
    record:     keep the episode's trajectory (trajectory()).

    reward = -(the step's cost); an episode ends (terminated) after the scenario's last step and
    is never truncated. The observation returned with terminated is that of the final state (the
    one the last action led to), as a controller would see it before one more step: its
    measurements, the setpoints in force at the last step (the schedules hold their last value)
    and the last inputs. reset(seed=s) gives the episode of ``simulate(seed=s)``; reset()
    without a seed draws the episode's seed from np_random.
    """

    metadata = {"render_modes": []}

    def __init__(self, experiment, scenario="", action="inputs", like="", noise=True, record=False):
        self.experiment = _experiment(experiment)
        self._stepper = _gainsched._Stepper(self.experiment, scenario, action, like, noise, record)
        self.observation_space, self.action_space = _spaces(self._stepper)
        self.observation_names = list(self._stepper.observation_names)
        self.action_names = list(self._stepper.action_names)
        self.action_mode = self._stepper.action_mode
        self.scenario = self._stepper.scenario
        self.episode_seed = None
        # Each call whole, with its info, when several threads share the environment (the C++
        # stepper also serialises its own calls): docs/python.md#threads.
        self._lock = threading.RLock()

    @property
    def gain_bounds(self):
        """(low, high) of the gains the actions map onto (action "pid_gains")."""
        return self._stepper.action_lower, self._stepper.action_upper

    def reset(self, *, seed=None, options=None):
        with self._lock:
            super().reset(seed=seed)
            if seed is None:
                seed = int(self.np_random.integers(_SEED_LIMIT))
            self.episode_seed = int(seed)
            observation = self._stepper.reset(self.episode_seed)
            return observation, self._info()

    def step(self, action):
        with self._lock:
            observation, cost, terminated = self._stepper.step(action)
            info = self._info()
        info["cost"] = cost
        return observation, -cost, terminated, False, info

    def _info(self):
        return {
            "seed": self.episode_seed,
            "sub_episode": self._stepper.sub_episode,
            "step": self._stepper.steps_taken,
            "state": self._stepper.state,
        }

    @property
    def steps_per_episode(self):
        return self._stepper.total_steps

    def trajectory(self):
        """The episode so far as a dict of NumPy columns (with record=True), the columns of
        ``simulate``'s trajectory."""
        with self._lock:
            values = self._stepper.trajectory_values
        return {name: values[:, i].copy() for i, name in enumerate(self._stepper.trajectory_columns)}


class VectorEnv:
    """`num_envs` copies of Env(experiment, scenario, action, like, noise) stepped in one C++
    call, as a Gymnasium vector environment: observations (num_envs, n), rewards, terminated
    and truncated (num_envs,). reset(seed=s) seeds environment i with s + i. All copies run the
    same scenario, so they end together; step() then resets them all (same-step autoreset) and
    returns the new first observations. The final observations (what Env.step returns with
    terminated) are in info["final_obs"], Gymnasium 1.x's layout: an object array of num_envs
    entries, the observation of each copy that ended and None for the others, with the boolean
    mask info["_final_obs"] marking the copies that ended; both keys are present only on a step
    where some copy ended. info["final_observation"] (the 0.29 name) holds them as one
    (num_envs, n) array."""

    metadata = {"render_modes": [], "autoreset_mode": "same-step"}
    render_mode = None

    def __init__(self, experiment, num_envs, scenario="", action="inputs", like="", noise=True):
        self.experiment = _experiment(experiment)
        self.num_envs = int(num_envs)
        self._stepper = _gainsched._VectorStepper(
            self.experiment, self.num_envs, scenario, action, like, noise
        )
        self.single_observation_space, self.single_action_space = _spaces(self._stepper)
        self.observation_space = Box(
            np.tile(self.single_observation_space.low, (self.num_envs, 1)),
            np.tile(self.single_observation_space.high, (self.num_envs, 1)),
            None,
            np.float64,
        )
        self.action_space = Box(
            np.tile(self.single_action_space.low, (self.num_envs, 1)),
            np.tile(self.single_action_space.high, (self.num_envs, 1)),
            None,
            np.float64,
        )
        self.np_random = np.random.default_rng()
        self.seeds = None
        self.scenario = scenario or self.experiment.simulate_defaults["scenario"]
        self.steps_per_episode = sum(self.experiment.scenario_steps(self.scenario))
        # A step and its autoreset as one call when threads share it (docs/python.md#threads).
        self._lock = threading.RLock()

    def reset(self, *, seed=None, options=None):
        with self._lock:
            if seed is not None:
                self.np_random = np.random.default_rng(seed)
                first = int(seed)
            else:
                first = int(self.np_random.integers(_SEED_LIMIT - self.num_envs))
            self.seeds = [first + i for i in range(self.num_envs)]
            return self._stepper.reset(self.seeds), {"seed": np.array(self.seeds)}

    def step(self, actions):
        with self._lock:
            observations, costs, terminated = self._stepper.step(actions)
            truncated = np.zeros(self.num_envs, dtype=bool)
            info = {"cost": costs}
            ended = terminated | truncated
            if ended.all():
                info["final_observation"] = observations
                info["final_obs"] = _per_env(observations, ended)
                info["_final_obs"] = ended
                observations, reset_info = self.reset()
                info.update(reset_info)
        return observations, -costs, terminated, truncated, info

    def close(self):
        pass
