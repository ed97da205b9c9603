"""Step-by-step environments over an experiment's closed loop, with the Gymnasium 1.x API.

``Env`` is a ``gymnasium.Env`` and ``VectorEnv`` a ``gymnasium.vector.VectorEnv`` when gymnasium
is importable; otherwise both derive from stand-ins with the same contract: ``reset(seed=None,
options=None) -> (observation, info)``, ``step(action) -> (observation, reward, terminated,
truncated, info)``, ``np_random``, ``np_random_seed``, ``spec``, ``unwrapped``, ``closed``,
``render()`` and ``close()`` (docs/python.md#environments).
"""

import enum
import pickle
import threading

import numpy as np

from . import _gainsched
from .constraints import StepConstraints
from .reward import is_terms, with_cost_terms
from .spaces import HAVE_GYMNASIUM, Box

if HAVE_GYMNASIUM:  # pragma: no cover - gymnasium is not packaged by Debian
    import gymnasium
    from gymnasium.vector import AutoresetMode
    from gymnasium.vector import VectorEnv as _VectorBase

    _EnvBase = gymnasium.Env
    _DependencyNotInstalled = gymnasium.error.DependencyNotInstalled
else:

    class AutoresetMode(enum.Enum):
        """gymnasium.vector.AutoresetMode: when a vector environment resets an ended copy."""

        NEXT_STEP = "NextStep"
        SAME_STEP = "SameStep"
        DISABLED = "Disabled"

    class _DependencyNotInstalled(Exception):
        """gymnasium.error.DependencyNotInstalled."""

    class _Seeded:
        """gymnasium's np_random / np_random_seed: seeded by reset(seed=), else on first use."""

        _np_random = None
        _np_random_seed = None

        def _seed(self, seed=None):
            # gymnasium.utils.seeding.np_random: the same generator for the same seed.
            sequence = np.random.SeedSequence(seed)
            self._np_random = np.random.Generator(np.random.PCG64(sequence))
            self._np_random_seed = sequence.entropy

        @property
        def np_random(self):
            """numpy.random.Generator: seeded by reset(seed=), else from fresh entropy on first use."""
            if self._np_random is None:
                self._seed()
            return self._np_random

        @np_random.setter
        def np_random(self, value):
            self._np_random = value
            self._np_random_seed = -1

        @property
        def np_random_seed(self):
            """int: the seed of np_random (-1 when a generator was assigned instead)."""
            if self._np_random_seed is None:
                self._seed()
            return self._np_random_seed

        @property
        def unwrapped(self):
            """The environment itself: no wrapper is around it."""
            return self

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.close()
            return False

    class _EnvBase(_Seeded):
        """What gymnasium.Env gives its subclasses."""

        metadata = {"render_modes": []}
        render_mode = None
        spec = None

        def reset(self, *, seed=None, options=None):
            if seed is not None:
                self._seed(seed)

        def render(self):
            return None

        def close(self):
            """Releases nothing: the environment holds no outside resources."""
            pass

    class _VectorBase(_Seeded):
        """What gymnasium.vector.VectorEnv gives its subclasses."""

        metadata = {}
        spec = None
        render_mode = None
        closed = False

        def reset(self, *, seed=None, options=None):
            if seed is not None:
                self._seed(seed)

        def render(self):
            raise NotImplementedError(f"{self} render function is not implemented.")

        def close(self, **kwargs):
            """Closes the vector environment once (close_extras, then closed = True)."""
            if self.closed:
                return
            self.close_extras(**kwargs)
            self.closed = True

        def close_extras(self, **kwargs):
            """What a subclass releases on close(); nothing here."""
            pass


_SEED_LIMIT = 2**63


class RenderDependencyMissing(_DependencyNotInstalled, ImportError):
    """render() without matplotlib: gymnasium's DependencyNotInstalled and an ImportError."""


def _experiment(source):
    return source if isinstance(source, _gainsched.Experiment) else _gainsched.Experiment(source)


def _picklable(value, what):
    """`value` if pickle or cloudpickle can carry it; a TypeError naming `what` otherwise."""
    try:
        pickle.dumps(value)
        return value
    except Exception as error:  # the pickle module raises several types for this
        reason = error
    try:
        import cloudpickle

        return _CloudPickled(cloudpickle.dumps(value))
    except ImportError:
        pass
    except Exception as error:
        reason = error
    raise TypeError(
        f"cannot pickle {what} {value!r} ({reason}): pass a function defined at module level, "
        "or install cloudpickle (which Gymnasium's AsyncVectorEnv and SB3's SubprocVecEnv use)"
    )


