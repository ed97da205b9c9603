"""Every public callable of the gainsched package has a docstring that says more than its
signature, and help() shows it (issue 30)."""

import inspect
import pydoc
import re

import pytest

# pybind11 starts a function's __doc__ with its signature lines ("name(self: ...) -> dict",
# "Overloaded function.", "1. name(...)"): they are not documentation.
SIGNATURE = re.compile(r"^(\d+\.\s+)?[A-Za-z_]\w*\(.*\)(\s*->\s*.+)?$")


def documentation(doc):
    """The docstring without pybind11's signature lines, stripped."""
    lines = [
        line
        for line in (doc or "").strip().splitlines()
        if not SIGNATURE.match(line.strip()) and line.strip() != "Overloaded function."
    ]
    return "\n".join(lines).strip()


def is_gainsched(obj):
    return (getattr(obj, "__module__", None) or "").split(".")[0] == "gainsched"


def member_doc(attr):
    """The docstring of a class attribute that is callable or a property, else None."""
    if isinstance(attr, (staticmethod, classmethod)):
        return attr.__func__.__doc__ or ""
    if isinstance(attr, property) or callable(attr):
        return attr.__doc__ or ""
    return None  # data (metadata, constants)


def public_names(gainsched):
    """Every documented object the package offers: its __all__, the extension's public names and
    those of its submodules, and every public method and property of their classes (as their
    defining class in gainsched has them; what a base from another library brings is its own)."""
    objects = {}
    modules = {"gainsched": gainsched}
    for module_name in ["spaces", "env", "exceptions"]:
        modules[f"gainsched.{module_name}"] = getattr(gainsched, module_name)
    modules["gainsched._gainsched"] = gainsched._gainsched
    for module_name, module in modules.items():
        objects[module_name] = module
        names = getattr(module, "__all__", None) or [n for n in dir(module) if not n.startswith("_")]
        names = sorted(names)
        for name in names:
            value = getattr(module, name)
            if (inspect.isclass(value) or callable(value)) and is_gainsched(value):
                # Each object under the shortest name it has: gainsched.Env, not gainsched.env.Env.
                if not any(obj is value for obj in objects.values()):
                    objects[f"{module_name}.{name}"] = value
    for qualified, value in list(objects.items()):
        if not inspect.isclass(value) or issubclass(value, BaseException):
            continue
        seen = set()
        for klass in value.__mro__:
            if not is_gainsched(klass):
                continue
            for name, attr in vars(klass).items():
                if name in seen or (name.startswith("_") and name != "__init__"):
                    continue
                seen.add(name)
                if member_doc(attr) is not None:
                    objects[f"{qualified}.{name}"] = attr
    return objects


def test_the_walk_finds_the_public_api(gainsched):
    names = public_names(gainsched)
    for expected in [
        "gainsched.Experiment.design",
        "gainsched.Experiment.operating_points",
        "gainsched.Experiment.optimal_bound",
        "gainsched.Experiment.simulate",
        "gainsched.Experiment.__init__",
        "gainsched.Experiment.load",
        "gainsched.Experiment.name",
        "gainsched.Plant.derivatives",
        "gainsched.Plant.states",
        "gainsched.Env.step",
        "gainsched.VectorEnv.reset",
        "gainsched.ConfigError",
        "gainsched.derive_seed",
        "gainsched.trajectory_frame",
        "gainsched.spaces",
    ]:
        assert expected in names, expected


def test_no_public_callable_has_an_empty_docstring(gainsched):
    objects = public_names(gainsched)
    undocumented = sorted(
        name
        for name, obj in objects.items()
        if not documentation(member_doc(obj) if not inspect.ismodule(obj) else obj.__doc__)
    )
    assert undocumented == []


@pytest.mark.parametrize("method", ["design", "operating_points", "optimal_bound", "simulate",
                                    "evaluate", "train", "run", "steady_states", "rga"])
def test_the_commands_document_arguments_returns_and_exceptions(gainsched, method):
    doc = documentation(getattr(gainsched.Experiment, method).__doc__)
    for section in (["Args:"] if method not in ("steady_states", "rga") else []) + [
        "Returns:",
        "Raises:",
    ]:
        assert section in doc, f"{method}: no {section}"


def test_help_shows_the_docstrings(gainsched):
    text = pydoc.render_doc(gainsched.Experiment, renderer=pydoc.plaintext)
    for method in ["design", "operating_points", "optimal_bound", "simulate", "train"]:
        first_line = documentation(getattr(gainsched.Experiment, method).__doc__).splitlines()[0]
        assert first_line in text, method
    page = pydoc.render_doc(gainsched, renderer=pydoc.plaintext)
    assert "A gain_table controller designed from the model" in page
    assert "Bad input: an experiment file" in page
