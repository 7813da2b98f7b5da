"""The hand-made sharing controller (scripts/handmade_sharing.py, examples/sharing-handmade.json):
the committed file is what the script builds, and each of its rules acts as its docstring says,
checked on the network alone with constructed inputs."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from swarmtai.neat.genome_json import genome_to_dict, load_genome
from swarmtai.neat.phenotype import activate, compile_genome
from swarmtai.world.layout import CHARGING, ENERGY, OBSTACLE, ROBOT, STATION

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def script():
    spec = importlib.util.spec_from_file_location("handmade", ROOT / "scripts/handmade_sharing.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_committed_example_is_what_the_script_builds(script) -> None:
    committed = load_genome(ROOT / "examples/sharing-handmade.json")
    assert genome_to_dict(committed) == genome_to_dict(script.handmade())


def outputs(script, **changes: float) -> tuple[float, float, bool]:
    """(left wheel, right wheel, stopped) for an input vector: nothing in sight, full energy,
    not charging, changed by ``changes`` (input index -> reading)."""
    x = np.ones(26)
    x[CHARGING] = -1.0
    for index, value in changes.items():
        x[int(index)] = value
    net = compile_genome(script.handmade())
    values = activate(net, x)
    left, right, stop = values[26:29]
    return float(left), float(right), bool(stop > 0.5)


def test_a_full_robot_with_no_station_near_parks(script) -> None:
    assert outputs(script)[2]


def test_a_charging_robot_stops_until_full_then_leaves(script) -> None:
    near = {str(STATION + k): -1.0 for k in range(8)}  # on the station: every ray starts inside
    assert outputs(script, **near, **{str(CHARGING): 1.0, str(ENERGY): 0.2})[2]
    left, right, stopped = outputs(script, **near, **{str(CHARGING): 1.0, str(ENERGY): 1.0})
    assert not stopped
    assert left > 0.5  # drives on, forward
    assert right > 0.5


@pytest.mark.parametrize(("sector", "turn"), [(2, "left"), (6, "right")])
def test_a_hungry_robot_turns_towards_the_station(script, sector: int, turn: str) -> None:
    left, right, stopped = outputs(script, **{str(ENERGY): 0.0, str(STATION + sector): -0.5})
    assert not stopped
    assert (right > left) == (turn == "left")


def test_a_hungry_robot_waits_behind_the_charging_one(script) -> None:
    """Near the station, a robot 2 cm ahead (robot sector 0 at 2 * 0.02 / 0.25 - 1): stop; with
    the way clear it goes on."""
    near = {str(STATION): -0.8, str(ENERGY): 0.0}
    assert outputs(script, **near, **{str(ROBOT): 2 * 0.02 / 0.25 - 1})[2]
    assert not outputs(script, **near)[2]


def test_walls_turn_it_away(script) -> None:
    """A wall close on the front-left turns a searching robot right (left wheel faster)."""
    left, right, _ = outputs(script, **{str(ENERGY): 0.0, str(OBSTACLE + 1): -0.8})
    assert left > right