class _CloudPickled:
    """A callable that only cloudpickle could pickle, carried as cloudpickle's bytes."""

    def __init__(self, data):
        self.data = data

    def load(self):
        return pickle.loads(self.data)


def _unpickled(value):
    return value.load() if isinstance(value, _CloudPickled) else value


class _Interface:
    """The agent's side of a stepper as the user asked for it: dtype, normalisation and the
    warm-up steps, shared by Env and VectorEnv."""

    def __init__(self, experiment, stepper, dtype, normalize_actions, normalize_observations):
        self.dtype = np.dtype(dtype)
        if self.dtype.kind != "f":
            raise ValueError(
                f"dtype={self.dtype}: expected a floating-point type (float32, float64)")
        self.observation_names = list(stepper.observation_names)
        self.action_names = list(stepper.action_names)
        size = len(self.action_names)
        if stepper.action_mode == "pid_gains":
            # a in [-1, 1] per gain, mapped onto the gain's bounds in C++ as cirl does.
            low, high = np.full(size, -1.0), np.full(size, 1.0)
        else:
            low, high = np.asarray(stepper.action_lower), np.asarray(stepper.action_upper)
        self.normalize_actions = bool(normalize_actions) and stepper.action_mode == "inputs"
        if self.normalize_actions:
            self.action_center = (low + high) / 2.0
            self.action_half = (high - low) / 2.0
            low, high = np.full(size, -1.0), np.full(size, 1.0)
        self.action_low = low.astype(self.dtype)
        self.action_high = high.astype(self.dtype)
        self.action_space = Box(self.action_low, self.action_high, None, self.dtype)

        n = len(self.observation_names)
        given = normalize_observations if isinstance(normalize_observations, dict) else {}
        self.normalize_observations = bool(normalize_observations)
        if self.normalize_observations:
            lower, upper = _declared_ranges(experiment, self.observation_names, given)
            declared = np.isfinite(lower) & np.isfinite(upper) & (upper > lower)
            # x -> 2 (x - lower) / (upper - lower) - 1: the declared range onto [-1, 1].
            width = np.where(declared, upper - lower, 1.0)
            self.observation_scale = np.where(declared, 2.0 / width, 1.0)
            self.observation_offset = np.where(declared, -1.0 - lower * self.observation_scale, 0)
            self.observation_low = np.where(declared, -1.0, -np.inf)
            self.observation_high = np.where(declared, 1.0, np.inf)
        else:
            self.observation_low, self.observation_high = np.full(n, -np.inf), np.full(n, np.inf)
        self.observation_space = Box(self.observation_low.astype(self.dtype),
                                     self.observation_high.astype(self.dtype), (n,), self.dtype)
        self.plain = self.dtype == np.float64 and not self.normalize_observations

        self.warmup_steps = int(stepper.warmup_steps)

    def observe(self, raw):
        """What the agent sees of the stepper's observation(s) `raw` (float64, one or a batch)."""
        if self.plain:
            return raw
        if self.normalize_observations:
            raw = np.clip(raw * self.observation_scale + self.observation_offset,
                          self.observation_low, self.observation_high)
        return raw.astype(self.dtype, copy=False)

    def physical(self, action):
        """The stepper's action (float64) for the agent's `action` (one or a batch)."""
        action = np.asarray(action)
        if self.normalize_actions:
            if action.dtype.kind not in "fiu":
                raise ValueError("an action must be an array of numbers")
            return self.action_center + self.action_half * action.astype(np.float64)
        return action

    def warmup_mask(self, sub_episode_steps):
        """For each step of an episode: whether the loop's warm-up overrides the action."""
        mask = []
        for steps in sub_episode_steps:
            mask.extend(k < self.warmup_steps for k in range(steps))
        return np.array(mask, dtype=bool)


