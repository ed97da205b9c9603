"""reward= as cost terms (docs/python.md#options-dtype-normalisation-reward): the experiment again
with its loop.cost replaced, so that the engine's step cost, whose negative is the reward, is
computed from the terms given."""

import json
import os
import pathlib

from . import _gainsched

_TERMS = ("setpoint_error", "input_change")


def _read_terms(source):
    """The {"setpoint_error": ..., "input_change": ...} mapping of reward=: a dict, or a YAML
    file holding it (at its top, under `cost:` or under `loop: {cost: ...}`)."""
    if isinstance(source, dict):
        return source, "reward"
    import yaml

    path = pathlib.Path(os.fspath(source))
    with open(path) as f:
        document = yaml.safe_load(f)
    where = str(path)
    if isinstance(document, dict) and isinstance(document.get("loop"), dict) \
            and "cost" in document["loop"]:
        document, where = document["loop"]["cost"], f"{path}: loop.cost"
    elif isinstance(document, dict) and "cost" in document:
        document, where = document["cost"], f"{path}: cost"
    if not isinstance(document, dict):
        raise ValueError(f"reward={str(path)!r}: expected a mapping with setpoint_error and/or "
                         "input_change (at the top, under cost: or under loop: cost:)")
    return document, where


def is_terms(reward):
    """Whether reward= gives cost terms (a dict, a .yaml or .yml file) rather than a callable."""
    if isinstance(reward, str):
        return reward.endswith((".yaml", ".yml"))
    return isinstance(reward, (dict, os.PathLike))


def with_cost_terms(experiment, reward):
    """`experiment` with loop.cost made of the terms of `reward` (every weight not given is 0).
    ValueError for an unknown term or a weight that is not a mapping; ConfigError (naming
    loop.cost) for a name that is not a controlled state or input, or a negative weight."""
    terms, where = _read_terms(reward)
    unknown = sorted(set(terms) - set(_TERMS))
    if unknown:
        raise ValueError(f"{where}: unknown cost term(s) {', '.join(map(str, unknown))} "
                         "(expected setpoint_error, input_change)")
    cost = {"setpoint_error": {name: 0.0 for name in experiment.controlled},
            "input_change": {u["name"]: 0.0 for u in experiment.plant.inputs}}
    for term in _TERMS:
        given = terms.get(term) or {}
        if not isinstance(given, dict):
            raise ValueError(f"{where}: {term} must map names to weights, not {given!r}")
        cost[term].update(given)
    version, file, text, source_name = experiment.__getstate__()
    if file:
        with open(file) as f:
            text = f.read()
        source_name = file
    import yaml

    document = yaml.safe_load(text)
    document.setdefault("loop", {})["cost"] = cost
    # JSON is YAML; the source name keeps relative paths (presets, plugins, FMUs) working.
    return _gainsched.Experiment.parse(json.dumps(document, indent=1), source_name)
