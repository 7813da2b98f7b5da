"""The sampled sensor-effector states (swarmtai.world.states): the vector, its levels and keys by
hand, and the kernel's and the reference's accumulators against the same measure computed from
a full trace."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

from swarmtai.neat.config import NeatConfig
from swarmtai.neat.phenotype import compile_genome
from swarmtai.neat.population import Population
from swarmtai.sim.reference import ReferenceSimulator
from swarmtai.sim.taichi_sim import TaichiSimulator
from swarmtai.tasks import get_task
from swarmtai.tasks.placement import random_poses
from swarmtai.world.layout import AGGREGATION, SHARING
from swarmtai.world.params import SimParams
from swarmtai.world.states import (
    StateSampling,
    dead_vector,
    from_trace,
    levels,
    reduce_sectors,
    state_keys,
    state_vectors,
    vector_size,
)


def test_eight_sectors_reduce_to_four_by_the_minimum_of_three_neighbours() -> None:
    s = np.array([0.9, -0.2, 0.5, 0.7, 1.0, 0.3, -0.8, 0.6], np.float32)
    # front min(s7, s0, s1), left min(s1, s2, s3), back min(s3, s4, s5), right min(s5, s6, s7)
    assert reduce_sectors(s).tolist() == pytest.approx([-0.2, -0.2, 0.3, -0.8])


def test_vector_sizes_are_the_originals() -> None:
    assert vector_size(AGGREGATION) == 12
    assert vector_size(SHARING) == 17


def test_levels_round_half_up_not_to_even() -> None:
    v = np.array([-1.0, -0.5, -0.49, 0.0, 0.49, 0.5, 1.0], np.float32)
    # floor((v + 1) / 2 * 2 + 1/2): -0.5 -> 1.0 + ... = 1 (Python's round(0.5) would give 0)
    assert levels(v, 3).tolist() == [0, 1, 1, 1, 1, 2, 2]
    assert levels(np.array([0.0, -0.01], np.float32), 2).tolist() == [1, 0]
    assert levels(np.array([-0.25, -0.26, 0.75], np.float32), 5).tolist() == [2, 1, 4]


@settings(max_examples=300, deadline=None)
@given(
    value=hs.floats(-1.0, 1.0, width=32, allow_nan=False),
    bins=hs.integers(2, 12),
)
def test_levels_are_the_exact_rounded_value(value: float, bins: int) -> None:
    exact = math.floor((Fraction(value) + 1) / 2 * (bins - 1) + Fraction(1, 2))
    assert levels(np.array([value], np.float32), bins)[0] == exact


def test_a_dead_robot_has_the_dead_vector_and_key() -> None:
    assert dead_vector(SHARING).tolist() == [1.0] * 12 + [-1.0, -1.0, 0.0, 0.0, -1.0]
    assert dead_vector(AGGREGATION).tolist() == [1.0] * 8 + [-1.0, 0.0, 0.0, -1.0]
    inputs = np.zeros((2, SHARING.n_inputs), np.float32)
    outputs = np.full((2, 3), 0.8, np.float32)
    alive = np.array([True, False])
    v = state_vectors(SHARING, inputs, outputs, alive)
    assert v[1].tolist() == dead_vector(SHARING).tolist()
    assert v[0].tolist() == [0.0] * 14 + [0.0, 0.0, 1.0]  # stopped: wheels 0, stop +1
    assert state_keys(v, alive, 3)[1] == -1


def test_wheels_and_stop_come_from_the_outputs() -> None:
    inputs = np.ones((1, AGGREGATION.n_inputs), np.float32)
    v = state_vectors(AGGREGATION, inputs, np.array([[0.75, 0.25, 0.5]], np.float32), [True])
    assert v[0, 8:].tolist() == [1.0, 0.5, -0.5, -1.0]  # count, 2 o - 1 twice, not stopped


def test_keys_are_the_levels_as_base_bins_digits() -> None:
    v = np.array([[1.0] * 8 + [-1.0, 0.0, 0.0, -1.0]], np.float32)  # levels 2 x8, 0, 1, 1, 0
    key = 2 * sum(3**j for j in range(8)) + 3**9 + 3**10
    assert state_keys(v, np.array([True]), 3).tolist() == [key]


def small_batch(task_name: str, steps: int, energy_max: float):
    task = get_task(task_name)
    params = SimParams(steps=steps, energy_max=energy_max)
    population = Population(
        task.n_inputs, task.n_outputs, NeatConfig(population=3), np.random.default_rng(4)
    )
    phenotypes = [compile_genome(g) for g in population.ask()]
    poses = random_poses(2, task.n_robots, params, np.random.default_rng(5), energy=task.energy)
    return task, params, phenotypes, poses


@pytest.mark.parametrize(("task_name", "energy_max"), [("sharing", 40.0), ("aggregation", 1000.0)])
def test_kernel_accumulators_equal_the_measure_from_the_full_trace(
    task_name: str, energy_max: float
) -> None:
    """Both accumulators at once, robots dying (sharing: energy for about 40 steps), worlds
    settling, every layout of the Taichi kernel and both stores (NumPy arrays, and the Taichi
    ndarrays a GPU keeps on the device)."""
    task, params, phenotypes, poses = small_batch(task_name, 120, energy_max)
    sampling = StateSampling(every=5, bins=3, windows=4)
    for layout, device in (("world", False), ("robot", False), ("robot", True)):
        sim = TaichiSimulator(task, params, layout=layout, device_arrays=device, states=sampling)
        result = sim.run(phenotypes, poses, trace=True)
        assert result.trace is not None
        keys, windows = from_trace(
            task.spec, result.trace.inputs, result.trace.outputs, result.trace.energy, sampling
        )
        assert result.state_keys is not None
        assert result.state_windows is not None
        assert result.state_keys.shape == (3, 2, 24, task.n_robots)
        np.testing.assert_array_equal(result.state_keys, keys)
        np.testing.assert_allclose(result.state_windows, windows, rtol=1e-12, atol=1e-12)
        if task_name == "sharing":
            assert (result.state_keys == -1).any()  # the dead are counted as dead
        assert len(np.unique(result.state_keys)) > 3


@pytest.mark.parametrize("task_name", ["sharing", "aggregation"])
def test_reference_accumulators_equal_the_measure_from_its_trace(task_name: str) -> None:
    task, params, phenotypes, poses = small_batch(task_name, 40, 15.0)
    sampling = StateSampling(every=4, bins=4, windows=2)
    result = ReferenceSimulator(task, params, states=sampling).run(
        phenotypes[:2], poses, trace=True
    )
    assert result.trace is not None
    keys, windows = from_trace(
        task.spec, result.trace.inputs, result.trace.outputs, result.trace.energy, sampling
    )
    np.testing.assert_array_equal(result.state_keys, keys)
    np.testing.assert_allclose(result.state_windows, windows, rtol=1e-12, atol=1e-12)


def test_the_accumulators_cost_nothing_when_not_asked_for() -> None:
    task, params, phenotypes, poses = small_batch("aggregation", 30, 1000.0)
    plain = TaichiSimulator(task, params).run(phenotypes, poses)
    assert plain.state_keys is None
    assert plain.state_windows is None
    keyed = TaichiSimulator(task, params, states=StateSampling(bins=3)).run(phenotypes, poses)
    assert keyed.state_windows is None
    np.testing.assert_array_equal(keyed.final_pose, plain.final_pose)  # the model is the same


def test_windows_must_divide_the_samples() -> None:
    task, params, phenotypes, poses = small_batch("aggregation", 30, 1000.0)
    sim = TaichiSimulator(task, params, states=StateSampling(every=5, windows=4))
    with pytest.raises(ValueError, match="multiple"):
        sim.run(phenotypes, poses)