def _declared_ranges(experiment, names, given):
    """The declared range of each observation entry: a feature's ([0, 1]: the observation:
    settings' ranges, normalised), else the range `given` for its variable, else the plant's
    (`lower`, `upper` of a state or input; a setpoint has its state's); (-inf, inf) where
    nothing is declared."""
    plant = experiment.plant
    ranges = {s["name"]: (s["lower"], s["upper"]) for s in plant.states}
    ranges.update({u["name"]: (u["lower"], u["upper"]) for u in plant.inputs})
    for name, bounds in given.items():
        if name not in ranges:
            raise ValueError(f"normalize_observations: {name!r} is not a state or input of the "
                             f"plant ({', '.join(ranges)})")
        low, high = (float(b) for b in bounds)
        if not high > low:
            raise ValueError(f"normalize_observations: {name}: [{low}, {high}] is not a range")
        ranges[name] = (low, high)
    lower, upper = np.full(len(names), -np.inf), np.full(len(names), np.inf)
    for i, name in enumerate(names):
        if name.endswith("]") and "[k" in name:
            lower[i], upper[i] = 0.0, 1.0  # "Cb[k-1]", "V_sp[k]": (x - low) / (high - low)
            continue
        base = name[:-3] if name.endswith("_sp") else name
        if base in ranges:
            lower[i], upper[i] = ranges[base]
    return lower, upper


