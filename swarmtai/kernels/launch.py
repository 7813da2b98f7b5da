"""The step kernel's launch: :func:`run_step`, its arguments, and the two layouts it runs.

- ``WORLD`` (CPU): one launch runs steps ``t0..t1`` with the outermost loop parallel over worlds
  (world ``w`` is genome ``w // n_trials``, trial ``w % n_trials``) and the robots and steps serial
  inside (:func:`~swarmtai.kernels.world.run_world`; docs/performance.md: what the CPU backend
  runs fastest). ``WORLD_ARRAYS`` is the same loop with the state in the arrays, for swarms
  larger than LOCAL_ROBOTS.
- ``START``, then per step ``THINK`` (parallel over world x robot), ``COLLIDE`` (world x robot)
  and ``SETTLE`` (per world) (GPU): a GPU needs far more threads than there are worlds.

Every function reads and writes its world's state through a ``State`` ``S`` (``S.x[r]``,
``S.energy[r]``, ...; :mod:`~swarmtai.kernels.state`), whichever store holds it. Each slot has
one writer in both layouts, so no atomics are used and the results are bit-identical for any
thread count and either layout. All arrays are NumPy arrays or Taichi ndarrays passed as
``ti.types.ndarray``: a kernel is specialised on dtype and ndim only, so new batch and network
sizes never recompile.
"""

import taichi as ti

from swarmtai.kernels.collide import collide, slide
from swarmtai.kernels.constants import SCALARS, STOP, kernel_constants
from swarmtai.kernels.network import LaneVector
from swarmtai.kernels.state import LOCAL_ROBOTS, array_state
from swarmtai.kernels.world import control, finish_step, run_world, start

f64, f32, i32, i64, i8 = ti.f64, ti.f32, ti.i32, ti.i64, ti.i8
ND = ti.types.ndarray

WORLD, WORLD_ARRAYS, START, THINK, COLLIDE, SETTLE = range(6)
"""The phases (layouts) of :func:`run_step`."""

WORLD_SPREAD = 64
"""Loop items per world in the WORLD layouts. Taichi's CPU backend hands a parallel loop to its
threads in tasks of at least 512 items (``ti.loop_config(block_dim=...)`` does not change it),
so a loop over a few hundred worlds ran on one thread and one over 2000 worlds in four tasks of
very unequal cost; with 64 items per world (one does the work) a task holds 8-16 worlds. Set it
to 1 and the results stay the same (every test passes) but a post-evaluation's 100 worlds run on
one core (docs/performance.md, "Small batches")."""

CONTROL = (
    "energy",
    "trace",
    "phase",
    "grid",
    "swarm",
    "states",
    "t0",
    "t1",
    "n_worlds",
    "n_robots",
)
"""The kernel's first arguments: the compile-time variant (energy model, trace, phase, grid,
``swarm``: the robots whose networks the WORLD layout evaluates side by side, the swarm's
size, 0 in the other layouts, and ``states``: the state accumulators kept), the steps and the
batch's size."""
Arrays = ti.types.argpack(
    ints=ND(dtype=i32, ndim=1),  # SCALARS by name (swarmtai.kernels.constants)
    params=ND(dtype=f64, ndim=1),  # the packed SimParams (KERNEL_PARAMS)
    rays=ND(dtype=f32, ndim=2),
    init_pose=ND(dtype=f32, ndim=3),
    # the batch's networks (swarmtai.neat.phenotype, swarmtai.sim.held)
    eval_start=ND(dtype=i32, ndim=1),
    order=ND(dtype=i32, ndim=1),
    bias=ND(dtype=f32, ndim=1),
    steepness=ND(dtype=f32, ndim=1),
    activation=ND(dtype=i32, ndim=1),
    moving=ND(dtype=i32, ndim=1),
    conn_start=ND(dtype=i32, ndim=1),
    conn_split=ND(dtype=i32, ndim=1),
    conn_code=ND(dtype=i32, ndim=1),
    conn_weight=ND(dtype=f32, ndim=1),
    # the worlds' state
    pose=ND(dtype=f32, ndim=3),
    robot_energy=ND(dtype=f64, ndim=2),
    death=ND(dtype=i32, ndim=2),
    values=ND(dtype=LaneVector, ndim=1),
    partial=ND(dtype=LaneVector, ndim=1),
    scratch=ND(dtype=f32, ndim=3),
    world=ND(dtype=f64, ndim=2),
    grid_start=ND(dtype=i32, ndim=2),
    grid_fill=ND(dtype=i32, ndim=2),
    grid_items=ND(dtype=i32, ndim=2),
    grid_cell=ND(dtype=i32, ndim=2),
    # what is recorded: samples, statistics, state accumulators, the trace
    samples=ND(dtype=f32, ndim=4),
    stats=ND(dtype=f64, ndim=2),
    state_cuts=ND(dtype=f64, ndim=1),
    state_keys=ND(dtype=i64, ndim=3),
    state_windows=ND(dtype=f64, ndim=3),
    trace_pose=ND(dtype=f32, ndim=4),
    trace_energy=ND(dtype=f64, ndim=3),
    trace_inputs=ND(dtype=f32, ndim=4),
    trace_outputs=ND(dtype=f32, ndim=4),
    trace_charging=ND(dtype=i8, ndim=3),
)
"""The kernel's arrays, each declared once by name, dtype and rank: one argument pack (``A``
in every step function: ``A.values``, ``A.pose``, ...) that the front end
(swarmtai.sim.taichi_sim) builds by keyword, so no two arrays can be swapped by position.
Taichi passes the members as ordinary array arguments and puts their names in the kernel's
scope as immutable arguments: a variable of :func:`run_step` must not take one of these names
(``world``, ``order``, ...), or the kernel does not compile."""


