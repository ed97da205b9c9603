"""Experiment(source): an experiment file, YAML text or a dict, loaded and validated."""

import json
import os

from . import _gainsched


def Experiment(source, name="<dict>"):
    """Loads an experiment as ``gainsched validate`` does.

    source: a path (str or os.PathLike) to a YAML file; YAML text (a str with a newline); or a
    dict of the same document (``name`` then stands for the file in messages, and relative
    paths in it start from the current directory).
    Returns a gainsched.Experiment (methods simulate, evaluate, train; properties plant,
    scenarios, controllers, ...). Raises ConfigError for a bad experiment.
    """
    if isinstance(source, _gainsched.Experiment):
        return source
    if isinstance(source, dict):
        return _gainsched.Experiment.parse(json.dumps(source, indent=1), os.path.join(os.getcwd(), name))
    if isinstance(source, str) and "\n" in source:
        return _gainsched.Experiment.parse(source, os.path.join(os.getcwd(), "<string>"))
    if isinstance(source, (str, os.PathLike)):
        return _gainsched.Experiment.load(os.fspath(source))
    raise TypeError(
        f"Experiment(source): expected a file name, YAML text or a dict, not {type(source).__name__}"
    )
