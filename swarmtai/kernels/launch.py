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

from collections import namedtuple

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
Arrays = namedtuple(
    "Arrays",
    "ints params rays init_pose eval_start order bias steep act moving conn_start conn_split"
    " conn_code conn_w pose robot_energy death values partial scratch world grid_start grid_fill"
    " grid_items grid_cell samples stats state_cuts state_keys state_windows tr_pose tr_energy"
    " tr_in tr_out tr_charge",
)
"""The kernel's array arguments, in signature order, as the step's functions see them (``A``)."""
ARGUMENTS = (*CONTROL, *Arrays._fields)
"""Every argument of :func:`run_step` by name: the one table the front end
(swarmtai.sim.taichi_sim) passes its keywords from; a test checks the signature against it.
The integer vector ``ints`` holds :data:`~swarmtai.kernels.constants.SCALARS` by name."""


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
    ints: ND(dtype=i32, ndim=1),
    params: ND(dtype=f64, ndim=1),
    rays: ND(dtype=f32, ndim=2),
    init_pose: ND(dtype=f32, ndim=3),
    eval_start: ND(dtype=i32, ndim=1),
    order: ND(dtype=i32, ndim=1),
    bias: ND(dtype=f32, ndim=1),
    steep: ND(dtype=f32, ndim=1),
    act: ND(dtype=i32, ndim=1),
    moving: ND(dtype=i32, ndim=1),
    conn_start: ND(dtype=i32, ndim=1),
    conn_split: ND(dtype=i32, ndim=1),
    conn_code: ND(dtype=i32, ndim=1),
    conn_w: ND(dtype=f32, ndim=1),
    pose: ND(dtype=f32, ndim=3),
    robot_energy: ND(dtype=f64, ndim=2),
    death: ND(dtype=i32, ndim=2),
    values: ND(dtype=LaneVector, ndim=1),
    partial: ND(dtype=LaneVector, ndim=1),
    scratch: ND(dtype=f32, ndim=3),
    world: ND(dtype=f64, ndim=2),
    grid_start: ND(dtype=i32, ndim=2),
    grid_fill: ND(dtype=i32, ndim=2),
    grid_items: ND(dtype=i32, ndim=2),
    grid_cell: ND(dtype=i32, ndim=2),
    samples: ND(dtype=f32, ndim=4),
    stats: ND(dtype=f64, ndim=2),
    state_cuts: ND(dtype=f64, ndim=1),
    state_keys: ND(dtype=i64, ndim=3),
    state_windows: ND(dtype=f64, ndim=3),
    tr_pose: ND(dtype=f32, ndim=4),
    tr_energy: ND(dtype=f64, ndim=3),
    tr_in: ND(dtype=f32, ndim=4),
    tr_out: ND(dtype=f32, ndim=4),
    tr_charge: ND(dtype=i8, ndim=3),
):
    """Run ``phase`` for ``n_worlds`` worlds of ``n_robots`` robots (see the module docstring):
    WORLD and WORLD_ARRAYS run steps ``t0 .. t1 - 1``; START, THINK, COLLIDE and SETTLE run one
    phase of step ``t0`` in the robot-parallel layout. ``energy``: the energy model (station,
    energy, the charging inputs); ``grid``: whether the neighbour grid is used (grid_n > 1)."""
    A = ti.static(
        Arrays(
            ints=ints,
            params=params,
            rays=rays,
            init_pose=init_pose,
            eval_start=eval_start,
            order=order,
            bias=bias,
            steep=steep,
            act=act,
            moving=moving,
            conn_start=conn_start,
            conn_split=conn_split,
            conn_code=conn_code,
            conn_w=conn_w,
            pose=pose,
            robot_energy=robot_energy,
            death=death,
            values=values,
            partial=partial,
            scratch=scratch,
            world=world,
            grid_start=grid_start,
            grid_fill=grid_fill,
            grid_items=grid_items,
            grid_cell=grid_cell,
            samples=samples,
            stats=stats,
            state_cuts=state_cuts,
            state_keys=state_keys,
            state_windows=state_windows,
            tr_pose=tr_pose,
            tr_energy=tr_energy,
            tr_in=tr_in,
            tr_out=tr_out,
            tr_charge=tr_charge,
        )
    )
    C = ti.static(kernel_constants(params, ints, n_robots, grid, swarm, states))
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
    "run_step",
]
