"""The hand-made sharing controller (swarmtai.tasks.handmade, examples/sharing-handmade.json):
the committed file is what the builder makes, its sizes come from the task, and each of its rules
acts as its docstring says, checked on the network alone with constructed inputs."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from swarmtai.errors import SwarmtaiError
from swarmtai.neat.genome_json import genome_to_dict, load_genome
from swarmtai.neat.phenotype import activate, compile_genome
from swarmtai.tasks.handmade import handmade_sharing
from swarmtai.tasks.sharing import Sharing
from swarmtai.world.layout import CHARGING, ENERGY, OBSTACLE, ROBOT, STATION, InputSlot

ROOT = Path(__file__).resolve().parents[2]


def test_the_committed_example_is_what_the_builder_makes() -> None:
    committed = load_genome(ROOT / "examples/sharing-handmade.json")
    assert genome_to_dict(committed) == genome_to_dict(handmade_sharing())


def test_its_sizes_come_from_the_task() -> None:
    """26 inputs and 3 outputs: the rules' 9 hidden nodes are numbered 29-37; a world of 8
    robots has the same network; one whose station ring is not 8 sectors is refused."""
    genome = handmade_sharing()
    assert sorted(n.id for n in genome.nodes if n.kind == "hidden") == list(range(29, 38))
    assert genome_to_dict(handmade_sharing(Sharing(n_robots=8))) == genome_to_dict(genome)

    class Narrow(Sharing):
        @property
        def spec(self):
            base = super().spec
            rings = tuple(
                InputSlot("station", 4) if s.name == "station" else s for s in base.inputs
            )
            return dataclasses.replace(base, inputs=rings)

    with pytest.raises(SwarmtaiError, match="8-sector obstacle, robot and station rings"):
        handmade_sharing(Narrow())


def outputs(**changes: float) -> tuple[float, float, bool]:
    """(left wheel, right wheel, stopped) for an input vector: nothing in sight, full energy,
    not charging, changed by ``changes`` (input index -> reading)."""
    x = np.ones(26)
    x[CHARGING] = -1.0
    for index, value in changes.items():
        x[int(index)] = value
    net = compile_genome(handmade_sharing())
    values = activate(net, x)
    left, right, stop = values[26:29]
    return float(left), float(right), bool(stop > 0.5)


def test_a_full_robot_with_no_station_near_parks() -> None:
    assert outputs()[2]


def test_a_charging_robot_stops_until_full_then_leaves() -> None:
    near = {str(STATION + k): -1.0 for k in range(8)}  # on the station: every ray starts inside
    assert outputs(**near, **{str(CHARGING): 1.0, str(ENERGY): 0.2})[2]
    left, right, stopped = outputs(**near, **{str(CHARGING): 1.0, str(ENERGY): 1.0})
    assert not stopped
    assert left > 0.5  # drives on, forward
    assert right > 0.5


@pytest.mark.parametrize(("sector", "turn"), [(2, "left"), (6, "right")])
def test_a_hungry_robot_turns_towards_the_station(sector: int, turn: str) -> None:
    left, right, stopped = outputs(**{str(ENERGY): 0.0, str(STATION + sector): -0.5})
    assert not stopped
    assert (right > left) == (turn == "left")


def test_a_hungry_robot_waits_behind_the_charging_one() -> None:
    """Near the station, a robot 2 cm ahead (robot sector 0 at 2 * 0.02 / 0.25 - 1): stop; with
    the way clear it goes on."""
    near = {str(STATION): -0.8, str(ENERGY): 0.0}
    assert outputs(**near, **{str(ROBOT): 2 * 0.02 / 0.25 - 1})[2]
    assert not outputs(**near)[2]


def test_walls_turn_it_away() -> None:
    """A wall close on the front-left turns a searching robot right (left wheel faster)."""
    left, right, _ = outputs(**{str(ENERGY): 0.0, str(OBSTACLE + 1): -0.8})
    assert left > right
