"""Physical parameters of the robots, sensors, arena and energy model (docs/model.md).

These are *tunable numbers*: the kernel reads them at run time, so changing one never
recompiles. The structure (robots per arena, number of inputs) lives in the task.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

LIMITS = {
    "steps": 1_000_000,
    "sample_every": 1_000_000,
    "obstacle_rays": 64,
    "robot_rays": 64,
    "station_rays": 64,
    "sensor_period": 1_000_000,
    "charge_delay": 1_000_000,
}
"""Upper bounds of the integer parameters (the floats are bounded by being finite)."""


@dataclass(frozen=True)
class SimParams:
    """Robot, sensor, arena and energy parameters; defaults are the paper's (docs/model.md)."""

    arena_half: float = 1.5
    """Inner wall faces at +-arena_half metres (3 m x 3 m arena, §3.1)."""
    robot_radius: float = 0.04
    """8 cm diameter robots (§3.1)."""
    wheel_base: float = 0.053
    """Distance between the wheels (original code)."""
    max_speed: float = 0.12
    """Maximum wheel speed in m/s (§3.1)."""
    dt: float = 0.1
    """Control step in seconds."""
    steps: int = 2500
    """Steps per trial: 250 s (§3.1)."""
    sample_every: int = 50
    """Aggregation behaviours are sampled every 5 s = 50 steps (§3.2)."""
    obstacle_range: float = 0.10
    obstacle_rays: int = 1
    robot_range: float = 0.25
    robot_rays: int = 3
    count_range: float = 0.25
    station_range: float = 1.0
    station_rays: int = 4
    station_radius: float = 0.04
    """Charging station: a disc of a robot's size at the origin, as the station sensors see it
    (§4.1; the original's station is an agent with the robots' 0.04 m bounding sphere)."""
    charge_distance: float = 0.015
    """The station selects and keeps only a robot whose centre is within this distance of its
    own. The original code takes it as an argument whose value is not published; the default is
    calibrated at both ends of the paper's results, the survival rate of random genomes and the
    climb of evolution (docs/model.md, "Calibrating the station")."""
    sensor_period: int = 2
    """Sensors update every this many steps and hold their readings in between; the network,
    actuators and energy run every step. The original's sensors run at 5 Hz, every other 0.1 s
    step (``AggregationEpuck``/``RechargeableEpuck``: ``super(5)``); 1 senses every step."""
    energy_max: float = 1000.0
    drain_idle: float = 5.0
    """Energy units per second with the motors off (§4.1)."""
    drain_motor: float = 5.0
    """Extra units per second with both wheels at full speed (§4.1)."""
    charge_rate: float = 100.0
    """Units per second while charging (§4.1)."""
    charge_tolerance: float = 0.0025
    """The station keeps its robot while the robot stays within 2.5 mm of where it was selected
    (cumulative drift; the original's ``StaticPointOfCharge`` moveThreshold). With
    ``charge_select = "still"`` a robot must also have moved less than this in the step to be
    selected."""
    charge_select: str = "nearest"
    """Which robot a free station selects. ``nearest``: the closest robot within the charging
    distance, moving or not (ties to the lower index), possibly the one released in the same
    step (the original's ``StaticPointOfCharge``); ``still``: the lowest-index living robot
    within the distance that moved less than ``charge_tolerance`` in the step, never the one just
    released (swarmtai 0.1)."""
    charge_delay: int = 5
    """Steps a selected robot waits before its first charge: selected in step s0, it is first
    charged in step s0 + delay + 1 (the original's ``permanence > delay``). -1 charges in the step
    of selection (swarmtai 0.1). The original's value is not published; the default is calibrated
    (docs/model.md, "Calibrating the station")."""
    charging_input: str = "selected"
    """What the charging input reports. ``selected``: +1 from the robot's selection on, delay
    included, until it is released (the original's ``isCharging``); ``charged``: +1 only if the
    station charged the robot in the last station step."""
    energy_order: str = "charge-first"
    """``charge-first``: the charge, capped at E_max, then the drain (the original: the station
    acts before the robots); ``together``: ``min(E_max, E - drain + charge)`` (swarmtai 0.1)."""
    revive: bool = True
    """A dead robot can be selected (and keeps the station: it stands still) and comes back to
    life once a charge lifts its energy above 0 (the original's ``RechargeableEpuck``). False:
    dead robots are never selected and a dead owner is released (swarmtai 0.1)."""
    station_ray_start: float = 0.01
    """Station rays start this far from the robot's centre (the original's
    ``IRBeltSensorBounds(0.01, ...)``), so within about 5 cm of the station's centre some rays
    start inside it; 0.04 starts them on the perimeter like the other rings (swarmtai 0.1)."""
    collision: str = "slide"
    """``stop``: a move that would overlap a wall or another robot (where it stands or where it
    moves to) is not made, for all robots at once; ``slide``: the original's Simbad response
    made deterministic, robots in index order: a blocked move slides along the wall (x
    ``wall_slide``) or around the robot (x ``robot_slide``), and is dropped only if the slide
    still overlaps (docs/model.md, "Collisions")."""
    wall_slide: float = 0.3
    """Slide factor against a wall: the mean of Simbad's 0.2 (0.5 + 2u), u ~ U(0, 1)."""
    robot_slide: float = 0.75
    """Slide factor against a robot: the mean of Simbad's 0.5 (0.5 + 2u)."""
    cluster_distance: float = 0.25
    """Two robots closer than this are in the same cluster (b_cl, Eq. 4)."""
    wall_margin: float = 0.1
    """Random start positions keep centres this far from the walls (§3.1)."""
    min_separation: float = 0.5
    """Random start positions keep robots (and the station) this far apart (§3.1)."""

    def __post_init__(self) -> None:
        from swarmtai.errors import SwarmtaiError

        positive = [
            "arena_half",
            "robot_radius",
            "wheel_base",
            "max_speed",
            "dt",
            "steps",
            "sample_every",
            "obstacle_range",
            "obstacle_rays",
            "robot_range",
            "robot_rays",
            "count_range",
            "station_range",
            "station_rays",
            "station_radius",
            "sensor_period",
            "energy_max",
            "cluster_distance",
        ]
        non_negative = [
            "drain_idle",
            "drain_motor",
            "charge_rate",
            "charge_tolerance",
            "charge_distance",
            "wall_slide",
            "robot_slide",
            "wall_margin",
            "min_separation",
            "station_ray_start",
        ]
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if isinstance(value, float) and not math.isfinite(value):
                raise SwarmtaiError(f"sim.{field.name} must be finite, got {value!r}")
        for name, top in LIMITS.items():
            if getattr(self, name) > top:
                raise SwarmtaiError(f"sim.{name} must be at most {top}, got {getattr(self, name)}")
        for name in positive:
            if not getattr(self, name) > 0:
                raise SwarmtaiError(f"sim.{name} must be positive, got {getattr(self, name)!r}")
        for name in non_negative:
            if not getattr(self, name) >= 0:
                raise SwarmtaiError(f"sim.{name} must be >= 0, got {getattr(self, name)!r}")
        for name, choices in CHOICES.items():
            if getattr(self, name) not in choices:
                raise SwarmtaiError(
                    f"sim.{name} must be one of {', '.join(choices)}, got {getattr(self, name)!r}"
                )
        if not -1 <= self.charge_delay <= LIMITS["charge_delay"]:
            raise SwarmtaiError(
                f"sim.charge_delay must be in -1..{LIMITS['charge_delay']}, got {self.charge_delay}"
            )
        if not self.robot_radius <= self.wall_margin < self.arena_half:
            raise SwarmtaiError(
                "sim.wall_margin must lie between the robot radius and the arena's half width"
            )

    @property
    def d_max(self) -> float:
        """Half the arena diagonal, the normaliser of every distance (§3.2, Eq. 2)."""
        return math.hypot(self.arena_half, self.arena_half)


