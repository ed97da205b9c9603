"""The scenario's constraints in an environment's step: their margins in info, the penalty on
the reward and the end of an episode on a hard violation (docs/python.md#constraints)."""

import numpy as np

_FORMS = ("linear", "quadratic")


def _number(value, key):
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"constraint_penalty: {key} {value!r} is not a number") from None
    if not np.isfinite(value) or value < 0:
        raise ValueError(f"constraint_penalty: {key} {value} must be finite and >= 0")
    return value


def _penalty_settings(penalty):
    """(weight, form, failure_cost) of constraint_penalty=: None, a weight (linear) or
    {"weight", "form", "failure_cost"} (training.constraint_penalty's keys)."""
    if penalty is None:
        return 0.0, "linear", 0.0
    if isinstance(penalty, dict):
        unknown = sorted(set(penalty) - {"weight", "form", "failure_cost"})
        if unknown:
            raise ValueError(f"constraint_penalty: unknown key(s) {', '.join(unknown)} "
                             "(expected weight, form, failure_cost)")
        if "weight" not in penalty:
            raise ValueError("constraint_penalty: 'weight' is missing")
        weight, form = penalty["weight"], penalty.get("form", "linear")
        failure_cost = _number(penalty.get("failure_cost", 0.0), "failure_cost")
    else:
        weight, form, failure_cost = penalty, "linear", 0.0
    weight = _number(weight, "weight")
    if form not in _FORMS:
        raise ValueError(f"constraint_penalty: form {form!r}: expected 'linear' or 'quadratic'")
    return weight, form, failure_cost


class StepConstraints:
    """What Env and VectorEnv add to a step for the constraints of their scenario.

    Per margin column of simulate's trajectory ("margin_x", "rate_margin_u"), the step's signed
    margin m (the value of the step's trajectory row: the state the step led to, the input
    applied, the move requested) and its violation v = max(0, -m). The penalty of a step is
    weight * sum over the columns of v (linear) or v**2 (quadratic), times dt, plus
    failure_cost on an episode's first step with v > 0 on a hard limit; with
    terminate_on_violation, such a step ends the episode."""

    def __init__(self, stepper, dt, penalty, terminate_on_violation, copies=1):
        """For `stepper`'s margin columns, the control interval `dt`, constraint_penalty= and
        terminate_on_violation=, over `copies` environments; ValueError for a bad penalty."""
        self.names = list(stepper.margin_names)
        self.weight, self.form, self.failure_cost = _penalty_settings(penalty)
        self.terminate = bool(terminate_on_violation)
        self.dt = float(dt)
        self.active = bool(self.names)
        self.failed = np.zeros(copies, dtype=bool)  # per copy: failure_cost charged already

    def reset(self, mask=None):
        """A new episode for the copies `mask` selects (None: all)."""
        self.failed[slice(None) if mask is None else mask] = False

    def penalties(self, margins, hard_violation):
        """The step's penalty from `margins` (one row per copy) and the copies' hard
        violations."""
        penalty = np.zeros(margins.shape[0])
        if self.weight > 0.0:
            violation = np.maximum(0.0, -margins)
            if self.form == "quadratic":
                violation = violation * violation
            penalty = self.weight * violation.sum(axis=-1) * self.dt
        if self.failure_cost > 0.0:
            first = hard_violation & ~self.failed
            penalty = penalty + np.where(first, self.failure_cost, 0.0)
        self.failed |= hard_violation
        return penalty

    def step_info(self, stepper):
        """(info["constraints"] of an Env's step, penalty, hard violation)."""
        margins, hard = stepper.margins
        violated = margins < 0
        hard_violation = bool((violated & hard).any())
        penalty = float(self.penalties(margins[None, :], np.array([hard_violation]))[0])
        info = {
            "margins": dict(zip(self.names, margins.tolist())),
            "violated": dict(zip(self.names, violated.tolist())),
            "penalty": penalty,
            "hard_violation": hard_violation,
        }
        return info, penalty, hard_violation

    def vector_info(self, stepper, mask):
        """(info["constraints"] of a VectorEnv's step, penalties, hard violations), each key with
        Gymnasium's "_key" mask."""
        margins, hard = stepper.margins
        violated = margins < 0
        hard_violation = (violated & hard).any(axis=1)
        penalties = self.penalties(margins, hard_violation)
        info = {"margins": _masked({n: margins[:, j] for j, n in enumerate(self.names)}, mask),
                "violated": _masked({n: violated[:, j] for j, n in enumerate(self.names)}, mask)}
        info.update(_masked({"penalty": penalties, "hard_violation": hard_violation}, mask))
        return info, penalties, hard_violation


def _masked(values, mask):
    out = {}
    for key, value in values.items():
        out[key] = value
        out["_" + key] = mask.copy()
    return out