class Env(_EnvBase):
    """One scenario of an experiment as a Gymnasium environment.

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
    record:     keep the episode's trajectory (trajectory(), render()).
    dtype:      the observations' and the spaces' dtype (np.float32 for SB3); the engine
                computes in float64 either way.
    normalize_actions: with action="inputs", actions in [-1, 1] mapped linearly onto the input
                bounds (the Box becomes [-1, 1]); "pid_gains" actions are in [-1, 1] already.
    normalize_observations: True, or a dict {state or input: (low, high)} of ranges: each
                entry with a finite range (a feature's from `observation:`, else the dict's,
                else the plant's declared lower/upper; a setpoint has its state's) mapped so
                that the range is [-1, 1], and clipped to it; the Box says so. Entries without
                one are left as they are, unbounded.
    reward:     None for -(the step's cost), a callable reward(obs, action, next_obs, info)
                -> float on what the agent saw and did (info["cost"] holds the cost), or cost
                terms {"setpoint_error": {state: w}, "input_change": {input: q}} (a dict, or
                a YAML file holding them) that replace loop.cost: the reward is minus the
                cost they define (weights not given are 0).
    render_mode: None or "rgb_array" (render() draws the episode so far; needs matplotlib).
    constraint_penalty: None, a weight W, or {"weight": W, "form": "linear" | "quadratic",
                "failure_cost": F}: W * sum of the step's violations (squared with
                "quadratic") * dt is subtracted from the reward, and F once per episode on
                its first hard violation (docs/python.md#constraints).
    terminate_on_violation: end the episode (terminated) on the step that violates a hard
                limit (pc-gym's done_on_cons_vio).

    With constraints in the scenario, info["constraints"] holds the step's margin and whether it
    is violated per limit (the trajectory's margin columns), the penalty and whether a hard
    limit was violated; on the episode's last step also "metrics", the four metrics per
    constraint of the steps taken (Experiment.simulate's summary["constraints"]).

    An episode ends (terminated) after the scenario's last step and is never truncated. The
    observation returned with terminated is that of the final state (the one the last action
    led to), as a controller would see it before one more step. reset(seed=s) gives the episode
    of ``simulate(seed=s)``; reset() without a seed draws the episode's seed from np_random.
    A scenario whose plant is drawn (docs/uncertainty.md) draws a new plant at every reset, from
    the episode's seed, the plant simulate(seed=s) draws; a scenario with its own parameter
    values simulates that plant. The reset's info["plant_parameters"] gives {name: value} of
    each parameter the scenario varies (varied_parameters, its param_<name> columns), when it
    varies any.
    Actions outside the Box are clipped, as every controller's: inputs to their bounds by the
    loop, gains' a to [-1, 1]; info["clipped"] flags a step whose action the engine clipped.
    During the loop's warm-up (loop.warmup, the first steps of each sub-episode) the loop
    applies the warm-up inputs whatever the action; info["warmup"] flags those steps. Env
    pickles and deep-copies: the copy replays the episode so far and continues exactly as the
    original would.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, experiment, scenario="", action="inputs", like="", noise=True, record=False,
                 *, dtype=np.float64, normalize_actions=False, normalize_observations=False,
                 reward=None, render_mode=None, constraint_penalty=None,
                 terminate_on_violation=False):
        """An environment over one scenario of `experiment`; the class docstring lists the
        arguments. Raises ValueError for an unknown render_mode, a bad constraint_penalty or
        one (or terminate_on_violation) on a scenario without constraints, TypeError for a
        reward that is not callable, ConfigError for an unknown scenario, action mode or
        controller."""
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode={render_mode!r}: expected None or 'rgb_array'")
        _check_reward(reward)
        self._arguments = dict(scenario=scenario, action=action, like=like, noise=noise,
                               record=record, dtype=np.dtype(dtype).name,
                               normalize_actions=normalize_actions,
                               normalize_observations=normalize_observations,
                               render_mode=render_mode, constraint_penalty=constraint_penalty,
                               terminate_on_violation=terminate_on_violation)
        self.experiment, reward = _rewarded(_experiment(experiment), reward)
        self.render_mode = render_mode
        self._stepper = _gainsched._Stepper(self.experiment, scenario, action, like, noise,
                                            record or render_mode is not None)
        self._interface = _Interface(self.experiment, self._stepper, dtype, normalize_actions,
                                     normalize_observations)
        self._constraints = _step_constraints(self.experiment, self._stepper,
                                              self._stepper.scenario, constraint_penalty,
                                              terminate_on_violation)
        self._ended = False
        self.observation_space = self._interface.observation_space
        self.action_space = self._interface.action_space
        self.observation_names = self._interface.observation_names
        self.action_names = self._interface.action_names
        self.action_mode = self._stepper.action_mode
        self.scenario = self._stepper.scenario
        self.varied_parameters = self._stepper.varied_parameters
        self.reward_function = reward
        self.episode_seed = None
        self._warmup = self._interface.warmup_mask(self.experiment.scenario_steps(self.scenario))
        # The stepper's actions of the episode so far: what a pickled copy replays.
        self._actions = np.zeros((len(self._warmup), len(self.action_names)))
        self._steps = 0
        self._observation = None
        # Each call whole, with its info, when several threads share the environment (the C++
        # stepper also serialises its own calls): docs/python.md#threads.
        self._lock = threading.RLock()

    @property
    def gain_bounds(self):
        """(low, high) of the gains the actions map onto (action "pid_gains")."""
        return self._stepper.action_lower, self._stepper.action_upper

    @property
    def steps_per_episode(self):
        """int: the control steps of one episode of the scenario."""
        return self._stepper.total_steps

    @property
    def plant_parameters(self):
        """dict {name: value}: the simulated plant's value of each parameter the scenario varies
        (varied_parameters), in the sub-episode under way. A scenario that draws its plant draws
        it at every reset(), from the episode's seed (as simulate(seed=...) does), and before
        the first reset() these are the nominal values; empty when the scenario varies no
        parameter (the plant is the nominal model)."""
        with self._lock:
            return self._stepper.plant_parameters

    def physical_action(self, action):
        """The action the engine applies for `action` (with normalize_actions: in the inputs'
        units), before the loop clips it to the bounds."""
        return np.array(self._interface.physical(action), dtype=np.float64)

    def reset(self, *, seed=None, options=None):
        """Starts an episode: that of simulate(seed=seed), or with a seed drawn from np_random;
        returns (observation, info). `options` is accepted and unused."""
        with self._lock:
            super().reset(seed=seed)
            if seed is None:
                seed = int(self.np_random.integers(_SEED_LIMIT))
            self.episode_seed = int(seed)
            self._steps = 0
            self._ended = False
            self._constraints.reset()
            self._observation = self._interface.observe(self._stepper.reset(self.episode_seed))
            info = self._info()
            if self.varied_parameters:
                info["plant_parameters"] = self._stepper.plant_parameters
            return self._observation, info

    def step(self, action):
        """Applies `action` for one control step; returns (observation, reward, terminated,
        truncated, info). ValueError for an action of the wrong shape or not finite;
        RuntimeError before reset() or after the episode's end."""
        with self._lock:
            if self._ended:
                raise RuntimeError("step() after the episode's end (a hard constraint was "
                                   "violated): reset() starts another")
            chosen = self._interface.physical(action)
            raw, cost, terminated = self._stepper.step(chosen)
            step = self._steps
            self._actions[step] = chosen
            self._steps = step + 1
            info = self._info()
            observation = self._interface.observe(raw)
            previous, self._observation = self._observation, observation
            info["cost"] = cost
            info["warmup"] = bool(self._warmup[step])
            info["clipped"] = self._stepper.clipped
            penalty, hard_violation = 0.0, False
            if self._constraints.active:
                info["constraints"], penalty, hard_violation = self._constraints.step_info(
                    self._stepper)
            if self._constraints.terminate and hard_violation:
                terminated = self._ended = True
            if terminated and self._constraints.active:
                info["constraints"]["metrics"] = self._stepper.violations
        if self.reward_function is None:
            reward = -cost
        else:
            reward = float(self.reward_function(previous, action, observation, info))
        return observation, reward - penalty, terminated, False, info

    def _info(self):
        return {
            "seed": self.episode_seed,
            "sub_episode": self._stepper.sub_episode,
            "step": self._stepper.steps_taken,
            "state": self._stepper.state,
        }

    def trajectory(self):
        """The episode so far as a dict of NumPy columns (with record=True), the columns of
        ``simulate``'s trajectory."""
        with self._lock:
            values = self._stepper.trajectory_values
        columns = self._stepper.trajectory_columns
        return {name: values[:, i].copy() for i, name in enumerate(columns)}

    def render(self, mode=None, render_mode=None):
        """The episode so far drawn as an RGB image (H, W, 3) of uint8: each controlled state with
        its setpoint, and the inputs, over time. Needs render_mode="rgb_array" (or mode= /
        render_mode= here) and matplotlib; None when the environment has no render mode."""
        mode = mode or render_mode or self.render_mode
        if mode is None:
            return None
        if mode != "rgb_array":
            raise ValueError(f"render mode {mode!r}: expected 'rgb_array'")
        if not (self._arguments["record"] or self.render_mode is not None):
            raise ValueError("render() draws the recorded episode: make the Env with "
                             "render_mode='rgb_array' or record=True")
        from .render import draw_episode

        try:
            return draw_episode(self.trajectory(), self.experiment, self.scenario)
        except ImportError as error:
            raise RenderDependencyMissing(
                f"Env.render() draws with matplotlib, which is not importable ({error}): "
                "install python3-matplotlib") from error

    # Pickling: the arguments, the generators and the episode's actions, replayed on load.
    def __getstate__(self):
        with self._lock:
            return {
                "format": 1,
                "experiment": self.experiment,
                "arguments": self._arguments,
                "reward": None if self.reward_function is None
                else _picklable(self.reward_function, "Env(reward=...)"),
                "np_random": (self._np_random, self._np_random_seed),
                "spaces": (self.observation_space, self.action_space),
                "episode_seed": self.episode_seed,
                "actions": self._actions[: self._steps].copy(),
                "observation": self._observation,
                "spec": self.spec,
                "ended": self._ended,
                "failed": self._constraints.failed.copy(),
            }

    def __setstate__(self, state):
        if state.get("format") != 1:
            raise ValueError("not the pickled state of a gainsched.Env (format 1)")
        Env.__init__(self, state["experiment"], reward=_unpickled(state["reward"]),
                     **state["arguments"])
        self._np_random, self._np_random_seed = state["np_random"]
        self.observation_space, self.action_space = state["spaces"]
        self.spec = state["spec"]
        self.episode_seed = state["episode_seed"]
        if self.episode_seed is not None:
            self._stepper.reset(self.episode_seed)
            for action in state["actions"]:
                self._stepper.step(action)
            self._actions[: len(state["actions"])] = state["actions"]
            self._steps = len(state["actions"])
        self._observation = state["observation"]
        self._ended = state.get("ended", False)
        self._constraints.failed[:] = state.get("failed", False)


