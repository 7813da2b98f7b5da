"""Sensor readings at hand-computed geometries (docs/model.md, "Sensors"), on both simulators.

A reading is 2 d / range - 1, d the shortest hit distance over a sector's rays from the robot's
perimeter. The first entry of the trace's inputs is what the robots sense at the start state.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from swarmtai.world.layout import CHARGING, COUNT, ENERGY, OBSTACLE, ROBOT, STATION
from tests.genomes import always_stop

FAR_AGG = [(-1.0, -1.0), (-1.0, 0.0), (-1.0, 1.0), (0.0, -1.0), (0.0, 1.0), (-0.5, 0.5)]
FAR_SHARE = [(-1.0, -1.0), (-1.0, 1.0), (0.0, -1.0), (0.0, 1.0)]
ATOL = 2e-6  # the kernel runs in float32


def sense(make_sim, task: str, first: list[tuple[float, float, float]], far) -> np.ndarray:
    sim = make_sim(task)
    poses = np.array([list(p) for p in first] + [[x, y, 0.0] for x, y in far])
    poses = poses[: sim.spec.robots][None]
    genome = always_stop(sim.spec.n_inputs)
    from swarmtai.neat.phenotype import compile_genome

    result = sim.run([compile_genome(genome)], poses, steps=1, trace=True)
    return result.trace.inputs[0, 0, 0].astype(np.float64)  # (robots, inputs)


def test_wall_ahead(make_sim) -> None:
    """Centre 0.09 m from the wall at x = 1.5, facing it: sector 0 sees d = 0.05 (reading 0);
    sectors 1 and 7 (+-45 deg) see d = 0.09 sqrt(2) - 0.04."""
    inputs = sense(make_sim, "aggregation", [(1.41, 0.0, 0.0)], FAR_AGG)
    diagonal = 2 * (0.09 * math.sqrt(2) - 0.04) / 0.1 - 1
    expected = [0.0, diagonal, 1, 1, 1, 1, 1, diagonal]
    assert np.allclose(inputs[0, OBSTACLE : OBSTACLE + 8], expected, atol=ATOL)
    assert np.allclose(inputs[0, ROBOT : ROBOT + 8], 1.0)
    assert inputs[0, COUNT] == -1.0


def test_touching_the_wall_reads_minus_one(make_sim) -> None:
    inputs = sense(make_sim, "aggregation", [(-1.46, 0.0, math.pi)], [*FAR_AGG[1:], (1.0, 0.0)])
    assert inputs[0, OBSTACLE] == pytest.approx(-1.0, abs=ATOL)


def test_two_robots(make_sim) -> None:
    """A at the origin facing B at (0.15, 0); B faces away. Gap 0.15 - 0.08 = 0.07 m:
    obstacle 2*0.07/0.1 - 1 = 0.4, robot 2*0.07/0.25 - 1 = -0.44 (the +-15 deg rays hit
    farther, the 30 deg ray of sector 1 passes 0.075 m from B and misses); count 1/6."""
    inputs = sense(make_sim, "aggregation", [(0.0, 0.0, 0.0), (0.15, 0.0, 0.0)], FAR_AGG[1:])
    a, b = inputs[0], inputs[1]
    assert np.allclose(a[OBSTACLE : OBSTACLE + 8], [0.4, 1, 1, 1, 1, 1, 1, 1], atol=ATOL)
    assert np.allclose(a[ROBOT : ROBOT + 8], [-0.44, 1, 1, 1, 1, 1, 1, 1], atol=ATOL)
    assert np.allclose(b[ROBOT : ROBOT + 8], [1, 1, 1, 1, -0.44, 1, 1, 1], atol=ATOL)
    assert a[COUNT] == pytest.approx(2 * (1 / 6) - 1, abs=1e-6)
    assert b[COUNT] == pytest.approx(2 * (1 / 6) - 1, abs=1e-6)


def test_count_is_centre_to_centre(make_sim) -> None:
    """Two others at 0.2 m and one at 0.3 m (outside 0.25 m): count = 2 of 6."""
    first = [(0.0, 0.0, 0.0), (0.2, 0.0, 0.0), (0.0, 0.2, 0.0), (-0.3, 0.0, 0.0)]
    inputs = sense(make_sim, "aggregation", first, [(1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)])
    assert inputs[0, COUNT] == pytest.approx(2 * (2 / 6) - 1, abs=1e-6)


def test_station_energy_and_charging_inputs(make_sim) -> None:
    """At (0.5, 0). With 4 rays a sector has none straight ahead (they are at +-5.625 and
    +-16.875 deg), and facing the station every ray passes >= 0.5 sin(5.625 deg) = 0.049 m from
    its centre: all miss. Turned by -5.625 deg, the +5.625 deg ray points at the centre; station
    rays start 0.01 m from the robot's centre, so d = 0.49 - 0.04 = 0.45, reading -0.1; the next
    ray is 11.25 deg off and misses.
    Full energy reads +1."""
    facing = sense(make_sim, "sharing", [(0.5, 0.0, math.pi)], FAR_SHARE)
    assert np.allclose(facing[0, STATION : STATION + 8], 1.0)
    inputs = sense(make_sim, "sharing", [(0.5, 0.0, math.pi - math.radians(5.625))], FAR_SHARE)
    assert np.allclose(inputs[0, STATION : STATION + 8], [-0.1, 1, 1, 1, 1, 1, 1, 1], atol=ATOL)
    assert inputs[0, ENERGY] == 1.0
    assert inputs[0, CHARGING] == -1.0
    assert np.allclose(inputs[1, STATION : STATION + 8], 1.0)  # (-1, -1) is 1.41 m away


def test_dead_robots_do_not_sense(make_sim) -> None:
    from swarmtai.neat.phenotype import compile_genome

    sim = make_sim("sharing")
    poses = np.array([[[0.5, 0.5, 0.0], *[[x, y, 0.0] for x, y in FAR_SHARE]]])
    res = sim.run([compile_genome(always_stop(26))], poses, steps=2001, trace=True)
    assert np.all(np.isfinite(res.trace.inputs[0, 0, 1999]))
    assert np.all(np.isnan(res.trace.inputs[0, 0, 2000]))
    assert np.all(np.isnan(res.trace.outputs[0, 0, 2000]))


def test_station_rays_from_inside_the_station(make_sim) -> None:
    """Station rays start 0.01 m from the robot's centre and read 0 from inside the station
    (radius 0.04). At 0.029 m from its centre every ray starts within 0.039 m of it: all eight
    sectors read -1. At 0.035 m, facing straight away, a ray at angle phi from the heading
    starts 0.035^2 + 0.01^2 + 0.0007 cos(phi) from the centre, outside the station for
    cos(phi) > 0.393 (phi < 66.9 deg), and points away from it (a miss); sectors 0, 1 and 7
    (rays at up to 61.9 deg) read +1, the other five start inside and read -1."""
    near = sense(make_sim, "sharing", [(0.029, 0.0, 0.0)], FAR_SHARE)
    assert np.array_equal(near[0, STATION : STATION + 8], [-1.0] * 8)
    edge = sense(make_sim, "sharing", [(0.035, 0.0, 0.0)], FAR_SHARE)
    expected = [1.0, 1.0, -1.0, -1.0, -1.0, -1.0, -1.0, 1.0]
    assert np.array_equal(edge[0, STATION : STATION + 8], expected)
