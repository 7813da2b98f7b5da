"""The kernel's constants: the rule codes, and every value a launch computes once from its
parameters (:func:`kernel_constants`), as the step's functions see them (``C.half``, ...).

The float64 parameter vector's slots are :data:`swarmtai.world.params.KERNEL_PARAMS`, the integer
vector's :data:`SCALARS`; the front end (``swarmtai.sim.taichi_sim``) packs both by name.
"""

from collections import namedtuple

import taichi as ti

import swarmtai.world.layout as layout
from swarmtai.kernels.network import lanes_for
from swarmtai.kernels.rings import ring_of
from swarmtai.kernels.state import element, variable
from swarmtai.world.layout import SECTORS
from swarmtai.world.params import KERNEL_PARAMS

f32, f64 = ti.f32, ti.f64

# Rule codes, in the order of swarmtai.world.params' choices (COLLISIONS, CHARGE_SELECTS,
# CHARGING_INPUTS, ENERGY_ORDERS): the front end passes each rule's index.
STOP, SLIDE = range(2)
NEAREST, STILL = range(2)
INPUT_SELECTED, INPUT_CHARGED = range(2)
CHARGE_FIRST, TOGETHER = range(2)

STATE_KEYS, STATE_WINDOWS = 1, 2
"""The bits of the compile-time ``states``: which accumulators of swarmtai.world.states the record
step keeps (0: none, the evolution of the paper's own behaviours pays nothing for them)."""

INSIDE_MARGIN = 1.0e-4
"""Metres: a robot whose centre is nearer the station's than ``station_radius -
station_ray_start`` minus this starts every station ray inside the station, each ray's own
float32 test included (its origin is at most that far from the station's centre, up to a
rounding far below the margin), so every sector reads 0 without a ray cast (sense). Remove the
margin and a ray starting on the station's edge may round either way; make the threshold the
station's radius and tests/sim/test_sensors.py fails (rays that start outside and point away
see nothing). ``station_inside_sq`` is that distance squared (0 when it is negative)."""
FAR_SQ = 1.0e30
"""A squared distance beyond any arena's (the station's search for the nearest robot)."""
N_OUT = layout.SHARING.n_outputs
"""Network outputs: left wheel, right wheel, stop (§3.1; both worlds have the same)."""

SCALARS = (
    "n_trials",
    "n_inputs",
    "sample_every",
    "n_obstacle_rays",
    "n_robot_rays",
    "n_station_rays",
    "node_stride",
    "grid_n",
    "sensor_period",
    "collision",
    "charge_select",
    "charge_delay",
    "charging_input",
    "energy_order",
    "revive",
    "every_step",
    "state_every",
    "state_bins",
    "state_per_window",
)
"""The slots of the kernel's integer vector ``ints``, by name."""

Consts = namedtuple(  # type: ignore[misc]  # (mypy wants literal names; these are a table)
    "Consts",
    (
        *SCALARS,
        "n_robots",
        "lanes",
        "grid",
        "swarm",
        "states",
        "half",
        "rad",
        "inv_wheel_base",
        "vmax",
        "dt",
        "dt64",
        "obstacle_range",
        "robot_range",
        "station_range",
        "station_ray_start",
        "obstacle_scale",
        "robot_scale",
        "station_scale",
        "energy_scale",
        "emax",
        "drain_idle",
        "drain_motor",
        "charge_gain",
        "wheel_scale",
        "tol_sq",
        "two_r_sq",
        "limit",
        "obstacle_reach_sq",
        "robot_reach_sq",
        "station_reach",
        "station_inside_sq",
        "count_sq",
        "charge_distance_sq",
        "wall_slide",
        "robot_slide",
        "cell_size",
        "partial_stride",
        "obstacle_ring",
        "robot_ring",
        "station_ring",
    ),
)
"""A launch's constants: the integer scalars, the robots per world, the compile-time ``grid``
flag, ``swarm`` size and ``states`` (which state accumulators, :data:`STATE_KEYS` |
:data:`STATE_WINDOWS`), then the parameters and what follows from them (float32 for the physics,
float64 for the energy), and the three rings (:class:`~swarmtai.kernels.rings.Ring`)."""


