"""The original code's rules where the paper defers to it (docs/original-code.md): evolvable
output steepness, 5 Hz sensing, per-individual trials and the charging distance, on both
simulators."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from swarmtai.config import build_config
from swarmtai.evolve import trial_poses
from swarmtai.neat.genome import ConnectionGene, fully_connected, io_nodes, make_genome
from swarmtai.neat.phenotype import activate, compile_genome
from swarmtai.sim.reference import ReferenceSimulator
from swarmtai.tasks import get_task
from swarmtai.world.layout import ENERGY, STATION
from swarmtai.world.params import SimParams
from tests.genomes import full_speed
from tests.sim.test_energy import poses_with


def _sigmoid(x: float) -> float:
    return 1.0 / (1.0 + math.exp(-x))


def steep_genome():
    """Output 0 reads the energy input (slot 24) with w = 0.5, bias -0.2, steepness -1.7;
    outputs 1 and 2 have no links: sigmoid(k * b) of their biases and steepness."""
    nodes = io_nodes(26, 3, [-0.2, 0.3, -3.0], [-1.7, 2.5, 1.0])
    return make_genome(26, 3, nodes, [ConnectionGene(0, ENERGY, 26, 0.5)])


def test_activate_applies_steepness_by_hand() -> None:
    """sigmoid(k (w x + b)): with x = 1, sigmoid(-1.7 * 0.3) = sigmoid(-0.51) = 0.37519..."""
    x = np.zeros(26)
    x[ENERGY] = 1.0
    out = activate(compile_genome(steep_genome()), x)[26:29]
    assert out[0] == pytest.approx(_sigmoid(-0.51), rel=1e-15)
    assert out[0] == pytest.approx(0.375194, abs=1e-6)
    assert out[1] == pytest.approx(_sigmoid(0.75), rel=1e-15)
    assert out[2] == pytest.approx(_sigmoid(-3.0), rel=1e-15)


def test_trace_outputs_are_steep_sigmoids(make_sim) -> None:
    """At step 0 the energy reading is exactly 2 E / Emax - 1 = 1, so the trace's first outputs
    are sigmoid(-1.7 (0.5 - 0.2)), sigmoid(2.5 * 0.3) and sigmoid(-3) on both simulators."""
    sim = make_sim("sharing")
    trace = sim.run(
        [compile_genome(steep_genome())], poses_with([(0.5, 0.5, 0.0)]), steps=2, trace=True
    ).trace
    assert trace.inputs[0, 0, 0, 0, ENERGY] == 1.0
    expected = [_sigmoid(-0.51), _sigmoid(0.75), _sigmoid(-3.0)]
    assert trace.outputs[0, 0, 0, 0].tolist() == pytest.approx(expected, rel=1e-6)


@pytest.mark.parametrize("task", ["aggregation", "sharing"])
def test_sensors_hold_their_readings_on_odd_steps(make_sim, task: str) -> None:
    """sensor_period = 2: the inputs of every odd step are exactly those of the step before,
    while even steps read anew (robots drive at full speed, so distances and energy change);
    with sensor_period = 1 consecutive readings differ."""
    name_robots = {"aggregation": 7, "sharing": 5}[task]
    n_in = get_task(task).n_inputs
    rng = np.random.default_rng(8)
    genome = full_speed(n_in)
    from swarmtai.tasks.placement import random_poses

    poses = random_poses(2, name_robots, SimParams(), rng, energy=task == "sharing")
    # put robot 0 close to a wall, facing it, so its obstacle readings change every step
    poses[:, 0] = [1.35, 0.0, 0.0]
    sim = make_sim(task)
    inputs = sim.run([compile_genome(genome)], poses, steps=40, trace=True).trace.inputs[0]
    alive = ~np.isnan(inputs[..., 0])
    odd, before = inputs[:, 1::2], inputs[:, 0:-1:2]
    both = alive[:, 1::2] & alive[:, 0:-1:2]
    assert both.sum() > 100
    assert np.array_equal(odd[both], before[both])
    even, prev_odd = inputs[:, 2::2], inputs[:, 1:-1:2]
    assert np.any(even[:, :, 0] != prev_odd[:, :, 0])
    every = make_sim(task, dataclasses.replace(SimParams(), sensor_period=1))
    fresh = every.run([compile_genome(genome)], poses, steps=40, trace=True).trace.inputs[0]
    assert np.any(fresh[:, 1, 0] != fresh[:, 0, 0])


def test_each_genome_can_have_its_own_trials(taichi_sims) -> None:
    """Poses (G, T, R, 3): each genome is simulated in its own trials, exactly as if it were run
    alone in them; the reference agrees at the start state."""
    sim = taichi_sims["sharing"]
    rng = np.random.default_rng(9)
    genomes = [compile_genome(fully_connected(26, 3, rng)) for _ in range(3)]
    from swarmtai.tasks.placement import random_poses

    own = random_poses(6, 5, sim.params, rng, energy=True).reshape(3, 2, 5, 3)
    together = sim.run(genomes, own, steps=120, trace=True)
    for g in range(3):
        alone = sim.run([genomes[g]], own[g], steps=120, trace=True)
        assert np.array_equal(together.trace.pose[g], alone.trace.pose[0])
        assert np.array_equal(together.stats[g], alone.stats[0])
    assert np.array_equal(together.trace.pose[:, :, 0], own.astype(np.float32))
    ref = ReferenceSimulator(sim.spec, sim.params).run(genomes, own, steps=3, trace=True)
    assert np.abs(ref.trace.inputs[:, :, 0] - together.trace.inputs[:, :, 0]).max() < 1e-5
    with pytest.raises(ValueError, match="poses must be"):
        sim.run(genomes, own[:2], steps=2)


def test_individuals_get_their_own_placements_deterministically() -> None:
    """Two individuals of a generation get different trials; the same seed and generation give
    the same ones; another generation others; "shared" gives every individual the same."""
    task = get_task("sharing")
    config = build_config("sharing-fit")
    a = trial_poses(config, task, 3, 4)
    assert a.shape == (4, 10, 5, 3)
    assert not np.allclose(a[0], a[1])
    assert np.array_equal(a, trial_poses(config, task, 3, 4))
    assert not np.allclose(a, trial_poses(config, task, 4, 4))
    shared = trial_poses(build_config("sharing-fit", ["run.placements=shared"]), task, 3, 4)
    assert shared.shape == (10, 5, 3)
    assert np.array_equal(shared, a[0])  # the first individual's trials are the stream's first


def test_charging_distance_is_separate_from_the_station_radius(make_sim) -> None:
    """A robot stopped 0.03 m from the station centre sees the station (radius 0.04) as before;
    it charges with charge_distance 0.04, and starves with charge_distance 0.02 (dies at step
    2000, like any stopped robot)."""
    from tests.genomes import always_stop

    poses = poses_with([(0.03, 0.0, math.pi)])
    results = {}
    for distance in (0.04, 0.02):
        sim = make_sim("sharing", dataclasses.replace(SimParams(), charge_distance=distance))
        results[distance] = sim.run([compile_genome(always_stop(26))], poses, trace=True)
    near, far = results[0.04], results[0.02]
    assert near.death_step[0, 0, 0] == -1
    assert far.death_step[0, 0, 0] == 2000
    np.testing.assert_array_equal(
        near.trace.inputs[0, 0, 0, 0, STATION : STATION + 8],
        far.trace.inputs[0, 0, 0, 0, STATION : STATION + 8],
    )
    assert near.trace.inputs[0, 0, 0, 0, STATION] == pytest.approx(-1.0)  # inside the disc
