"""Energy, death and the charging station (paper §4.1, docs/model.md), on both simulators."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from swarmtai.neat.phenotype import compile_genome
from swarmtai.tasks import get_task
from swarmtai.tasks.base import harmonic_mean
from swarmtai.tasks.placement import random_poses
from swarmtai.world.params import LEGACY_STATION, SimParams
from tests.genomes import always_stop, constant, full_speed

FAR = [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)]


def poses_with(first: list[tuple[float, float, float]], trials: int = 1) -> np.ndarray:
    rows = [list(p) for p in first] + [[x, y, 0.0] for x, y in FAR]
    return np.repeat(np.array(rows[:5])[None], trials, axis=0)


def test_always_stop_dies_after_2000_steps_and_fitness_matches_closed_form(make_sim) -> None:
    """Drain 5 units/s = 0.5 per step: e_t = 1000 - 0.5 t, zero from step 2000 on.
    Per robot sum_t e_t = sum_{t=1}^{2000} (1000 - 0.5 t) = 999 500, so
    F_s = 0.9 * 0 + 0.1 * 999 500 / (2500 * 1000) = 0.03998 (Eq. 6). Every robot dies in step
    2000, so A = 1999 steps end with robots alive, and b_simple's energy is
    999 500 / 1999 / 1000 = 0.5 (Eq. 7)."""
    sim = make_sim("sharing")
    rng = np.random.default_rng(3)
    poses = random_poses(1, 5, sim.params, rng, energy=True)
    result = sim.run([compile_genome(always_stop(26))], poses)
    assert np.all(result.death_step == 2000)
    task, params = get_task("sharing"), sim.params
    fitness = task.trial_fitness(result, params)
    assert fitness[0, 0] == pytest.approx(0.03998, rel=1e-12)
    assert harmonic_mean(fitness)[0] == pytest.approx(0.03998, rel=1e-12)
    b = task.behaviours(result, params)
    distance = np.hypot(poses[0, :, 0], poses[0, :, 1]).mean() / params.d_max
    assert b["simple"][0] == pytest.approx([0.0, 0.5], rel=1e-12)
    assert b["extra"][0] == pytest.approx([0.0, 0.5, 0.0, distance], rel=1e-6)


def test_full_speed_dies_after_1000_steps_even_against_a_wall(make_sim) -> None:
    """Both wheels at vmax drain 10 units/s = 1 per step, wherever the walls stop the robot."""
    sim = make_sim("sharing")
    poses = poses_with([(1.40, 0.0, 0.0), (0.0, -0.6, math.pi / 2)])  # robot 0 drives into a wall
    result = sim.run([compile_genome(full_speed(26))], poses, steps=1100, trace=True)
    assert np.all(result.death_step == 1000)
    assert result.trace.pose[0, 0, 1000, 0, 0] == pytest.approx(1.46, abs=0.012)


def test_stopped_robot_on_the_station_never_dies(make_sim) -> None:
    """Selected in step 0, charged from step 1 on (no delay): each step the charge, capped at
    1000, then the idle drain, so it reads 999.5 after every step."""
    sim = make_sim("sharing", dataclasses.replace(SimParams(), charge_delay=0))
    result = sim.run([compile_genome(always_stop(26))], poses_with([(0.0, 0.0, 0.3)]), trace=True)
    assert result.death_step[0, 0].tolist() == [-1, 2000, 2000, 2000, 2000]
    assert result.survivors[0, 0] == 1
    assert result.trace.charging[0, 0, 0, 0] == 0
    assert np.all(result.trace.charging[0, 0, 1:, 0] == 1)
    assert np.all(result.trace.energy[0, 0, 1:, 0] == 999.5)


@pytest.mark.parametrize("order", [(0, 1), (1, 0)])
def test_legacy_station_serves_the_lowest_index_first(make_sim, order) -> None:
    """swarmtai 0.1's rules (``sim.charge_select = "still"`` and the rest of LEGACY_STATION):
    with a 0.1 m charging distance two stopped robots (0.1 m apart) are both within it from the
    start: the lower index takes it, is charged in that very step, keeps it for good, and the
    other one starves."""
    legacy = dataclasses.replace(SimParams(), **LEGACY_STATION)
    sim = make_sim("sharing", dataclasses.replace(legacy, charge_distance=0.1))
    spots = [(0.05, 0.0, 0.0), (-0.05, 0.0, 0.0)]
    first = [spots[order[0]], spots[order[1]]]
    result = sim.run([compile_genome(always_stop(26))], poses_with(first), trace=True)
    assert result.death_step[0, 0].tolist() == [-1, 2000, 2000, 2000, 2000]
    charging = result.trace.charging[0, 0]
    assert np.all(charging[:, 0] == 1)
    assert np.all(charging[:, 1:] == 0)


def test_driving_across_the_station_gains_nothing(make_sim) -> None:
    """A robot crossing the station at full speed moves 12 mm per step (> 2.5 mm): it never
    begins charging and dies after exactly 1000 steps."""
    sim = make_sim("sharing")
    result = sim.run(
        [compile_genome(full_speed(26))], poses_with([(-0.3, 0.0, 0.0)]), steps=1001, trace=True
    )
    assert result.trace.pose[0, 0, 25, 0, 0] == pytest.approx(0.0, abs=0.012)  # on the station
    assert result.trace.charging.sum() == 0
    assert result.death_step[0, 0, 0] == 1000


def test_turning_in_place_on_the_station_charges(make_sim) -> None:
    """Spinning on the spot (vl = -vr) moves the centre 0 m: the robot keeps the station; each
    step it gains 10, capped at 1000, then drains 1 (full wheel speed): 999 after every step."""
    sim = make_sim("sharing", dataclasses.replace(SimParams(), charge_delay=0))
    spinner = constant(26, -50.0, 50.0, -50.0)
    result = sim.run([compile_genome(spinner)], poses_with([(0.0, 0.0, 0.0)]), steps=300)
    assert result.death_step[0, 0, 0] == -1
    assert result.final_energy[0, 0, 0] == pytest.approx(999.0, abs=1e-9)