def pack_arrays(**arrays):
    """The :data:`Arrays` pack of a launch, from its arrays by name. Taichi's pack would take a
    missing array as None and ignore an unknown one, so both are refused here."""
    missing = [name for name in Arrays.members if name not in arrays]
    unknown = [name for name in arrays if name not in Arrays.members]
    if missing or unknown:
        raise TypeError(f"the kernel's arrays: missing {missing}, unknown {unknown}")
    return Arrays(**arrays)


ARGUMENTS = (*CONTROL, "A")
"""Every argument of :func:`run_step` by name: the control arguments, then the arrays' pack.
The integer vector ``A.ints`` holds :data:`~swarmtai.kernels.constants.SCALARS` by name."""


@ti.kernel
def run_step(
    energy: ti.template(),
    trace: ti.template(),
    phase: ti.template(),
    grid: ti.template(),
    swarm: ti.template(),
    states: ti.template(),
    t0: i32,
    t1: i32,
    n_worlds: i32,
    n_robots: i32,
    A: Arrays,
):
    """Run ``phase`` for ``n_worlds`` worlds of ``n_robots`` robots (see the module docstring):
    WORLD and WORLD_ARRAYS run steps ``t0 .. t1 - 1``; START, THINK, COLLIDE and SETTLE run one
    phase of step ``t0`` in the robot-parallel layout. ``energy``: the energy model (station,
    energy, the charging inputs); ``grid``: whether the neighbour grid is used (grid_n > 1)."""
    C = ti.static(kernel_constants(A, n_robots, grid, swarm, states))
    if ti.static(phase in (WORLD, WORLD_ARRAYS)):
        for i in range(n_worlds * WORLD_SPREAD):  # world w is item w * WORLD_SPREAD
            if i % WORLD_SPREAD == 0:
                run_world(A, C, i // WORLD_SPREAD, t0, t1, phase == WORLD, energy, trace)
    if ti.static(phase == START):
        for w in range(n_worlds):
            start(A, C, ti.static(array_state(A, w)), w, trace)
    if ti.static(phase == THINK):
        for i in range(n_worlds * n_robots):
            w = i // n_robots
            control(A, C, ti.static(array_state(A, w)), w, i % n_robots, t0, energy, trace)
    if ti.static(phase == COLLIDE):
        for i in range(n_worlds * n_robots):
            w = i // n_robots
            if C.collision == STOP:
                collide(A, C, ti.static(array_state(A, w)), w, i % n_robots)
            elif i % n_robots == 0:  # the sequential rule: one thread per world
                slide(A, C, ti.static(array_state(A, w)), w)
    if ti.static(phase == SETTLE):
        for w in range(n_worlds):
            finish_step(A, C, ti.static(array_state(A, w)), w, t0, energy, trace)


__all__ = [
    "ARGUMENTS",
    "COLLIDE",
    "LOCAL_ROBOTS",
    "SCALARS",
    "SETTLE",
    "START",
    "THINK",
    "WORLD",
    "WORLD_ARRAYS",
    "pack_arrays",
    "run_step",
]
