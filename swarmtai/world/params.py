"""Physical parameters of the robots, sensors, arena and energy model (docs/model.md).

These are *tunable numbers*: the kernel reads them at run time, so changing one never
recompiles. The structure (robots per arena, number of inputs) lives in the task.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

COLLISIONS = ("stop", "slide")
"""The collision rules; the index is the kernel's code."""
CHARGE_SELECTS = ("nearest", "still")
"""The station's selection rules; the index is the kernel's code."""
CHARGING_INPUTS = ("selected", "charged")
"""What the charging input reports; the index is the kernel's code."""
ENERGY_ORDERS = ("charge-first", "together")
"""How a step's charge and drain combine; the index is the kernel's code."""


def param(
    default: Any,
    bound: str = "",
    *,
    top: float | None = None,
    kernel: bool = False,
    choices: tuple[str, ...] = (),
) -> Any:
    """A SimParams field and what is declared of it, once: ``bound`` ("positive",
    "non-negative" or none), an upper bound ``top`` (every integer; floats, only where one matters),
    ``kernel`` (the kernel reads it from its float64 parameter vector, KERNEL_PARAMS) and the
    allowed strings ``choices`` (their index is the kernel's code)."""
    meta = {"bound": bound, "top": top, "kernel": kernel, "choices": choices}
    return dataclasses.field(default=default, metadata=meta)