class VectorEnv(_VectorBase):
    """`num_envs` copies of Env(experiment, scenario, action, like, noise, ...) stepped in one
    C++ call, as a Gymnasium 1.x vector environment with same-step autoreset
    (metadata["autoreset_mode"] is AutoresetMode.SAME_STEP).

    Observations (num_envs, n), rewards, terminated and truncated (num_envs,). reset(seed=s)
    seeds copy i with s + i; reset(seed=[s0, s1, ...]) gives each copy its seed (None: drawn
    from np_random). All copies run the same scenario, so they end together (unless
    terminate_on_violation ends some earlier); the step a copy ends resets it and returns its
    new first observation. The info follows Gymnasium 1.x: each key
    with its boolean mask "_key"; on the ending step info["final_obs"] (an object array: each
    ended copy's final observation, None for the others), info["final_info"] (the ended copies'
    step info) and their masks, and the reset's info["seed"] (and info["plant_parameters"], a
    dict of (num_envs,) arrays with its masks, when the scenario varies parameters: each copy
    draws its own plant from its seed); info["final_observation"] (0.29's
    name) holds the final observations as one (num_envs, n) array (rows of copies that did not
    end: their observation). dtype, normalize_actions, normalize_observations, reward,
    constraint_penalty, terminate_on_violation and render_mode are Env's options (render()
    gives a tuple of the copies' images, as SyncVectorEnv); info["constraints"] is
    Env's with an array per key (and its mask), "metrics" an object array (None for the copies
    that did not end)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10,
                "autoreset_mode": AutoresetMode.SAME_STEP}

    def __init__(self, experiment, num_envs, scenario="", action="inputs", like="", noise=True, *,
                 dtype=np.float64, normalize_actions=False, normalize_observations=False,
                 reward=None, constraint_penalty=None, terminate_on_violation=False,
                 render_mode=None):
        """`num_envs` copies of Env(experiment, scenario, ...); the class docstring lists the
        arguments. Raises TypeError for a reward that is not callable, ValueError for num_envs
        < 1 and as Env for the constraint options, ConfigError for an unknown scenario, action
        mode or controller."""
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode={render_mode!r}: expected None or 'rgb_array'")
        _check_reward(reward)
        self._arguments = dict(scenario=scenario, action=action, like=like, noise=noise,
                               dtype=np.dtype(dtype).name, normalize_actions=normalize_actions,
                               normalize_observations=normalize_observations,
                               constraint_penalty=constraint_penalty,
                               terminate_on_violation=terminate_on_violation,
                               render_mode=render_mode)
        self.experiment, reward = _rewarded(_experiment(experiment), reward)
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        self._stepper = _gainsched._VectorStepper(
            self.experiment, self.num_envs, scenario, action, like, noise,
            render_mode is not None)
        self._interface = _Interface(self.experiment, self._stepper, dtype, normalize_actions,
                                     normalize_observations)
        self.single_observation_space = self._interface.observation_space
        self.single_action_space = self._interface.action_space
        self.observation_space = _batched(self.single_observation_space, self.num_envs)
        self.action_space = _batched(self.single_action_space, self.num_envs)
        self.observation_names = self._interface.observation_names
        self.action_names = self._interface.action_names
        self.action_mode = self._stepper.action_mode
        self.reward_function = reward
        self.seeds = None
        self.scenario = scenario or self.experiment.simulate_defaults["scenario"]
        self.varied_parameters = self._stepper.varied_parameters
        self._constraints = _step_constraints(self.experiment, self._stepper, self.scenario,
                                              constraint_penalty, terminate_on_violation,
                                              self.num_envs)
        self._warmup = self._interface.warmup_mask(self.experiment.scenario_steps(self.scenario))
        self.steps_per_episode = len(self._warmup)
        self._actions = np.zeros((self.steps_per_episode, self.num_envs, len(self.action_names)))
        # Per copy: its steps so far (copies end apart with terminate_on_violation).
        self._steps = np.zeros(self.num_envs, dtype=np.int64)
        self._observations = None
        self._all = np.ones(self.num_envs, dtype=bool)
        self._copy_random = [None] * self.num_envs
        # A step and its autoreset as one call when threads share it (docs/python.md#threads).
        self._lock = threading.RLock()

    def reset(self, *, seed=None, options=None):
        """Starts every copy's episode: seed=s seeds copy i with s + i, seed=[...] each copy
        (None: from its generator), None all from their generators; returns (observations,
        info) with info["seed"]. `options` is accepted and unused."""
        with self._lock:
            if seed is None or isinstance(seed, (int, np.integer)):
                super().reset(seed=None if seed is None else int(seed))
                seeds = [None] * self.num_envs if seed is None else [
                    int(seed) + i for i in range(self.num_envs)]
            else:
                seeds = list(seed)
                if len(seeds) != self.num_envs:
                    raise ValueError(f"reset(seed=...): {len(seeds)} seeds for {self.num_envs} "
                                     "environments")
            return self._reset_copies(seeds, None)

    def _reset_copies(self, seeds, mask):
        """Resets the copies `mask` selects (None: all) with `seeds` (None: drawn); returns
        (observations, info)."""
        # Copy i is Env i of a SyncVectorEnv: reset(seed=s) seeds its generator with s,
        # and reset() draws the episode's seed from that generator.
        chosen = list(self.seeds) if mask is not None else [None] * self.num_envs
        for i, given in enumerate(seeds):
            if mask is not None and not mask[i]:
                continue
            if given is not None:
                self._copy_random[i] = _generator(int(given))
                chosen[i] = int(given)
            else:
                if self._copy_random[i] is None:
                    self._copy_random[i] = _generator(
                        int(self.np_random.integers(_SEED_LIMIT)))
                chosen[i] = int(self._copy_random[i].integers(_SEED_LIMIT))
        self.seeds = chosen
        selected = self._all.copy() if mask is None else np.asarray(mask, dtype=bool)
        self._steps[selected] = 0
        self._constraints.reset(selected)
        self._observations = self._interface.observe(
            self._stepper.reset(chosen, None if mask is None else selected.tolist()))
        info = {"seed": np.array(chosen), "_seed": selected.copy()}
        if self.varied_parameters:
            # Gymnasium 1.x's layout of a dict entry: its own keys' masks inside, and its mask.
            drawn = self._stepper.plant_parameters
            info["plant_parameters"] = {}
            for name, values in drawn.items():
                info["plant_parameters"][name] = values
                info["plant_parameters"]["_" + name] = selected.copy()
            info["_plant_parameters"] = selected.copy()
        return self._observations, info

    def step(self, actions):
        """Applies row i of `actions` to copy i; returns (observations, rewards, terminated,
        truncated, info), resetting every copy on the step they end (same-step autoreset).
        ValueError naming a bad row before any copy steps."""
        with self._lock:
            chosen = self._interface.physical(actions)
            raw, costs, terminated = self._stepper.step(chosen)
            steps = self._steps.copy()
            self._actions[steps, np.arange(self.num_envs)] = chosen
            self._steps += 1
            observations = self._interface.observe(raw)
            truncated = np.zeros(self.num_envs, dtype=bool)
            warmup = self._warmup[steps]
            info = {"cost": costs, "_cost": self._all.copy(),
                    "warmup": warmup, "_warmup": self._all.copy(),
                    "clipped": self._stepper.clipped,
                    "_clipped": self._all.copy()}
            penalties = 0.0
            if self._constraints.active:
                info["constraints"], penalties, hard = self._constraints.vector_info(
                    self._stepper, self._all)
                if self._constraints.terminate:
                    terminated = terminated | hard
            if self.reward_function is None:
                rewards = -costs
            else:
                rewards = np.array([
                    float(self.reward_function(self._observations[i], actions[i], observations[i],
                                               _row(info, i)))
                    for i in range(self.num_envs)])
            rewards = rewards - penalties
            ended = terminated | truncated
            if ended.any():
                if self._constraints.active:
                    metrics = np.full(self.num_envs, None, dtype=object)
                    for i in np.flatnonzero(ended):
                        metrics[i] = self._stepper.violations(int(i))
                    info["constraints"]["metrics"] = metrics
                    info["constraints"]["_metrics"] = ended.copy()
                # Same-step autoreset: the ended copies start again.
                info["final_observation"] = observations
                info["final_obs"] = _per_env(observations, ended)
                info["_final_obs"] = ended.copy()
                info["final_info"] = {key: value.copy() for key, value in info.items()
                                      if key in ("cost", "_cost", "warmup", "_warmup",
                                                 "clipped", "_clipped")}
                if "constraints" in info:
                    info["final_info"]["constraints"] = info["constraints"]
                    info["final_info"]["_constraints"] = ended.copy()
                info["_final_info"] = ended.copy()
                self._observations = observations
                observations, reset_info = self._reset_copies(
                    [None] * self.num_envs, None if ended.all() else ended)
                info.update(reset_info)
            else:
                self._observations = observations
        return observations, rewards, terminated, truncated, info

    # Gymnasium 1.x's call / get_attr / set_attr: the copies share their settings, so an
    # attribute is the vector environment's, given once per copy; "episode_seed" is each copy's.
    def call(self, name, *args, **kwargs):
        """The attribute `name` (called with the arguments when it is a method), once per copy."""
        if name == "episode_seed":
            return tuple(self.seeds or [None] * self.num_envs)
        value = getattr(self, name)
        if callable(value):
            value = value(*args, **kwargs)
        return (value,) * self.num_envs

    def get_attr(self, name):
        """The attribute `name`, once per copy."""
        return self.call(name)

    def set_attr(self, name, values):
        """Sets attribute `name`: one value, or one per copy, all the same (the copies share
        their settings; ValueError otherwise)."""
        if not isinstance(values, (list, tuple)):
            values = [values] * self.num_envs
        if len(values) != self.num_envs:
            raise ValueError(f"set_attr({name!r}): {len(values)} values for {self.num_envs} "
                             "environments")
        if any(v is not values[0] and not _same(v, values[0]) for v in values[1:]):
            raise ValueError(f"set_attr({name!r}): the copies of a gainsched.VectorEnv share "
                             "their settings, so every value must be the same")
        setattr(self, name, values[0])

    def trajectory(self, copy):
        """Copy `copy`'s episode so far as a dict of NumPy columns (with render_mode set), as
        Env.trajectory()."""
        columns, values = self._stepper.trajectory(int(copy))
        return {name: values[:, i].copy() for i, name in enumerate(columns)}

    def render(self):
        """As Gymnasium's SyncVectorEnv: a tuple of each copy's Env.render() image (with
        render_mode="rgb_array": its episode so far drawn, needs matplotlib); None without a
        render mode."""
        if self.render_mode is None:
            return None
        from .render import draw_episode

        try:
            return tuple(draw_episode(self.trajectory(i), self.experiment, self.scenario)
                         for i in range(self.num_envs))
        except ImportError as error:
            raise RenderDependencyMissing(
                f"VectorEnv.render() draws with matplotlib, which is not importable ({error}): "
                "install python3-matplotlib") from error

    def __getstate__(self):
        with self._lock:
            return {
                "format": 1,
                "experiment": self.experiment,
                "num_envs": self.num_envs,
                "arguments": self._arguments,
                "reward": None if self.reward_function is None
                else _picklable(self.reward_function, "VectorEnv(reward=...)"),
                "np_random": (self._np_random, self._np_random_seed, self._copy_random),
                "spaces": (self.single_observation_space, self.single_action_space,
                           self.observation_space, self.action_space),
                "seeds": self.seeds,
                "steps": self._steps.copy(),
                "actions": self._actions[: int(self._steps.max())].copy(),
                "observations": self._observations,
                "closed": self.closed,
                "spec": self.spec,
                "failed": self._constraints.failed.copy(),
            }

    def __setstate__(self, state):
        if state.get("format") != 1:
            raise ValueError("not the pickled state of a gainsched.VectorEnv (format 1)")
        VectorEnv.__init__(self, state["experiment"], state["num_envs"],
                           reward=_unpickled(state["reward"]), **state["arguments"])
        self._np_random, self._np_random_seed, self._copy_random = state["np_random"]
        (self.single_observation_space, self.single_action_space, self.observation_space,
         self.action_space) = state["spaces"]
        self.spec = state["spec"]
        self.closed = state["closed"]
        self.seeds = state["seeds"]
        if self.seeds is not None:
            self._stepper.reset(self.seeds)
            steps = np.asarray(state.get("steps", np.full(self.num_envs, len(state["actions"]))))
            for t, actions in enumerate(state["actions"]):
                # Each copy replays its own steps: copies may have ended and restarted apart.
                self._stepper.step(actions, (steps > t).tolist())
            self._actions[: len(state["actions"])] = state["actions"]
            self._steps = steps.astype(np.int64)
        self._observations = state["observations"]
        self._constraints.failed[:] = state.get("failed", False)


def _check_reward(reward):
    if reward is not None and not callable(reward) and not is_terms(reward):
        raise TypeError(f"reward={reward!r}: expected None or a callable "
                        "reward(obs, action, next_obs, info) -> float, or cost terms (a dict, "
                        "or a .yaml file, of setpoint_error and input_change)")


def _rewarded(experiment, reward):
    """(experiment, reward function): cost terms become the experiment's loop.cost, so that
    minus the engine's cost is the reward they define (reward.py)."""
    if reward is not None and is_terms(reward):
        return with_cost_terms(experiment, reward), None
    return experiment, reward