def kernel_constants(A, n_robots, grid, swarm, states):
    """The :data:`Consts` of a launch, computed once in the kernel's prologue (each a variable
    of the kernel, not recomputed at every use; called at compile time with the kernel's arrays
    ``A``, of which it reads ``params`` and ``ints``). Each value is computed as the docstrings
    of the step's functions and the NumPy reference say, in the same precision, so that both
    round alike."""
    p = {name: element(A.params, k) for k, name in enumerate(KERNEL_PARAMS)}
    values = {name: variable(element(A.ints, k)) for k, name in enumerate(SCALARS)}

    def f(name):
        return variable(ti.cast(p[name], f32))

    rad, half = f("robot_radius"), f("arena_half")
    vmax = f("max_speed")
    obstacle_range, robot_range = f("obstacle_range"), f("robot_range")
    station_range, station_radius, station_ray_start = (
        f("station_range"),
        f("station_radius"),
        f("station_ray_start"),
    )
    count_range = f("count_range")
    n_obstacle, n_robot, n_station = (
        values["n_obstacle_rays"],
        values["n_robot_rays"],
        values["n_station_rays"],
    )
    lanes = variable(lanes_for(n_robots))
    derived = {
        "n_robots": n_robots,
        "lanes": lanes,  # a world's robots side by side in every slot
        "grid": grid,
        "swarm": swarm,
        "states": states,
        "half": half,
        "rad": rad,
        "inv_wheel_base": 1.0 / f("wheel_base"),
        "vmax": vmax,
        "dt": f("dt"),
        "dt64": p["dt"],
        "obstacle_range": obstacle_range,
        "robot_range": robot_range,
        "station_range": station_range,
        "station_ray_start": station_ray_start,
        # a ring's readings as products by 2 / range (layout.scaled_reading): once per launch
        "obstacle_scale": layout.reading_scale(obstacle_range),
        "robot_scale": layout.reading_scale(robot_range),
        "station_scale": layout.reading_scale(station_range),
        "energy_scale": layout.reading_scale(p["energy_max"]),  # float64, as the energy
        "emax": p["energy_max"],
        "drain_idle": p["drain_idle"],
        "drain_motor": p["drain_motor"],
        "charge_gain": p["charge_rate"] * p["dt"],
        # 1 / (2 vmax), with the float32 vmax the wheel speeds were computed with, once per
        # launch: the speed statistic is multiplied by it
        "wheel_scale": 0.5 / ti.cast(vmax, f64),
        "tol_sq": ti.cast(p["charge_tolerance"] * p["charge_tolerance"], f32),
        "two_r_sq": 4.0 * rad * rad,
        "limit": half - rad,
        "obstacle_reach_sq": (2.0 * rad + obstacle_range) * (2.0 * rad + obstacle_range),
        "robot_reach_sq": (2.0 * rad + robot_range) * (2.0 * rad + robot_range),
        "station_reach": station_ray_start + station_range + station_radius,
        "station_inside_sq": ti.max(station_radius - station_ray_start - INSIDE_MARGIN, 0.0) ** 2,
        "count_sq": count_range * count_range,
        "charge_distance_sq": ti.cast(p["charge_distance"] * p["charge_distance"], f32),
        "wall_slide": f("wall_slide"),
        "robot_slide": f("robot_slide"),
        "cell_size": 2.0 * half / ti.cast(values["grid_n"], f32),
        "partial_stride": values["node_stride"] // 2 * lanes,
        "obstacle_ring": ring_of(0, n_obstacle, rad),
        "robot_ring": ring_of(SECTORS * n_obstacle, n_robot, rad),
        "station_ring": ring_of(SECTORS * (n_obstacle + n_robot), n_station, station_radius),
    }
    for name, value in derived.items():
        if name not in (
            "grid",
            "swarm",
            "states",
            "n_robots",
            "lanes",
            "obstacle_ring",
            "robot_ring",
            "station_ring",
        ):
            derived[name] = variable(value)
    return Consts(**values, **derived)
