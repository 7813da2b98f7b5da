"""A world's state as the step's functions see it: one column per quantity, indexed by robot.

The step's functions (:mod:`swarmtai.kernels.world` and the modules it composes) read and
write a world's state through a :data:`State`: ``S.x[r]`` is robot ``r``'s x, ``S.energy[r]``
its energy, ``S.world[W_OWNER]`` the station's owner, ``S.stats[k]`` statistic ``k``. The same
functions run on two stores:

- :func:`array_state`: columns of the kernel's arrays (``pose[w, r, 0]`` is ``S.x[r]``), as
  the robot-parallel layout needs, where every phase is its own launch, and as large swarms
  need;
- :func:`local_state`: thread-local vectors of :data:`LOCAL_ROBOTS` slots that one thread keeps
  for its world through the whole time loop of the world-parallel layout, loaded from the
  arrays at the start of a launch and stored back at its end (:func:`copy_state`). Nothing
  else can write them, so the compiler keeps them near and need not re-read them after every
  store to an array (docs/performance.md).

Both hold the same float32, float64 and int32 values, so the results are bit-identical.
"""

from collections import namedtuple

import taichi as ti
from taichi.lang.impl import subscript

from swarmtai.world.result import STAT_NAMES

f32, f64, i32 = ti.f32, ti.f64, ti.i32

ROBOT_COLUMNS = (
    "x",
    "y",
    "th",
    "energy",
    "death",
    "vl",
    "vr",
    "qx",
    "qy",
    "qth",
    "oldx",
    "oldy",
    "ok",
    "cos",
    "sin",
)
"""Per-robot quantities: the pose (x, y, th), the energy (float64), the step of death (-1:
alive), then the step's scratch: wheel speeds, proposed pose, start position, and whether the
proposed move is accepted (1.0) or not (0.0), and the cos and sin of the heading."""
State = namedtuple("State", (*ROBOT_COLUMNS, "world", "stats"))  # type: ignore[misc]
"""A world's state: the robot columns, the world slots (station: selected robot, anchor x and y,
permanence, robot charged in the last station step) and
the float64 statistics (swarmtai.world.result.STAT_NAMES)."""

SCRATCH = ROBOT_COLUMNS[5:]
"""The scratch columns, in the order of their slots in the ``scratch`` array."""
N_SCRATCH = len(SCRATCH)
ALIVE = -1
"""The death step of a living robot; a robot that died holds the step after which it did."""
W_OWNER, W_ANCHOR_X, W_ANCHOR_Y, W_PERMANENCE, W_CHARGED = range(5)
"""Slots of the per-world state: the robot the station holds (-1.0: free), where it was
selected, the steps it has been held (the original's ``permanence``, counted to the delay) and
the robot the last station step charged (-1.0: none)."""
N_WORLD = 5
N_STATS = len(STAT_NAMES)

LOCAL_ROBOTS = 8
"""Robots a thread-local state holds: the paper's swarms (5 and 7 robots) fit; larger swarms
keep their state in the arrays."""


def element(array, *indices):
    """``array[indices]`` of a kernel's array argument, in Python code that runs while the kernel
    compiles (a helper such as :func:`~swarmtai.kernels.constants.kernel_constants` or a
    :class:`_Column`, outside the kernel's own body, where Taichi rewrites subscripts itself).

    Taichi's private ``subscript`` and ``expr_init`` (:func:`variable`) are the only way to
    build these expressions from plain Python; the whole thread-local state rests on them. If a
    Taichi upgrade moves them, every kernel fails to compile (every simulator test fails), not
    silently."""
    return subscript(None, array, *indices)


class _Column:
    """Robot ``r``'s entry of world ``w`` in an array: ``array[w, r]``, or ``array[w, r, k]``
    for a column ``k`` of a three-dimensional array; ``column[r]`` reads and assigns it."""

    def __init__(self, array, w, k=None):
        self.array, self.w, self.k = array, w, k

    def __getitem__(self, r):
        if self.k is None:
            return element(self.array, self.w, r)
        return element(self.array, self.w, r, self.k)


def array_state(A, w):
    """World ``w``'s state as columns of the kernel's arrays (``A``: launch.Arrays)."""
    pose = {name: _Column(A.pose, w, k) for k, name in enumerate(("x", "y", "th"))}
    scratch = {name: _Column(A.scratch, w, k) for k, name in enumerate(SCRATCH)}
    return State(
        **pose,
        energy=_Column(A.robot_energy, w),
        death=_Column(A.death, w),
        **scratch,
        world=_Column(A.world, w),
        stats=_Column(A.stats, w),
    )


def variable(value):
    """``value`` (a Taichi expression, built in Python at compile time) as a variable of the
    kernel being compiled, where it is built: computed once there, not again at every use."""
    from taichi.lang.impl import expr_init

    return expr_init(value)


def local_state():
    """A fresh thread-local state of LOCAL_ROBOTS robots (call it where a kernel's world loop
    begins: the vectors are that thread's variables)."""

    def vector(n, dtype):
        return variable(ti.Vector.zero(dtype, n))

    columns = {name: vector(LOCAL_ROBOTS, f32) for name in ROBOT_COLUMNS}
    columns["energy"] = vector(LOCAL_ROBOTS, f64)
    columns["death"] = vector(LOCAL_ROBOTS, i32)
    return State(**columns, world=vector(N_WORLD, f64), stats=vector(N_STATS, f64))


def world_state(A, w, local):
    """World ``w``'s state: a fresh :func:`local_state` with ``local``, else its
    :func:`array_state` (called at compile time: ``local`` is a Python bool)."""
    return local_state() if local else array_state(A, w)


@ti.func
def lanes(column: ti.template()):
    """A thread-local state's column as one vector of LOCAL_ROBOTS lanes."""
    return ti.Vector([column[r] for r in ti.static(range(LOCAL_ROBOTS))], dt=f32)


@ti.func
def copy_state(dst: ti.template(), src: ti.template(), n_robots: i32):
    """Copy a world's whole state (its ``n_robots`` robots, world slots and statistics)."""
    for c in ti.static(range(len(ROBOT_COLUMNS))):
        for r in range(n_robots):
            dst[c][r] = src[c][r]
    for k in ti.static(range(N_WORLD)):
        dst.world[k] = src.world[k]
    for k in ti.static(range(N_STATS)):
        dst.stats[k] = src.stats[k]
