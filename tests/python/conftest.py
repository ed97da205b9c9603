"""Shared fixtures of the Python tests, run by ctest (tests/python/CMakeLists.txt) with
PYTHONPATH at the build's python/ folder and GAINSCHED_SOURCE_DIR, GAINSCHED_BUILD_DIR and
GAINSCHED_CLI set."""

import csv
import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

SOURCE = pathlib.Path(os.environ.get("GAINSCHED_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
BUILD = pathlib.Path(os.environ.get("GAINSCHED_BUILD_DIR", SOURCE / "build"))
CLI = pathlib.Path(os.environ.get("GAINSCHED_CLI", BUILD / "bin" / "gainsched"))
PAPER = SOURCE / "examples" / "cstr_paper"


@pytest.fixture(scope="session")
def gainsched():
    import gainsched as module

    return module


@pytest.fixture(scope="session")
def static_pid(gainsched):
    return gainsched.Experiment(PAPER / "static_pid.yaml")


@pytest.fixture(scope="session")
def cirl(gainsched):
    return gainsched.Experiment(PAPER / "cirl_disturbance.yaml")


def run_cli(*args, cwd=SOURCE):
    """Runs the build's CLI; returns its stdout (fails the test on a non-zero exit)."""
    done = subprocess.run([str(CLI), *map(str, args)], cwd=cwd, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done.stdout


def read_trajectory(file):
    """A trajectory.csv as a dict of columns; its 17 significant digits read back to the bits."""
    with open(file, newline="") as f:
        rows = list(csv.reader(f))
    header, values = rows[0], np.array(rows[1:], dtype=float)
    return {name: values[:, i] for i, name in enumerate(header)}


def read_json(file):
    with open(file) as f:
        return json.load(f)
