"""train() from Python: the progress callback, Ctrl-C stopping it with the checkpoint kept, and
a resume ending where the uninterrupted run ends."""

import os
import signal

import numpy as np
import pytest

from conftest import PAPER

# static_pid.yaml without its simulate: section, and a small training for its controller.
TRAINED = (PAPER / "static_pid.yaml").read_text().split("\nsimulate:")[0] + """
    training:
      optimizer: random_search
      settings: {batch_size: 4}
      scenarios: [test]
      episodes: 1
      evaluations: 24
      noise: false
      seed: 3
      checkpoint_every: 1
"""


@pytest.fixture(scope="module")
def experiment(gainsched):
    return gainsched.Experiment(TRAINED)


def test_callback_sees_every_batch(experiment):
    seen = []
    result = experiment.train("static_pid", threads=1, callback=seen.append)
    assert [p["batch"] for p in seen] == list(range(6))
    assert [p["evaluations"] for p in seen] == [4, 8, 12, 16, 20, 24]
    assert all(p["budget"] == 24 for p in seen)
    assert result["evaluations"] == 24
    assert result["best_cost"] == min(p["batch_best"] for p in seen)
    assert result["parameters"].shape == (6,)
    assert "parameters" in result["policy"]
    # Same seed, other thread count: the same policy and curve.
    again = experiment.train("static_pid", threads=2)
    np.testing.assert_array_equal(again["parameters"], result["parameters"])
    assert [p["best"] for p in again["curve"]] == [p["best"] for p in seen]


def test_ctrl_c_stops_with_the_checkpoint_kept(experiment, tmp_path):
    checkpoint = tmp_path / "checkpoint.json"

    def interrupt(point):
        if point["batch"] == 2:
            os.kill(os.getpid(), signal.SIGINT)  # what Ctrl-C sends

    with pytest.raises(KeyboardInterrupt):
        experiment.train("static_pid", threads=1, callback=interrupt, checkpoint=checkpoint)
    assert checkpoint.exists()
    resumed = experiment.train("static_pid", threads=1, checkpoint=checkpoint, resume=True)
    assert resumed["resumed_at_batch"] == 3
    whole = experiment.train("static_pid", threads=1)
    np.testing.assert_array_equal(resumed["parameters"], whole["parameters"])
    assert resumed["best_cost"] == whole["best_cost"]


def test_an_exception_in_the_callback_ends_training(experiment):
    def fail(point):
        raise RuntimeError("enough")

    with pytest.raises(RuntimeError, match="enough"):
        experiment.train("static_pid", threads=1, callback=fail)
