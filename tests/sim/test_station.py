"""The charging station as the original code builds it (``StaticPointOfCharge``; docs/model.md,
"Energy and the charging station"), by hand, on both simulators.

A step's station acts on the positions after the step's move: release, selection (the nearest
robot within the charging distance, moving or not, dead or alive), then the charge once the
robot has been held more than ``charge_delay`` steps. The charging input reads +1 from the
sensor update after the selection on. Robot 0 is the robot under test; the other four stand
far away at (+-1, +-1) and (0, +-1).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from swarmtai.neat.genome import ConnectionGene, io_nodes, make_genome
from swarmtai.neat.phenotype import compile_genome
from swarmtai.world.layout import CHARGING, ENERGY, STATION
from swarmtai.world.params import LEGACY_STATION, SimParams
from tests.genomes import BIG, always_stop, constant, full_speed

FAR = [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)]
N_IN = 26


def params(**changes) -> SimParams:
    """The default model with no charging delay (the tests count the steps by hand), changed."""
    return dataclasses.replace(SimParams(), **{"charge_delay": 0, **changes})


def poses_with(first: list[tuple[float, float, float]]) -> np.ndarray:
    rows = [list(p) for p in first] + [[x, y, 0.0] for x, y in FAR]
    return np.array(rows[:5])[None]


def slow(speed: float):
    """Both wheels at ``speed`` m/s: the output o with (2 o - 1) vmax = speed, as a bias."""
    o = 0.5 + speed / (2 * SimParams().max_speed)
    return constant(N_IN, math.log(o / (1 - o)), math.log(o / (1 - o)), -BIG)


def drive_while_charging():
    """Full speed while the charging input reads +1, stopped while it reads -1."""
    nodes = io_nodes(N_IN, 3, [BIG, BIG, 0.0])
    return make_genome(N_IN, 3, nodes, [ConnectionGene(0, CHARGING, N_IN + 2, -BIG)])


def run(make_sim, sim_params, genome, first, steps):
    sim = make_sim("sharing", sim_params)
    return sim.run([compile_genome(genome)], poses_with(first), steps=steps, trace=True)


def test_a_robot_crossing_the_zone_is_selected_feels_it_and_is_never_charged(make_sim) -> None:
    """Full speed along x from x = -0.105 (12 mm a step): after steps 7, 8, 9 its centre is at
    -9, 3 and 15 mm, inside a 2 cm charging distance. Step 7 selects it; in steps 8 and 9 it
    has drifted 12 mm (> 2.5 mm), so it is released and selected again in the same step, its
    permanence reset: never charged. The charging input reads +1 at the sensor updates of steps
    8 and 10 (held through 9 and 11), -1 from step 12 on."""
    res = run(make_sim, params(charge_distance=0.02), full_speed(N_IN), [(-0.105, 0, 0)], 14)
    assert res.trace.charging.sum() == 0
    charging = res.trace.inputs[0, 0, :, 0, CHARGING]
    assert charging.tolist() == [-1.0] * 8 + [1.0] * 4 + [-1.0] * 2
    assert res.trace.energy[0, 0, 14, 0] == pytest.approx(1000.0 - 14.0, abs=1e-9)


def test_drift_release_and_reselection_in_the_same_step(make_sim) -> None:
    """1 mm a step from the centre: selected after step 0 (at 1 mm), charged in steps 1 and 2
    (drift 1 and 2 mm), released in step 3 (3 mm > 2.5 mm) and selected again at once, so
    step 3 brings no charge; and so on: no charge in every third step."""
    res = run(make_sim, params(charge_distance=0.02), slow(0.01), [(0.0, 0.0, 0.0)], 15)
    charged = res.trace.charging[0, 0, :, 0]
    assert charged.tolist() == [0 if t % 3 == 0 else 1 for t in range(15)]
    assert np.all(res.trace.inputs[0, 0, 2:, 0, CHARGING] == 1.0)  # held all the time


@pytest.mark.parametrize("delay", [0, 5])
def test_first_charge_after_the_delay_and_charge_before_drain(make_sim, delay) -> None:
    """Stopped on the centre: selected in step s0 = 0, first charged in step s0 + delay + 1.
    Until then it drains 0.5 a step; then each step the charge (capped at 1000) comes before
    the drain, so a full owner reads 1000 - 0.5 = 999.5 after every step. The charging input
    reads +1 from the first sensor update after the selection (step 2), delay included."""
    res = run(make_sim, params(charge_delay=delay), always_stop(N_IN), [(0, 0, 0.3)], 40)
    charged = res.trace.charging[0, 0, :, 0]
    assert charged.tolist() == [0] * (delay + 1) + [1] * (40 - delay - 1)
    energy = res.trace.energy[0, 0, :, 0]
    waiting = [1000.0 - 0.5 * t for t in range(delay + 2)]
    assert energy[: delay + 2].tolist() == waiting
    assert np.all(energy[delay + 2 :] == 999.5)
    assert res.trace.inputs[0, 0, :, 0, CHARGING].tolist() == [-1.0, -1.0] + [1.0] * 38


@pytest.mark.parametrize("order", [(0, 1), (1, 0)])
def test_the_nearest_robot_wins_whatever_its_index(make_sim, order) -> None:
    """Two stopped robots within a 0.1 m charging distance, 3 cm and 5 cm from the centre: the
    nearer one is selected and keeps the station; the other starves (dies in step 2000)."""
    spots = [(0.05, 0.0, 0.0), (-0.03, 0.0, 0.0)]
    first = [spots[order[0]], spots[order[1]]]
    res = run(make_sim, params(charge_distance=0.1), always_stop(N_IN), first, 2500)
    near = order.index(1)
    assert res.death_step[0, 0, near] == -1
    assert res.death_step[0, 0, 1 - near] == 2000
    assert res.trace.charging[0, 0, 1:, near].all()
    assert not res.trace.charging[0, 0, :, 1 - near].any()


def test_a_held_robot_that_dies_in_the_delay_revives(make_sim) -> None:
    """Stopped on the centre with delay 2100: held from step 0, it dies in step 2000 with
    energy 0, stays held (it stands still) and is first charged in step 2101: 0 + 10, then the
    drain of an idle robot, 9.5: alive again. Without ``revive`` it is released and stays dead."""
    res = run(make_sim, params(charge_delay=2100), always_stop(N_IN), [(0, 0, 0)], 2200)
    energy = res.trace.energy[0, 0, :, 0]
    assert energy[2000] == 0.0
    assert energy[2101] == 0.0
    assert energy[2102] == 9.5
    assert energy[2103] == 19.0
    assert res.death_step[0, 0, 0] == -1
    assert np.isnan(res.trace.inputs[0, 0, 2000:2102, 0]).all()  # dead: no sensing
    assert np.isfinite(res.trace.inputs[0, 0, 2102, 0]).all()  # alive again
    legacy = params(charge_delay=2100, revive=False)
    res = run(make_sim, legacy, always_stop(N_IN), [(0, 0, 0)], 2200)
    assert res.death_step[0, 0, 0] == 2000
    assert res.trace.charging.sum() == 0


def test_a_dead_robot_in_the_zone_is_selected_and_revives(make_sim) -> None:
    """E_max = 4, a 0.2 m charging distance, no drift release (tolerance 1 m). Robot 0 (on the
    centre, heading +y) is selected in step 0, charged from step 1 and, reading +1 from step 2,
    drives off at 12 mm a step, still held and charged; robot 1 stands 9 cm away, never
    selected, and dies in step 8 (4 - 0.5 t). Robot 0 leaves the zone in step 18 (20.4 cm):
    released, and robot 1, dead, the nearest robot in range, is selected; in step 19 it is
    charged to 4 and, after an idle drain, lives again with 3.5. Robot 0, reading -1 from step
    20, stops."""
    p = params(energy_max=4.0, charge_distance=0.2, charge_tolerance=1.0)
    res = run(make_sim, p, drive_while_charging(), [(0, 0, math.pi / 2), (0.09, 0, 0)], 21)
    charged = res.trace.charging[0, 0]
    assert charged[:, 0].tolist() == [0] + [1] * 17 + [0] * 3
    assert charged[:, 1].tolist() == [0] * 19 + [1, 1]
    energy = res.trace.energy[0, 0, :, 1]
    assert energy[8:19].tolist() == [0.0] * 11
    assert energy[20] == 3.5
    assert res.death_step[0, 0].tolist() == [-1, -1, 8, 8, 8]
    # step 20: it reads +1 and drives off, still held (no drift release) and charged
    assert res.final_energy[0, 0, 1] == pytest.approx(3.0, abs=1e-9)
    assert res.final_energy[0, 0, 0] == pytest.approx(0.5, abs=1e-9)


def test_station_ring_from_one_centimetre(make_sim) -> None:
    """The station ring's rays start 0.01 m from the robot's centre. 2 cm from the station's
    centre every ray starts inside its 4 cm disc: all 8 sectors read -1. At 10 cm, turned so
    the +5.625 deg ray points at the station, that sector reads 2 (0.1 - 0.01 - 0.04) / 1 - 1.
    Within 3 cm of the centre every sector reads -1."""
    sim = make_sim("sharing")
    toward = math.pi - math.radians(5.625)
    poses = poses_with([(0.02, 0.0, 0.0)])
    inputs = sim.run([compile_genome(always_stop(N_IN))], poses, steps=1, trace=True)
    assert np.all(inputs.trace.inputs[0, 0, 0, 0, STATION : STATION + 8] == -1.0)
    poses = poses_with([(0.10, 0.0, toward)])
    res = sim.run([compile_genome(always_stop(N_IN))], poses, steps=1, trace=True)
    ring = res.trace.inputs[0, 0, 0, 0, STATION : STATION + 8].astype(np.float64)
    r_station = sim.params.station_radius
    assert ring[0] == pytest.approx(2 * (0.09 - r_station) - 1, abs=2e-6)
    for offset in (0.005, 0.01, 0.02, 0.029):  # every ray starts inside the station's disc
        res = sim.run(
            [compile_genome(always_stop(N_IN))], poses_with([(offset, 0, 1.0)]), steps=1, trace=True
        )
        assert np.all(res.trace.inputs[0, 0, 0, 0, STATION : STATION + 8] == -1.0)
    # 5 cm out, facing away: the front rays start 6 cm from the centre and miss, the back ones
    # start just outside the disc and hit it at once
    res = sim.run(
        [compile_genome(always_stop(N_IN))], poses_with([(0.05, 0, 0.0)]), steps=1, trace=True
    )
    ring = res.trace.inputs[0, 0, 0, 0, STATION : STATION + 8]
    assert ring[0] == 1.0
    assert ring[4] == pytest.approx(-1.0, abs=1e-3)


def test_legacy_rules_reproduce_the_old_station(make_sim) -> None:
    """swarmtai 0.1's rules (``LEGACY_STATION``): a still robot on the station is charged in
    the step it is selected, and charge and drain combine before the cap, so it stays at 1000;
    a robot crossing at full speed is never selected and its charging input never lights."""
    legacy = params(**LEGACY_STATION)
    res = run(make_sim, legacy, always_stop(N_IN), [(0, 0, 0.3)], 50)
    assert res.trace.charging[0, 0, :, 0].all()
    assert np.all(res.trace.energy[0, 0, :, 0] == 1000.0)
    res = run(
        make_sim,
        dataclasses.replace(legacy, charge_distance=0.02),
        full_speed(N_IN),
        [(-0.105, 0, 0)],
        14,
    )
    assert np.all(res.trace.inputs[0, 0, :, 0, CHARGING] == -1.0)
    assert res.trace.inputs[0, 0, 0, 0, ENERGY] == 1.0
