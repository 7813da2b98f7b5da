"""The sampled average state (swarmtai.behaviours.average_state) by hand."""

from __future__ import annotations

import numpy as np
import pytest

from swarmtai.behaviours import BEHAVIOURS
from swarmtai.errors import SwarmtaiError
from swarmtai.tasks import get_task
from swarmtai.world.layout import AGGREGATION
from swarmtai.world.params import SimParams
from swarmtai.world.result import SimResult
from swarmtai.world.states import StateSampling, from_trace


def test_windows_are_the_swarm_mean_per_window_in_time_order() -> None:
    """Aggregation, 2 robots, 4 samples (every step), 2 windows: robot 0 always in the same
    state, robot 1 stops from the third sample on."""
    inputs = np.ones((1, 1, 4, 2, AGGREGATION.n_inputs), np.float32)
    inputs[..., 16] = -1.0
    outputs = np.zeros((1, 1, 4, 2, 3), np.float32)
    outputs[..., 0] = 1.0  # left wheel +1
    outputs[..., 1] = 0.5  # right wheel 0
    outputs[..., 2:, 1, 2] = 1.0  # robot 1 stops at samples 2, 3
    death = np.full((1, 1, 2), -1, np.int32)
    sampling = StateSampling(every=1, windows=2)
    energy = np.full((1, 1, 5, 2), 1000.0)
    _, windows = from_trace(AGGREGATION, inputs, outputs, energy, sampling)
    assert windows is not None
    result = SimResult(
        final_pose=np.zeros((1, 1, 2, 3)),
        final_energy=np.zeros((1, 1, 2)),
        death_step=death,
        samples=np.zeros((1, 1, 0, 2, 2)),
        stats=np.zeros((1, 1, 5)),
        state_windows=windows,
    )
    measure = BEHAVIOURS["average-state"]
    options = measure.options({"every": 1, "windows": 2})
    params = SimParams(steps=4)
    vector = measure.describe(get_task("aggregation"), result, params, options)
    moving = [1.0] * 8 + [-1.0, 1.0, 0.0, -1.0]
    half = [1.0] * 8 + [-1.0, 0.5, 0.0, 0.0]  # one robot moving, one stopped (0, 0, +1)
    np.testing.assert_allclose(vector, [moving + half])
    assert measure.dimension(options, params, get_task("aggregation")) == 24


def test_trials_merge_by_the_mean_and_the_distance_is_normalised_manhattan() -> None:
    measure = BEHAVIOURS["average-state"]
    options = measure.options({})
    trials = np.array([[[0.0, 1.0, -1.0, 1.0], [0.0, 0.0, -1.0, 1.0]]])  # 1 genome, 2 trials
    np.testing.assert_allclose(measure.merge(trials, options), [[0.0, 0.5, -1.0, 1.0]])
    a = np.array([[0.0, 0.5, -1.0, 1.0]])
    b = np.array([[1.0, 0.5, 0.0, -1.0], [0.0, 0.5, -1.0, 1.0]])
    # (1 + 0 + 1 + 2) / (2 * 4) = 0.5, and 0 to itself
    np.testing.assert_allclose(measure.distances(a, b, options), [[0.5, 0.0]])


def test_the_samples_must_fill_the_windows() -> None:
    measure = BEHAVIOURS["average-state"]
    with pytest.raises(SwarmtaiError, match="multiple of windows"):
        measure.check(measure.options({"windows": 7}), SimParams(steps=2500))
    measure.check(measure.options({"windows": 10}), SimParams(steps=2500))