def _step_constraints(experiment, stepper, scenario, penalty, terminate_on_violation, copies=1):
    """The scenario's constraints in a step (constraints.py); ValueError for a penalty or a
    termination asked of a scenario without constraints, which would silently do nothing."""
    constraints = StepConstraints(stepper, experiment.dt, penalty, terminate_on_violation,
                                  copies)
    if not constraints.active and (penalty is not None or constraints.terminate):
        raise ValueError(f"constraint_penalty / terminate_on_violation: scenario "
                         f"'{scenario}' has no "
                         "constraints (loop.constraints, docs/constraints.md)")
    return constraints


def _generator(seed):
    """gymnasium.utils.seeding.np_random(seed)'s generator (Env.reset(seed=) seeds this way)."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))


def _row(info, i):
    """Copy i's part of a vector info (without the masks): what Env's info holds."""
    return {key: _row(value, i) if isinstance(value, dict) else value[i]
            for key, value in info.items() if not key.startswith("_")}


def _same(a, b):
    try:
        return bool(np.all(a == b))
    except Exception:
        return False


def _batched(space, count):
    return Box(np.tile(space.low, (count, 1)), np.tile(space.high, (count, 1)), None, space.dtype)


def _per_env(observations, present):
    """Row i of `observations` where present[i], None elsewhere: Gymnasium 1.x's final_obs."""
    rows = np.full(len(observations), None, dtype=object)
    for i in np.flatnonzero(present):
        rows[i] = observations[i].copy()
    return rows