KERNEL_PARAMS = (
    "arena_half",
    "robot_radius",
    "wheel_base",
    "max_speed",
    "dt",
    "obstacle_range",
    "robot_range",
    "count_range",
    "station_range",
    "station_radius",
    "energy_max",
    "drain_idle",
    "drain_motor",
    "charge_rate",
    "charge_tolerance",
    "charge_distance",
    "wall_slide",
    "robot_slide",
    "station_ray_start",
)
"""The run-time parameters the kernel reads, in the order of its float64 parameter vector."""
COLLISIONS = ("stop", "slide")
"""The collision rules; the index is the kernel's code."""
CHARGE_SELECTS = ("nearest", "still")
"""The station's selection rules; the index is the kernel's code."""
CHARGING_INPUTS = ("selected", "charged")
"""What the charging input reports; the index is the kernel's code."""
ENERGY_ORDERS = ("charge-first", "together")
"""How a step's charge and drain combine; the index is the kernel's code."""
CHOICES = {
    "collision": COLLISIONS,
    "charge_select": CHARGE_SELECTS,
    "charging_input": CHARGING_INPUTS,
    "energy_order": ENERGY_ORDERS,
}
"""The string parameters and their values."""


def choice_codes(params: SimParams) -> dict[str, int]:
    """The kernel's integer code of every string parameter (its index in CHOICES)."""
    return {name: values.index(getattr(params, name)) for name, values in CHOICES.items()}


LEGACY_STATION = {
    "charge_select": "still",
    "charge_delay": -1,
    "charging_input": "charged",
    "energy_order": "together",
    "revive": False,
    "station_ray_start": 0.04,
    "collision": "stop",
    "charge_distance": 0.005,
}
"""swarmtai 0.1's station, sensor and collision rules, as ``sim`` keys (docs/model.md)."""
