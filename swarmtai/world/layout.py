"""Sensor layout shared by both simulators: ray angles and the network's input slots.

Every proximity sensor is a ring of 8 sectors of 45 degrees, sector ``i`` centred on
``theta + i * 45deg`` counter-clockwise (sector 0 straight ahead). A sector casts ``n`` rays, one
through the centre of each of ``n`` equal sub-sectors (docs/model.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import numpy.typing as npt

MAX_ROBOTS = 1000
"""The most robots one arena holds: the neighbour grid and the per-world state are sized for
it; every check of a swarm size (the CLI's --robots, run.robots, the tasks) reads this one."""

SECTORS = 8
SECTOR_WIDTH = 2.0 * math.pi / SECTORS


@dataclass(frozen=True)
class InputSlot:
    """A named group of network inputs: a ring of 8 sector readings or a single value."""

    name: str
    width: int


@dataclass(frozen=True)
class WorldSpec:
    """The simulator's contract with a task: what a world holds and what its robots' networks
    read and drive. The simulators, the trace and replay's input names take the input layout
    from here; the tasks (``swarmtai.tasks``) each hold one and add the scoring.

    Every input is in [-1, 1] (docs/model.md, "Sensors"); the outputs are the left and right
    wheel and the stop output (§3.1); ``energy`` turns on the energy model and the charging
    station (§4.1). ``robots`` is the paper's swarm size, the default of placements.
    """

    name: str
    robots: int
    inputs: tuple[InputSlot, ...]
    energy: bool = False
    outputs: tuple[str, ...] = ("left", "right", "stop")

    @property
    def n_inputs(self) -> int:
        return sum(slot.width for slot in self.inputs)

    @property
    def n_outputs(self) -> int:
        return len(self.outputs)

    def offset(self, name: str) -> int:
        """The index of the first input of slot ``name``."""
        start = 0
        for slot in self.inputs:
            if slot.name == name:
                return start
            start += slot.width
        raise KeyError(f"{self.name} has no input slot {name!r}")

    def input_names(self) -> list[str]:
        """Every input's name in input order: ``obstacle_0 .. obstacle_7``, ..., ``energy``."""
        return [
            slot.name if slot.width == 1 else f"{slot.name}_{k}"
            for slot in self.inputs
            for k in range(slot.width)
        ]

    def with_robots(self, robots: int) -> WorldSpec:
        return WorldSpec(self.name, robots, self.inputs, self.energy, self.outputs)


RINGS = (InputSlot("obstacle", SECTORS), InputSlot("robot", SECTORS))
AGGREGATION = WorldSpec("aggregation", 7, (*RINGS, InputSlot("count", 1)))
"""Aggregation (§3.1): obstacle[8], robot[8], count; 7 robots, no energy (17 inputs)."""
SHARING = WorldSpec(
    "sharing",
    5,
    (*RINGS, InputSlot("station", SECTORS), InputSlot("energy", 1), InputSlot("charging", 1)),
    energy=True,
)
"""Resource sharing (§4.1): obstacle[8], robot[8], station[8], energy, charging; 5 robots
(26 inputs)."""

OBSTACLE, ROBOT = SHARING.offset("obstacle"), SHARING.offset("robot")
"""Input slots of the kernel (the same in both layouts): obstacle[8] at 0..7, robot[8] at 8..15."""
COUNT = AGGREGATION.offset("count")
"""Aggregation: the count sensor at slot 16."""
STATION, ENERGY, CHARGING = (SHARING.offset(n) for n in ("station", "energy", "charging"))
"""Sharing: station[8] at 16..23, energy at 24, charging at 25."""


class HasWorldSpec(Protocol):
    """Anything that holds a :class:`WorldSpec` (a task)."""

    @property
    def spec(self) -> WorldSpec: ...


def world_spec(world: WorldSpec | HasWorldSpec) -> WorldSpec:
    """The spec of ``world``, which the kernel must support: one of the two input layouts it
    computes (:data:`AGGREGATION`, :data:`SHARING`), with any swarm size."""
    spec = world if isinstance(world, WorldSpec) else world.spec
    known = SHARING if spec.energy else AGGREGATION
    if (spec.inputs, spec.outputs) != (known.inputs, known.outputs):
        raise ValueError(
            f"the simulators compute the inputs and outputs of aggregation or sharing, "
            f"not those of {spec.name!r}"
        )
    return spec


def ray_angles(n_rays: int) -> npt.NDArray[np.float64]:
    """(8 * n,) ray angles relative to the heading, sector-major.

    Ray ``j`` of sector ``i`` points at ``i * 45deg + (j + 1/2) * 45deg / n - 22.5deg``: with
    ``n = 1`` straight through the sector's centre, with ``n = 3`` at -15, 0 and +15 degrees.
    """
    sectors = np.arange(SECTORS)[:, None] * SECTOR_WIDTH
    offsets = (np.arange(n_rays)[None, :] + 0.5) * SECTOR_WIDTH / n_rays - SECTOR_WIDTH / 2
    return (sectors + offsets).reshape(-1)


def world_poses(poses: npt.NDArray[np.float64], n_genomes: int) -> npt.NDArray[np.float64]:
    """(G * T, R, 3) start poses of every world (world ``w`` is genome ``w // T``, trial
    ``w % T``) from trials shared by all genomes, (T, R, 3), or each genome's own, (G, T, R, 3)."""
    poses = np.asarray(poses)
    if poses.ndim == 3:
        return np.broadcast_to(poses, (n_genomes, *poses.shape)).reshape(-1, *poses.shape[1:])
    if poses.ndim == 4 and poses.shape[0] == n_genomes and poses.shape[-1] == 3:
        return poses.reshape(-1, *poses.shape[2:])
    raise ValueError(
        f"poses must be (trials, robots, 3) or ({n_genomes}, trials, robots, 3), "
        f"got shape {poses.shape}"
    )


STOP_THRESHOLD = 0.5
"""A stop output o2 above this stops both wheels (§3.1)."""
POSE = 3
"""A pose is (x, y, theta)."""


def reading_scale(full):
    """``2 / full``: the factor of :func:`scaled_reading` for a quantity whose full scale is
    ``full``."""
    return 2.0 / full


def scaled_reading(value, scale):
    """A sensor reading in [-1, 1]: ``2 value / full - 1`` (docs/model.md, "Sensors") computed
    as ``value * scale - 1`` with ``scale`` = :func:`reading_scale` (full): the kernel computes
    a ring's scale once per launch instead of a division per reading. Both simulators use this
    one definition (the kernel as a ``ti.func``), so it takes no annotations Taichi would read
    as types."""
    return value * scale - 1.0


def reading(value, full):
    """A sensor reading in [-1, 1]: a ray distance over the ring's range (1: nothing within
    range), the number of robots within the count range over N - 1, the energy over E_max
    (:func:`scaled_reading` of :func:`reading_scale`; the kernel composes the two as
    ``ti.func`` s)."""
    return scaled_reading(value, reading_scale(full))


def wheel_speed(output, vmax):
    """The wheel speed an output o in [0, 1] commands: ``(2 o - 1) vmax`` (§3.1)."""
    return (2.0 * output - 1.0) * vmax