@dataclass(frozen=True)
class SimParams:
    """Robot, sensor, arena and energy parameters; defaults are the paper's (docs/model.md)."""

    arena_half: float = param(1.5, "positive", top=1000.0, kernel=True)
    """Inner wall faces at +-arena_half metres (3 m x 3 m arena, §3.1). At most 1000: the
    kernel's float32 positions keep 0.1 mm there, beyond it a slow robot's step is lost."""
    robot_radius: float = param(0.04, "positive", kernel=True)
    """8 cm diameter robots (§3.1)."""
    wheel_base: float = param(0.053, "positive", kernel=True)
    """Distance between the wheels (original code)."""
    max_speed: float = param(0.12, "positive", kernel=True)
    """Maximum wheel speed in m/s (§3.1)."""
    dt: float = param(0.1, "positive", kernel=True)
    """Control step in seconds."""
    steps: int = param(2500, "positive", top=1_000_000)
    """Steps per trial: 250 s (§3.1)."""
    sample_every: int = param(50, "positive", top=1_000_000)
    """Aggregation behaviours are sampled every 5 s = 50 steps (§3.2)."""
    obstacle_range: float = param(0.10, "positive", kernel=True)
    obstacle_rays: int = param(1, "positive", top=64)
    robot_range: float = param(0.25, "positive", kernel=True)
    robot_rays: int = param(3, "positive", top=64)
    count_range: float = param(0.25, "positive", kernel=True)
    station_range: float = param(1.0, "positive", kernel=True)
    station_rays: int = param(4, "positive", top=64)
    station_radius: float = param(0.04, "positive", kernel=True)
    """Charging station: a disc of a robot's size at the origin, as the station sensors see it
    (§4.1; the original's station is an agent with the robots' 0.04 m bounding sphere)."""
    charge_distance: float = param(0.015, "non-negative", kernel=True)
    """The station selects and keeps only a robot whose centre is within this distance of its
    own. The original code takes it as an argument whose value is not published; the default is
    calibrated at both ends of the paper's results, the survival rate of random genomes and the
    climb of evolution (docs/model.md, "Calibrating the station")."""
    sensor_period: int = param(2, "positive", top=1_000_000)
    """Sensors update every this many steps and hold their readings in between; the network,
    actuators and energy run every step. The original's sensors run at 5 Hz, every other 0.1 s
    step (``AggregationEpuck``/``RechargeableEpuck``: ``super(5)``); 1 senses every step."""
    energy_max: float = param(1000.0, "positive", kernel=True)
    drain_idle: float = param(5.0, "non-negative", kernel=True)
    """Energy units per second with the motors off (§4.1)."""
    drain_motor: float = param(5.0, "non-negative", kernel=True)
    """Extra units per second with both wheels at full speed (§4.1)."""
    charge_rate: float = param(100.0, "non-negative", kernel=True)
    """Units per second while charging (§4.1)."""
    charge_tolerance: float = param(0.0025, "non-negative", kernel=True)
    """The station keeps its robot while the robot stays within 2.5 mm of where it was selected
    (cumulative drift; the original's ``StaticPointOfCharge`` moveThreshold). With
    ``charge_select = "still"`` a robot must also have moved less than this in the step to be
    selected."""
    charge_select: str = param("nearest", choices=CHARGE_SELECTS)
    """Which robot a free station selects. ``nearest``: the closest robot within the charging
    distance, moving or not (ties to the lower index), possibly the one released in the same
    step (the original's ``StaticPointOfCharge``); ``still``: the lowest-index living robot
    within the distance that moved less than ``charge_tolerance`` in the step, never the one just
    released (swarmtai 0.1)."""
    charge_delay: int = param(5, top=1_000_000)
    """Steps a selected robot waits before its first charge: selected in step s0, it is first
    charged in step s0 + delay + 1 (the original's ``permanence > delay``). -1 charges in the step
    of selection (swarmtai 0.1). The original's value is not published; the default is calibrated
    (docs/model.md, "Calibrating the station")."""
    charging_input: str = param("selected", choices=CHARGING_INPUTS)
    """What the charging input reports. ``selected``: +1 from the robot's selection on, delay
    included, until it is released (the original's ``isCharging``); ``charged``: +1 only if the
    station charged the robot in the last station step."""
    energy_order: str = param("charge-first", choices=ENERGY_ORDERS)
    """``charge-first``: the charge, capped at E_max, then the drain (the original: the station
    acts before the robots); ``together``: ``min(E_max, E - drain + charge)`` (swarmtai 0.1)."""
    revive: bool = param(True)
    """A dead robot can be selected (and keeps the station: it stands still) and comes back to
    life once a charge lifts its energy above 0 (the original's ``RechargeableEpuck``). False:
    dead robots are never selected and a dead owner is released (swarmtai 0.1)."""
    station_ray_start: float = param(0.01, "non-negative", kernel=True)
    """Station rays start this far from the robot's centre (the original's
    ``IRBeltSensorBounds(0.01, ...)``), so within about 5 cm of the station's centre some rays
    start inside it; 0.04 starts them on the perimeter like the other rings (swarmtai 0.1)."""
    collision: str = param("slide", choices=COLLISIONS)
    """``stop``: a move that would overlap a wall or another robot (where it stands or where it
    moves to) is not made, for all robots at once; ``slide``: the original's Simbad response
    made deterministic, robots in index order: a blocked move slides along the wall (x
    ``wall_slide``) or around the robot (x ``robot_slide``), and is dropped only if the slide
    still overlaps (docs/model.md, "Collisions")."""
    wall_slide: float = param(0.3, "non-negative", kernel=True)
    """Slide factor against a wall: the mean of Simbad's 0.2 (0.5 + 2u), u ~ U(0, 1)."""
    robot_slide: float = param(0.75, "non-negative", kernel=True)
    """Slide factor against a robot: the mean of Simbad's 0.5 (0.5 + 2u)."""
    cluster_distance: float = param(0.25, "positive")
    """Two robots closer than this are in the same cluster (b_cl, Eq. 4)."""
    wall_margin: float = param(0.1, "non-negative")
    """Random start positions keep centres this far from the walls (§3.1)."""
    min_separation: float = param(0.5, "non-negative")
    """Random start positions keep robots (and the station) this far apart (§3.1)."""

    def __post_init__(self) -> None:
        """Every value within what its field declares (:func:`param`), then the rules that
        tie two fields together."""
        from swarmtai.errors import SwarmtaiError

        for field in dataclasses.fields(self):
            name, value, meta = field.name, getattr(self, field.name), field.metadata
            if isinstance(value, float) and not math.isfinite(value):
                raise SwarmtaiError(f"sim.{name} must be finite, got {value!r}")
            if meta["top"] is not None and value > meta["top"]:
                raise SwarmtaiError(f"sim.{name} must be at most {meta['top']}, got {value}")
            if meta["bound"] == "positive" and not value > 0:
                raise SwarmtaiError(f"sim.{name} must be positive, got {value!r}")
            if meta["bound"] == "non-negative" and not value >= 0:
                raise SwarmtaiError(f"sim.{name} must be >= 0, got {value!r}")
            if meta["choices"] and value not in meta["choices"]:
                raise SwarmtaiError(
                    f"sim.{name} must be one of {', '.join(meta['choices'])}, got {value!r}"
                )
        top = next(f.metadata["top"] for f in dataclasses.fields(self) if f.name == "charge_delay")
        if self.charge_delay < -1:
            raise SwarmtaiError(f"sim.charge_delay must be in -1..{top}, got {self.charge_delay}")
        if not self.robot_radius <= self.wall_margin < self.arena_half:
            raise SwarmtaiError(
                "sim.wall_margin must lie between the robot radius and the arena's half width"
            )

    @property
    def d_max(self) -> float:
        """Half the arena diagonal, the normaliser of every distance (§3.2, Eq. 2)."""
        return math.hypot(self.arena_half, self.arena_half)


KERNEL_PARAMS = tuple(f.name for f in dataclasses.fields(SimParams) if f.metadata["kernel"])
"""The run-time parameters the kernel reads, in the order of its float64 parameter vector (the
fields declared ``kernel=True``, in field order; the kernel finds each by name)."""
CHOICES = {
    f.name: f.metadata["choices"] for f in dataclasses.fields(SimParams) if f.metadata["choices"]
}
"""The string parameters and their values."""
LIMITS = {f.name: f.metadata["top"] for f in dataclasses.fields(SimParams) if f.metadata["top"]}
"""Upper bounds of the integer parameters (the floats are bounded by being finite)."""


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
