"""The fused step of the swarm simulator, in two layouts composing the same model functions.

One step of one world, as docs/model.md numbers it and :mod:`swarmtai.sim.reference` mirrors
it, each step a ``ti.func`` with its rule in its docstring:

1. sense (:func:`_sense`): ray-cast proximity rings, count / station / energy / charging inputs,
   on every ``sensor_period``-th step (the original's 5 Hz sensors); in between every input
   holds its last reading (:func:`_set_input` writes both slots);
2. network (:func:`_network`, one robot; :func:`_network_swarm`, a world's swarm at once):
   nodes in topological order, each ``act(k * (b + sum w x))`` with its steepness k, recurrent
   links read the previous step (docs/evolution.md). Node values are flat: node ``i`` has two
   slots, ``k = 2 i + parity`` (parity = step % 2), this step's and the previous step's, and a
   link's code ``2 * src + recurrent`` selects its source's slot by XOR; in each slot a world's
   robots lie side by side (:func:`_robot_values`). Between two sensor updates a network
   without recurrent links has the previous step's inputs, so its node values are copied
   (:func:`_repeat_network`), not computed again;
3. actuate (:func:`_actuate`): ``vl = (2 o0 - 1) vmax``, ``vr = (2 o1 - 1) vmax``; a stop
   output above STOP_THRESHOLD stops both wheels;
4. propose move (:func:`_propose_move`): the exact arc of the differential drive;
5. collide: the simultaneous stop rule (:func:`_collide`) or the sequential slide rule
   (:func:`_slide`, the original's Simbad response at its mean factors);
6. apply (:func:`_apply`);
7. station (:func:`_station`, sharing): claim, keep or release;
8. energy (:func:`_energy`, sharing): drain, charge, death;
9. record (:func:`_record`): float64 statistics, 5 s position samples, the optional trace.

Steps 1-4 are one robot's (:func:`_control`: :func:`_perceive`, the network, :func:`_act`) or,
in the WORLD layout, the swarm's (:func:`_control_swarm`: every robot perceives, the networks
run side by side, every robot acts); 6-9 are one world's (:func:`_finish_step`, which then
rebuilds the neighbour grid for the next step).

Two layouts drive these bodies (the compile-time ``phase`` argument of :func:`run_step`):

- ``WORLD`` (CPU): one launch runs steps ``t0..t1`` with the outermost loop parallel over worlds
  (world ``w`` is genome ``w // n_trials``, trial ``w % n_trials``) and the robots and steps serial
  inside (docs/performance.md: what the CPU backend runs fastest). The thread keeps its world's
  state (``kernels/state.py``) in its own variables from the first step to the last;
  ``WORLD_ARRAYS`` is the same loop with the state in the arrays, for swarms larger than
  LOCAL_ROBOTS.
- ``START``, then per step ``THINK`` (parallel over world x robot), ``COLLIDE`` (world x robot)
  and ``SETTLE`` (per world) (GPU): a GPU needs far more threads than there are worlds.

Every function reads and writes its world's state through a ``State`` ``S`` (``S.x[r]``,
``S.energy[r]``, ...), whichever store holds it. Each slot has one writer in both layouts, so
no atomics are used and the results are bit-identical for any thread count and either layout.
Robot-robot sensing and collisions look only at robots in neighbouring cells of a uniform grid
rebuilt every step (one cell for small swarms). All arrays are NumPy arrays or Taichi ndarrays
passed as ``ti.types.ndarray``: a kernel is specialised on dtype and ndim only, so new batch and
network sizes never recompile.
"""

from collections import namedtuple

import taichi as ti
from swarmtai.kernels.geometry import (
    PI,
    TWO_PI,
    arc_move,
    atan2_near,
    ray_disc,
    ray_walls,
    squash,
)
from swarmtai.kernels.state import (
    ALIVE,
    LOCAL_ROBOTS,
    N_STATS,
    W_ANCHOR_X,
    W_ANCHOR_Y,
    W_CHARGED,
    W_OWNER,
    W_PERMANENCE,
    array_state,
    copy_state,
    variable,
    world_state,
)

from swarmtai.sim import layout
from swarmtai.sim.layout import (
    CHARGING,
    COUNT,
    ENERGY,
    POSE,
    ROBOT,
    SECTORS,
    STATION,
    STOP_THRESHOLD,
)
from swarmtai.sim.layout import OBSTACLE as OBS
from swarmtai.sim.params import KERNEL_PARAMS
from swarmtai.sim.result import (
    ALIVE_DISTANCE,
    ALIVE_ENERGY,
    ALIVE_SPEED,
    ALIVE_STEPS,
    ENERGY_SUM,
)

f32, f64, i32 = ti.f32, ti.f64, ti.i32
ND = ti.types.ndarray

# Slots of the float64 parameter vector (its order is swarmtai.sim.params.KERNEL_PARAMS).
P_HALF = KERNEL_PARAMS.index("arena_half")
P_RADIUS = KERNEL_PARAMS.index("robot_radius")
P_WHEEL_BASE = KERNEL_PARAMS.index("wheel_base")
P_VMAX = KERNEL_PARAMS.index("max_speed")
P_DT = KERNEL_PARAMS.index("dt")
P_OBS_RANGE = KERNEL_PARAMS.index("obstacle_range")
P_ROB_RANGE = KERNEL_PARAMS.index("robot_range")
P_COUNT_RANGE = KERNEL_PARAMS.index("count_range")
P_STA_RANGE = KERNEL_PARAMS.index("station_range")
P_STA_RADIUS = KERNEL_PARAMS.index("station_radius")
P_EMAX = KERNEL_PARAMS.index("energy_max")
P_DRAIN_IDLE = KERNEL_PARAMS.index("drain_idle")
P_DRAIN_MOTOR = KERNEL_PARAMS.index("drain_motor")
P_CHARGE_RATE = KERNEL_PARAMS.index("charge_rate")
P_CHARGE_TOL = KERNEL_PARAMS.index("charge_tolerance")
P_CHARGE_DIST = KERNEL_PARAMS.index("charge_distance")
P_WALL_SLIDE = KERNEL_PARAMS.index("wall_slide")
P_ROBOT_SLIDE = KERNEL_PARAMS.index("robot_slide")
P_STA_START = KERNEL_PARAMS.index("station_ray_start")

# Phases (layouts) of run_step.
WORLD, WORLD_ARRAYS, START, THINK, COLLIDE, SETTLE = range(6)

# Collision rules (sim.collision): the simultaneous stop rule, or the sequential slide rule.
STOP, SLIDE = range(2)
# Station rules (swarmtai.sim.params: CHARGE_SELECTS, CHARGING_INPUTS, ENERGY_ORDERS).
NEAREST, STILL = range(2)
INPUT_SELECTED, INPUT_CHARGED = range(2)
CHARGE_FIRST, TOGETHER = range(2)
FAR_SQ = 1.0e30
"""A squared distance beyond any arena's (the station's search for the nearest robot)."""

N_OUT = layout.SHARING.n_outputs
"""Network outputs: left wheel, right wheel, stop (§3.1; both worlds have the same)."""
CULL_MARGIN = 1.0e-4
"""Metres: a disc nearer than R + r + this is tested with every ray of the ring (_ring)."""
BEARING_MARGIN = 1.0e-3
"""Radians added to the half-width of the bearing window of rays that can hit a disc (_ring):
it covers float32 rounding and the bearing's ATAN_ERROR."""

SWARM_LANES = LOCAL_ROBOTS
"""Robots side by side in the node values of a swarm that fits a thread-local state (and the
lanes :func:`_network_swarm` computes at once); larger swarms use as many as they have."""

WORLD_SPREAD = 64
"""Loop items per world in the WORLD layout. Taichi's CPU backend hands a parallel loop to its
threads in tasks of at least 512 items (``ti.loop_config(block_dim=...)`` does not change it),
so a loop over a few hundred worlds ran on one thread and one over 2000 worlds in four tasks
of very unequal cost; with 64 items per world (one does the work) a task holds 8-16 worlds
(docs/performance.md)."""

_reading = ti.func(layout.reading)
_wheel_speed = ti.func(layout.wheel_speed)

CONTROL = ("sharing", "trace", "phase", "grid", "t0", "t1")
"""The kernel's first arguments: the compile-time variant (sharing, trace, phase, grid) and the
steps."""
SCALARS = (
    "n_worlds",
    "n_trials",
    "n_robots",
    "n_inputs",
    "sample_every",
    "n_obs_rays",
    "n_rob_rays",
    "n_sta_rays",
    "node_stride",
    "lanes",
    "grid_n",
    "sensor_period",
    "collision",
    "charge_select",
    "charge_delay",
    "charging_input",
    "energy_order",
    "revive",
)
"""The kernel's integer arguments, in signature order."""
Arrays = namedtuple(
    "Arrays",
    "params rays init_pose eval_start order bias steep act conn_start conn_code conn_w feedforward"
    " pose energy"
    " death values scratch world grid_start grid_fill grid_items grid_cell samples stats"
    " tr_pose tr_energy tr_in tr_out tr_charge",
)
"""The kernel's array arguments, in signature order, as the step's functions see them."""
ARRAYS = Arrays._fields
ARGUMENTS = (*CONTROL, *SCALARS, *ARRAYS)
"""Every argument of :func:`run_step` by name: the one table the front end
(swarmtai.sim.taichi_sim) passes its keywords from; a test checks the signature against it."""
Consts = namedtuple(
    "Consts",
    "n_trials n_robots n_inputs sample_every n_obs_rays node_stride"
    " lanes grid_n half rad wheel_base vmax dt obs_range rob_range sta_range emax"
    " drain_idle drain_motor charge_gain dt64 wheel_scale tol_sq two_r_sq limit"
    " obs_reach_sq rob_reach_sq sta_reach count_sq obs_ring rob_ring sta_ring cell_size charge_sq"
    " sensor_period wall_slide robot_slide grid sta_start charge_select charge_delay"
    " charging_input energy_order revive",
)


Ring = namedtuple("Ring", "ray0 n_rays n_total per_radian first inv_rays disc disc_sq")
"""One ring of rays, as :func:`_ring` casts it: its first ray in the ray table, its rays per
sector and in all, rays per radian, the angle of its first ray, 1 / rays per sector, and the
radius (and its square) of the discs it looks for."""


def _ring_of(ray0, n_rays, disc):
    """The :data:`Ring` of ``n_rays`` rays per sector starting at ``ray0`` in the ray table,
    looking for discs of radius ``disc``; called in the kernel's prologue, its values are the
    launch's variables (computed once, not at every use)."""
    n_total = SECTORS * n_rays
    spacing = TWO_PI / ti.cast(n_total, f32)
    values = {
        "ray0": ray0,
        "n_rays": n_rays,
        "n_total": n_total,
        "per_radian": 1.0 / spacing,
        "first": 0.5 * spacing - PI / SECTORS,
        "inv_rays": 1.0 / ti.cast(n_rays, f32),
        "disc": disc,
        "disc_sq": disc * disc,
    }
    return Ring(**{name: variable(value) for name, value in values.items()})


@ti.func
def _ring(
    dist: ti.template(),
    rays: ti.template(),
    ring: ti.template(),
    c: f32,
    s: f32,
    px: f32,
    py: f32,
    rad: f32,
    cx: f32,
    cy: f32,
):
    """Lower the 8 sector distances ``dist`` (a local vector) by this ring's rays against the
    disc (c, ring.disc). Rays start on the perimeter of the robot at (px, py), heading (c, s).

    Every ray is radial (its line passes through the robot's centre) and the 8 n rays of a ring
    are evenly spaced, ray k at ``(k + 1/2) 2 pi / (8 n) - pi / 8``. A disc of radius R whose
    centre is d > R + r away can therefore only be hit by rays within asin(R / d) of its
    bearing (and never from behind), so only those few rays are cast, within
    ``tan(asin(R / d)) >= asin(R / d)`` plus BEARING_MARGIN of the bearing (the ray test itself
    decides): the readings are exactly those of casting every ray.
    """
    dx = cx - px
    dy = cy - py
    d = ti.sqrt(dx * dx + dy * dy)
    k_lo = 0
    k_hi = ring.n_total - 1
    if d > ring.disc + rad + CULL_MARGIN:
        bearing = atan2_near(c * dy - s * dx, c * dx + s * dy)
        ratio = ring.disc / d  # < 1/2 here: sin of the half-width
        window = ratio / ti.sqrt(1.0 - ratio * ratio) + BEARING_MARGIN
        k_lo = ti.cast(ti.ceil((bearing - window - ring.first) * ring.per_radian), i32)
        k_hi = ti.cast(ti.floor((bearing + window - ring.first) * ring.per_radian), i32)
    # ray k (wrapped into the ring: the window is narrower than a turn) is ray j of sector i,
    # stepped along rather than divided out
    k = k_lo
    if k < 0:
        k += ring.n_total
    if k >= ring.n_total:
        k -= ring.n_total
    i = ti.cast((ti.cast(k, f32) + 0.5) * ring.inv_rays, i32)
    j = k - i * ring.n_rays
    for _ in range(k_hi - k_lo + 1):
        ca = rays[ring.ray0 + k, 0]
        sa = rays[ring.ray0 + k, 1]
        ux = c * ca - s * sa
        uy = s * ca + c * sa
        d_hit = ray_disc(px + rad * ux, py + rad * uy, ux, uy, cx, cy, ring.disc_sq)
        dist[i] = ti.min(dist[i], d_hit)
        k += 1
        j += 1
        if j == ring.n_rays:
            j = 0
            i += 1
        if k == ring.n_total:
            k = 0
            i = 0


@ti.func
def _build_grid(A: ti.template(), C: ti.template(), S: ti.template(), w: i32):
    """Bin world ``w``'s robots into a grid_n x grid_n grid of cells at least as wide as the
    farthest interaction (2 r + robot range), by counting sort. A robot then only needs the
    robots of its own and the 8 neighbouring cells; with grid_n = 1 every robot is in one cell
    and the loops visit all pairs. Either way the results are the same."""
    n_cells = C.grid_n * C.grid_n
    for c in range(n_cells + 1):
        A.grid_start[w, c] = 0
    for r in range(C.n_robots):
        fx = ti.floor((S.x[r] + C.half) / C.cell_size)
        fy = ti.floor((S.y[r] + C.half) / C.cell_size)
        cx = ti.min(ti.max(ti.cast(fx, i32), 0), C.grid_n - 1)
        cy = ti.min(ti.max(ti.cast(fy, i32), 0), C.grid_n - 1)
        cell = cx * C.grid_n + cy
        A.grid_cell[w, r] = cell
        A.grid_start[w, cell + 1] = A.grid_start[w, cell + 1] + 1
    for c in range(n_cells):
        A.grid_start[w, c + 1] = A.grid_start[w, c + 1] + A.grid_start[w, c]
        A.grid_fill[w, c] = A.grid_start[w, c]
    for r in range(C.n_robots):
        cell = A.grid_cell[w, r]
        A.grid_items[w, A.grid_fill[w, cell]] = r
        A.grid_fill[w, cell] = A.grid_fill[w, cell] + 1


@ti.func
def _neighbour_cells(A: ti.template(), C: ti.template(), w: i32, r: i32):
    """(x0, x1, y0, y1): the inclusive cell ranges of robot ``r``'s cell and its neighbours;
    without the grid (``C.grid`` False: a small swarm) the one cell (0, 0, 0, 0)."""
    x0, x1, y0, y1 = 0, 0, 0, 0
    if ti.static(C.grid):
        cell = A.grid_cell[w, r]
        gx = cell // C.grid_n
        gy = cell % C.grid_n
        last = C.grid_n - 1
        x0, x1, y0, y1 = (
            ti.max(gx - 1, 0),
            ti.min(gx + 1, last),
            ti.max(gy - 1, 0),
            ti.min(gy + 1, last),
        )
    return x0, x1, y0, y1


@ti.func
def _cell_robots(A: ti.template(), C: ti.template(), w: i32, cx: i32, cy: i32):
    """(q0, q1): the range of cell (cx, cy)'s entries in the grid's robot list; without the grid
    every robot, in index order."""
    q0, q1 = 0, C.n_robots
    if ti.static(C.grid):
        cell = cx * C.grid_n + cy
        q0, q1 = A.grid_start[w, cell], A.grid_start[w, cell + 1]
    return q0, q1


@ti.func
def _cell_robot(A: ti.template(), C: ti.template(), w: i32, q: i32) -> i32:
    """The robot at entry ``q`` of the grid's robot list (without the grid, robot ``q``)."""
    j = q
    if ti.static(C.grid):
        j = A.grid_items[w, q]
    return j


@ti.func
def _start(A: ti.template(), C: ti.template(), S: ti.template(), w: i32, trace: ti.template()):
    """The start state of world ``w`` (its own start poses, full energy, zero network state)."""
    for r in range(C.n_robots):
        for k in ti.static(range(POSE)):
            S[k][r] = A.init_pose[w, r, k]  # S.x, S.y, S.th
        S.energy[r] = C.emax
        S.death[r] = ALIVE
        if ti.static(trace):
            for k in ti.static(range(POSE)):
                A.tr_pose[w, 0, r, k] = S[k][r]
            A.tr_energy[w, 0, r] = C.emax
    for i in range(C.node_stride * C.lanes):  # every robot's node values (and spare lanes)
        A.values[w * C.node_stride * C.lanes + i] = 0.0
    for k in ti.static(range(N_STATS)):
        S.stats[k] = 0.0
    S.world[W_OWNER] = -1.0
    S.world[W_ANCHOR_X] = 0.0
    S.world[W_ANCHOR_Y] = 0.0
    S.world[W_PERMANENCE] = 0.0
    S.world[W_CHARGED] = -1.0
    if ti.static(C.grid):
        _build_grid(A, C, S, w)


@ti.func
def _sense(
    A: ti.template(),
    C: ti.template(),
    S: ti.template(),
    w: i32,
    r: i32,
    px: f32,
    py: f32,
    c: f32,
    s: f32,
    me: i32,
    sharing: ti.template(),
):
    """Sense (paper §3.1, §4.1): write robot ``r``'s readings into its input slots (``me``:
    :func:`_robot_values`): ray-cast obstacle and robot rings, then the count sensor
    (aggregation) or the station ring, energy and charging flag (sharing); a ring reads
    ``2 d / range - 1``. The station ring's rays start ``sta_start`` from the robot's centre
    and see only the station, which nothing occludes (the original's
    ``setChargingStationSensor``); the charging flag is +1 while the station holds the robot
    (``charging_input = selected``, the original's ``isCharging``) or if the last station step
    charged it (``charged``)."""
    obs = ti.Vector([C.obs_range] * SECTORS, dt=f32)
    rob = ti.Vector([C.rob_range] * SECTORS, dt=f32)
    # walls, only when one is within the obstacle sensor's reach
    reach = C.rad + C.obs_range
    if C.half - ti.abs(px) < reach or C.half - ti.abs(py) < reach:
        for i in ti.static(range(SECTORS)):
            for j in range(C.n_obs_rays):
                k = i * C.n_obs_rays + j
                ux = c * A.rays[k, 0] - s * A.rays[k, 1]
                uy = s * A.rays[k, 0] + c * A.rays[k, 1]
                d = ray_walls(px + C.rad * ux, py + C.rad * uy, ux, uy, C.half)
                obs[i] = ti.min(obs[i], d)
    near = 0
    x0, x1, y0, y1 = _neighbour_cells(A, C, w, r)
    for cx in range(x0, x1 + 1):
        for cy in range(y0, y1 + 1):
            q0, q1 = _cell_robots(A, C, w, cx, cy)
            for q in range(q0, q1):
                j = _cell_robot(A, C, w, q)
                if j != r:
                    qx = S.x[j]
                    qy = S.y[j]
                    d_sq = (qx - px) * (qx - px) + (qy - py) * (qy - py)
                    if d_sq < C.count_sq:
                        near += 1
                    if d_sq < C.obs_reach_sq:
                        _ring(obs, A.rays, C.obs_ring, c, s, px, py, C.rad, qx, qy)
                    if d_sq < C.rob_reach_sq:
                        _ring(rob, A.rays, C.rob_ring, c, s, px, py, C.rad, qx, qy)
    for k in ti.static(range(SECTORS)):
        _set_input(A, C, me, OBS + k, _reading(obs[k], C.obs_range))
        _set_input(A, C, me, ROBOT + k, _reading(rob[k], C.rob_range))
    if ti.static(sharing):
        sta = ti.Vector([C.sta_range] * SECTORS, dt=f32)
        if px * px + py * py < C.sta_reach * C.sta_reach:
            _ring(sta, A.rays, C.sta_ring, c, s, px, py, C.sta_start, 0.0, 0.0)
        for k in ti.static(range(SECTORS)):
            _set_input(A, C, me, STATION + k, _reading(sta[k], C.sta_range))
        _set_input(A, C, me, ENERGY, ti.cast(_reading(S.energy[r], C.emax), f32))
        flag = W_OWNER if C.charging_input == INPUT_SELECTED else W_CHARGED
        charging = ti.cast(S.world[flag], i32) == r
        _set_input(A, C, me, CHARGING, 1.0 if charging else -1.0)
    else:
        _set_input(A, C, me, COUNT, _reading(ti.cast(near, f32), ti.cast(C.n_robots - 1, f32)))


@ti.func
def _robot_values(C: ti.template(), w: i32, r: i32) -> i32:
    """Where robot ``r`` of world ``w`` keeps its node values: slot ``k`` (node ``k // 2``, parity
    ``k % 2``) at ``_robot_values + k * lanes``. A world's robots lie side by side in every
    slot (``lanes`` = LOCAL_ROBOTS, or the swarm size beyond it), so one genome's network can run
    for the whole swarm at once (:func:`_network_swarm`)."""
    return w * C.node_stride * C.lanes + r


@ti.func
def _set_input(A: ti.template(), C: ti.template(), me: i32, i: i32, reading: f32):
    """Write input ``i``'s reading into both of its slots, this step's and the other one: until
    the next sensor update every input holds its last reading (the original code's 5 Hz
    sensors), and the steps in between, whichever parity, find it in place."""
    A.values[me + 2 * i * C.lanes] = reading
    A.values[me + (2 * i + 1) * C.lanes] = reading


@ti.func
def _network(A: ti.template(), C: ti.template(), g: i32, me: i32, cur: i32):
    """Step 2, network, for one robot (``me``: :func:`_robot_values`): genome ``g``'s nodes in
    topological order, each ``act(k (b + sum w x))`` with its steepness k (docs/evolution.md).
    A link's code is ``2 src + recurrent``, so slot ``code ^ cur`` holds this step's value of
    its source, or (recurrent) the previous step's."""
    for e in range(A.eval_start[g], A.eval_start[g + 1]):
        total = A.bias[e]
        for q in range(A.conn_start[e], A.conn_start[e + 1]):
            total = total + A.conn_w[q] * A.values[me + (A.conn_code[q] ^ cur) * C.lanes]
        A.values[me + (2 * A.order[e] + cur) * C.lanes] = squash(A.act[e], A.steep[e] * total)


@ti.func
def _network_swarm(A: ti.template(), C: ti.template(), S: ti.template(), g: i32, w: i32, cur: i32):
    """Step 2 for every living robot of world ``w`` at once (the WORLD layout): its robots share
    genome ``g``, so each link's weight and source are read once and applied to the LOCAL_ROBOTS
    lanes of values side by side, which the compiler turns into vector operations. Each lane
    adds its links in the order :func:`_network` does, so every robot gets the same floats."""
    lanes = ti.static(SWARM_LANES)
    me = _robot_values(C, w, 0)
    for e in range(A.eval_start[g], A.eval_start[g + 1]):
        total = ti.Vector([A.bias[e]] * lanes, dt=f32)
        for q in range(A.conn_start[e], A.conn_start[e + 1]):
            weight = A.conn_w[q]
            source = me + (A.conn_code[q] ^ cur) * lanes
            for r in ti.static(range(lanes)):
                total[r] = total[r] + weight * A.values[source + r]
        node = me + (2 * A.order[e] + cur) * lanes
        act = A.act[e]
        steep = A.steep[e]
        for r in ti.static(range(lanes)):
            if r < C.n_robots and S.death[r] < 0:
                A.values[node + r] = squash(act, steep * total[r])


@ti.func
def _repeat_network(A: ti.template(), C: ti.template(), g: i32, me: i32, cur: i32, n: i32):
    """Step 2 between two sensor updates for a network without recurrent links: its inputs are
    held, so every node takes exactly the value it had in the previous step; it is copied
    instead of computed again (the same floats, at a fraction of the cost), for the ``n``
    lanes from ``me`` (one robot, or a whole swarm)."""
    for e in range(A.eval_start[g], A.eval_start[g + 1]):
        node = me + 2 * A.order[e] * C.lanes
        for r in range(n):
            A.values[node + cur * C.lanes + r] = A.values[node + (1 - cur) * C.lanes + r]


@ti.func
def _actuate(A: ti.template(), C: ti.template(), me: i32, cur: i32):
    """Step 3, actuate (§3.1): ``vl = (2 o0 - 1) vmax``, ``vr = (2 o1 - 1) vmax``; a stop
    output ``o2`` above STOP_THRESHOLD sets both to 0. Returns (vl, vr)."""
    vl = ti.cast(0.0, f32)
    vr = ti.cast(0.0, f32)
    out = me + cur * C.lanes  # output o's value: out + 2 (n_inputs + o) lanes
    if A.values[out + 2 * (C.n_inputs + 2) * C.lanes] <= STOP_THRESHOLD:
        vl = _wheel_speed(A.values[out + 2 * C.n_inputs * C.lanes], C.vmax)
        vr = _wheel_speed(A.values[out + 2 * (C.n_inputs + 1) * C.lanes], C.vmax)
    return vl, vr


@ti.func
def _propose_move(
    C: ti.template(),
    S: ti.template(),
    r: i32,
    px: f32,
    py: f32,
    th: f32,
    c: f32,
    s: f32,
    vl: f32,
    vr: f32,
):
    """Step 4, propose move: the exact arc of the differential drive (docs/model.md), kept in
    the scratch slots with the wheel speeds and the start position until collide and apply."""
    qx, qy, qth = arc_move(px, py, th, c, s, vl, vr, C.wheel_base, C.dt)
    S.oldx[r] = px
    S.oldy[r] = py
    S.vl[r] = vl
    S.vr[r] = vr
    S.qx[r] = qx
    S.qy[r] = qy
    S.qth[r] = qth


@ti.func
def _perceive(
    A: ti.template(),
    C: ti.template(),
    S: ti.template(),
    w: i32,
    r: i32,
    sensing: i32,
    sharing: ti.template(),
):
    """Step 1 for robot ``r``: its heading's cos and sin (the step's one pair of trigonometric
    calls; the move uses them too) and, if it lives and the step is a sensor update
    (``sensing``), its readings, from the poses at the start of the step."""
    c = ti.cos(S.th[r])
    s = ti.sin(S.th[r])
    S.cos[r] = c
    S.sin[r] = s
    if S.death[r] < 0 and sensing:
        _sense(A, C, S, w, r, S.x[r], S.y[r], c, s, _robot_values(C, w, r), sharing)


@ti.func
def _act(
    A: ti.template(),
    C: ti.template(),
    S: ti.template(),
    w: i32,
    r: i32,
    t: i32,
    trace: ti.template(),
):
    """Steps 3-4 for robot ``r`` at step ``t``: actuate, then propose the move; a dead robot
    proposes to stay. With ``trace``, the robot's inputs and outputs of the step."""
    vl = ti.cast(0.0, f32)
    vr = ti.cast(0.0, f32)
    if S.death[r] < 0:
        me = _robot_values(C, w, r)
        cur = t % 2
        left, right = _actuate(A, C, me, cur)
        vl = left
        vr = right
        if ti.static(trace):
            for i in range(C.n_inputs + N_OUT):
                value = A.values[me + (2 * i + cur) * C.lanes]
                if i < C.n_inputs:
                    A.tr_in[w, t, r, i] = value
                else:
                    A.tr_out[w, t, r, i - C.n_inputs] = value
    _propose_move(C, S, r, S.x[r], S.y[r], S.th[r], S.cos[r], S.sin[r], vl, vr)


@ti.func
def _sensing(C: ti.template(), t: i32) -> i32:
    """Whether step ``t`` is a sensor update (every ``sensor_period``-th step, 5 Hz by default)."""
    return 1 if t % C.sensor_period == 0 else 0


@ti.func
def _thinks(A: ti.template(), g: i32, sensing: i32) -> i32:
    """Whether genome ``g``'s network is computed this step (1), or copied (0: a network
    without recurrent links between two sensor updates, :func:`_repeat_network`)."""
    return 1 if sensing or A.feedforward[g] == 0 else 0


@ti.func
def _control(
    A: ti.template(),
    C: ti.template(),
    S: ti.template(),
    w: i32,
    r: i32,
    t: i32,
    sharing: ti.template(),
    trace: ti.template(),
):
    """Steps 1-4 for robot ``r`` of world ``w`` at step ``t`` (one robot: the robot-parallel
    layout and large swarms): perceive, network, actuate, propose move."""
    sensing = _sensing(C, t)
    g = w // C.n_trials
    _perceive(A, C, S, w, r, sensing, sharing)
    if S.death[r] < 0:
        me = _robot_values(C, w, r)
        if _thinks(A, g, sensing):
            _network(A, C, g, me, t % 2)
        else:
            _repeat_network(A, C, g, me, t % 2, 1)
    _act(A, C, S, w, r, t, trace)


@ti.func
def _control_swarm(
    A: ti.template(),
    C: ti.template(),
    S: ti.template(),
    w: i32,
    t: i32,
    sharing: ti.template(),
    trace: ti.template(),
):
    """Steps 1-4 for every robot of world ``w`` at step ``t`` (the WORLD layout): each robot
    perceives, the swarm's networks run side by side (:func:`_network_swarm`), each robot
    actuates and proposes its move. The same as :func:`_control` robot by robot: sensing reads
    the poses at the start of the step and the moves are only proposed."""
    sensing = _sensing(C, t)
    g = w // C.n_trials
    for r in range(C.n_robots):
        _perceive(A, C, S, w, r, sensing, sharing)
    if _thinks(A, g, sensing):
        _network_swarm(A, C, S, g, w, t % 2)
    else:
        _repeat_network(A, C, g, _robot_values(C, w, 0), t % 2, C.lanes)
    for r in range(C.n_robots):
        _act(A, C, S, w, r, t, trace)


@ti.func
def _collide(A: ti.template(), C: ti.template(), S: ti.template(), w: i32, r: i32):
    """Step 5, collide (the stop rule): accept robot ``r``'s proposal only if it overlaps no
    wall and neither the previous nor the proposed position of any other robot (docs/model.md,
    the stop rule). A
    robot that proposes to stay where it is (stopped, dead, or turning on the spot) keeps its
    place whether accepted or refused, so it is accepted without the test."""
    qx = S.qx[r]
    qy = S.qy[r]
    ok = 1
    if qx != S.x[r] or qy != S.y[r]:
        if ti.abs(qx) > C.limit or ti.abs(qy) > C.limit:
            ok = 0
        x0, x1, y0, y1 = _neighbour_cells(A, C, w, r)
        for cx in range(x0, x1 + 1):
            for cy in range(y0, y1 + 1):
                q0, q1 = _cell_robots(A, C, w, cx, cy)
                for q in range(q0, q1):
                    j = _cell_robot(A, C, w, q)
                    if j != r and ok == 1:
                        ax = qx - S.x[j]
                        ay = qy - S.y[j]
                        bx = qx - S.qx[j]
                        by = qy - S.qy[j]
                        if ax * ax + ay * ay < C.two_r_sq or bx * bx + by * by < C.two_r_sq:
                            ok = 0
    S.ok[r] = ti.cast(ok, f32)


@ti.func
def _placed(S: ti.template(), j: i32, r: i32):
    """Where robot ``j`` stands while robot ``r`` is moved by the sequential slide rule: robots
    before ``r`` where they moved this step (their proposal slots), the others where they
    stood."""
    x = S.x[j]
    y = S.y[j]
    if j < r:
        x = S.qx[j]
        y = S.qy[j]
    return x, y


@ti.func
def _free(
    A: ti.template(), C: ti.template(), S: ti.template(), w: i32, r: i32, qx: f32, qy: f32
) -> i32:
    """What robot ``r`` at (qx, qy) would overlap: -2 a wall, else the lowest-index robot (where
    :func:`_placed` has it), -1 nothing."""
    hit = -1
    if ti.abs(qx) > C.limit or ti.abs(qy) > C.limit:
        hit = -2
    x0, x1, y0, y1 = _neighbour_cells(A, C, w, r)
    for cx in range(x0, x1 + 1):
        for cy in range(y0, y1 + 1):
            q0, q1 = _cell_robots(A, C, w, cx, cy)
            for q in range(q0, q1):
                j = _cell_robot(A, C, w, q)
                if j != r and hit != -2 and (hit == -1 or j < hit):
                    jx, jy = _placed(S, j, r)
                    if (qx - jx) * (qx - jx) + (qy - jy) * (qy - jy) < C.two_r_sq:
                        hit = j
    return hit


@ti.func
def _slide(A: ti.template(), C: ti.template(), S: ti.template(), w: i32):
    """Step 5, collide with ``collision = slide`` (the default): Simbad's response made
    deterministic (the original's ``PhysicalEngine2`` with its random factors at their means),
    robots in index order. A robot
    whose move is blocked has its displacement redirected: against a wall, projected on the wall
    (x ``wall_slide`` = 0.3); against a robot, its component towards that robot removed
    (x ``robot_slide`` = 0.75). If the redirected move still overlaps, the robot's translation
    is zeroed (it still turns). Each accepted position is written to the proposal slots, so
    later robots see it, and ``S.ok`` says whether the robot moves."""
    for r in range(C.n_robots):
        px = S.x[r]
        py = S.y[r]
        qx = S.qx[r]
        qy = S.qy[r]
        hit = _free(A, C, S, w, r, qx, qy)
        ok = 1
        if hit != -1:
            dx = qx - px
            dy = qy - py
            if hit == -2:
                if ti.abs(qx) > C.limit:
                    dx = 0.0
                if ti.abs(qy) > C.limit:
                    dy = 0.0
                dx = dx * C.wall_slide
                dy = dy * C.wall_slide
            else:
                jx, jy = _placed(S, hit, r)
                nx = px - jx
                ny = py - jy
                norm = ti.sqrt(nx * nx + ny * ny)
                if norm > 0.0:
                    nx = nx / norm
                    ny = ny / norm
                along = dx * nx + dy * ny
                if along < 0.0:
                    dx = dx - along * nx
                    dy = dy - along * ny
                dx = dx * C.robot_slide
                dy = dy * C.robot_slide
            qx = px + dx
            qy = py + dy
            if _free(A, C, S, w, r, qx, qy) != -1:
                ok = 0
        if ok == 0:
            qx = px
            qy = py
        S.qx[r] = qx
        S.qy[r] = qy
        S.ok[r] = ti.cast(ok, f32)


@ti.func
def _apply(A: ti.template(), C: ti.template(), S: ti.template(), w: i32):
    """Step 6, apply: every accepted move takes effect; every robot takes its new heading."""
    for r in range(C.n_robots):
        if S.ok[r] != 0.0:  # the move is allowed (written as 0.0 or 1.0)
            S.x[r] = S.qx[r]
            S.y[r] = S.qy[r]
        S.th[r] = S.qth[r]


@ti.func
def _station(A: ti.template(), C: ti.template(), S: ti.template(), w: i32) -> i32:
    """Step 7, station (§4.1; the original's ``StaticPointOfCharge``, docs/model.md), from the
    positions after this step's move; returns the robot it charges in this step (-1: none).

    1. Release: the held robot is released (permanence back to 0) if its centre is farther than
       ``charge_distance`` from the station's or has drifted more than ``charge_tolerance``
       from where it was selected (the drift is cumulative); with ``revive`` off, also if dead.
    2. Select, if the station is free (so a robot released in 1. may be taken again at once):
       ``nearest``, the closest robot within the charging distance, moving or not (dead too
       with ``revive``; ties to the lower index); ``still``, the lowest-index living robot
       within it that moved less than the tolerance in this step, not the one just released.
       Its position now is its anchor.
    3. Charge: the held robot is charged if it has been held more than ``charge_delay`` steps
       before this one (``permanence > delay``), else its permanence counts up: selected in
       step s0, its first charge is in step s0 + delay + 1."""
    owner = ti.cast(S.world[W_OWNER], i32)
    anchor_x = ti.cast(S.world[W_ANCHOR_X], f32)
    anchor_y = ti.cast(S.world[W_ANCHOR_Y], f32)
    permanence = ti.cast(S.world[W_PERMANENCE], i32)
    released = -1
    if owner >= 0:
        ox = S.x[owner]
        oy = S.y[owner]
        in_zone = ox * ox + oy * oy <= C.charge_sq
        drift = (ox - anchor_x) * (ox - anchor_x) + (oy - anchor_y) * (oy - anchor_y)
        dead = C.revive == 0 and S.death[owner] >= 0
        if not (in_zone and drift <= C.tol_sq) or dead:
            released = owner
            owner = -1
            permanence = 0
    if owner < 0:
        nearest = ti.cast(FAR_SQ, f32)
        for r in range(C.n_robots):
            x = S.x[r]
            y = S.y[r]
            d_sq = x * x + y * y
            if C.charge_select == NEAREST:
                if (C.revive != 0 or S.death[r] < 0) and d_sq <= C.charge_sq and d_sq < nearest:
                    owner = r
                    nearest = d_sq
            elif owner < 0 and r != released and S.death[r] < 0:
                mx = x - S.oldx[r]
                my = y - S.oldy[r]
                if mx * mx + my * my < C.tol_sq and d_sq <= C.charge_sq:
                    owner = r
        if owner >= 0:
            anchor_x = S.x[owner]
            anchor_y = S.y[owner]
    charged = -1
    if owner >= 0:
        if permanence > C.charge_delay:
            charged = owner
        else:
            permanence += 1
    S.world[W_OWNER] = ti.cast(owner, f64)
    S.world[W_ANCHOR_X] = ti.cast(anchor_x, f64)
    S.world[W_ANCHOR_Y] = ti.cast(anchor_y, f64)
    S.world[W_PERMANENCE] = ti.cast(permanence, f64)
    S.world[W_CHARGED] = ti.cast(charged, f64)
    return charged


@ti.func
def _freeze_network(A: ti.template(), C: ti.template(), w: i32, r: i32, t: i32):
    """Robot ``r`` of world ``w`` died in step ``t``: its node values of this step are copied
    into the other parity's slots, so that a revived robot resumes from the state it died with
    however its next step's parity, its recurrent links and the copy of a feedforward network
    (:func:`_repeat_network`) read it: the reference's one memory per robot."""
    g = w // C.n_trials
    me = _robot_values(C, w, r)
    cur = t % 2
    for e in range(A.eval_start[g], A.eval_start[g + 1]):
        node = me + 2 * A.order[e] * C.lanes
        A.values[node + (1 - cur) * C.lanes] = A.values[node + cur * C.lanes]


@ti.func
def _energy(A: ti.template(), C: ti.template(), S: ti.template(), w: i32, t: i32, charged: i32):
    """Step 8, energy (§4.1), in float64. A living robot drains ``drain_idle`` plus
    ``drain_motor`` times its mean absolute wheel speed over vmax, per second; the robot the
    station ``charged`` gains ``charge_rate`` per second. ``charge-first`` (the original: the
    station acts before the robots): the charge, capped at E_max, then the drain of a robot
    whose energy is above 0; ``together``: ``min(E_max, E - drain + charge)``. A robot at 0 dies
    at step t + 1 (its network state frozen, :func:`_freeze_network`); a dead robot lifted above
    0 by a charge lives again (``revive``)."""
    for r in range(C.n_robots):
        gain = charged == r
        if S.death[r] < 0 or gain:
            vl64 = ti.cast(S.vl[r], f64)
            vr64 = ti.cast(S.vr[r], f64)
            speeds = (ti.abs(vl64) + ti.abs(vr64)) * C.wheel_scale
            spent = (C.drain_idle + C.drain_motor * speeds) * C.dt64
            e_new = S.energy[r]
            if C.energy_order == CHARGE_FIRST:
                if gain:
                    e_new = ti.min(e_new + C.charge_gain, C.emax)
                if e_new > 0.0:
                    e_new = e_new - spent
            else:  # the terms in the reference's order, so both round alike
                e_new = e_new - spent
                if gain:
                    e_new = e_new + C.charge_gain
                e_new = ti.min(e_new, C.emax)
            if e_new <= 0.0:
                e_new = 0.0
                if S.death[r] < 0:
                    S.death[r] = t + 1
                    _freeze_network(A, C, w, r, t)
            elif S.death[r] >= 0:
                S.death[r] = ALIVE
            S.energy[r] = e_new


@ti.func
def _record(
    A: ti.template(),
    C: ti.template(),
    S: ti.template(),
    w: i32,
    t: i32,
    charged: i32,
    sharing: ti.template(),
    trace: ti.template(),
):
    """Step 9, record: (sharing) the step's float64 statistics of F_s, b_simple and b_extra
    (Eq. 6-8: the energy sum with dead robots at 0; over the living robots, when there are any,
    the mean energy, speed and distance to the station); every ``sample_every`` steps the
    positions (aggregation's behaviours, Eq. 2-5); with ``trace`` the full state.

    The float64 sums over the robots run in robot order. Their loop has an exit that is never
    taken (no death step is below ALIVE) but that the compiler cannot rule out, so it does not
    vectorise the loop: a vectorised sum adds in another order, and float addition is not
    associative, so the last bits would depend on whether the state lives in the thread's
    variables or in the arrays, and the layouts must agree bit for bit."""
    if ti.static(sharing):
        n_alive = 0
        step_energy = ti.cast(0.0, f64)
        step_speed = ti.cast(0.0, f64)
        step_dist = ti.cast(0.0, f64)
        for r in range(C.n_robots):
            if S.death[r] < ALIVE:  # never taken: keeps the sums in robot order (docstring)
                break
            if S.death[r] < 0:
                n_alive += 1
                vl64 = ti.cast(S.vl[r], f64)
                vr64 = ti.cast(S.vr[r], f64)
                x = ti.cast(S.x[r], f64)
                y = ti.cast(S.y[r], f64)
                step_energy = step_energy + S.energy[r]
                step_speed = step_speed + ti.abs(vl64 + vr64)
                step_dist = step_dist + ti.sqrt(x * x + y * y)
        S.stats[ENERGY_SUM] = S.stats[ENERGY_SUM] + step_energy
        if n_alive > 0:
            inv = 1.0 / ti.cast(n_alive, f64)
            S.stats[ALIVE_STEPS] = S.stats[ALIVE_STEPS] + 1.0
            S.stats[ALIVE_ENERGY] = S.stats[ALIVE_ENERGY] + step_energy * inv
            S.stats[ALIVE_SPEED] = S.stats[ALIVE_SPEED] + step_speed * C.wheel_scale * inv
            S.stats[ALIVE_DISTANCE] = S.stats[ALIVE_DISTANCE] + step_dist * inv
    if (t + 1) % C.sample_every == 0:
        i_s = (t + 1) // C.sample_every - 1
        for r in range(C.n_robots):
            A.samples[w, i_s, r, 0] = S.x[r]
            A.samples[w, i_s, r, 1] = S.y[r]
    if ti.static(trace):
        for r in range(C.n_robots):
            for k in ti.static(range(POSE)):
                A.tr_pose[w, t + 1, r, k] = S[k][r]
            A.tr_energy[w, t + 1, r] = S.energy[r]
            A.tr_charge[w, t, r] = ti.cast(1 if charged == r else 0, ti.i8)


@ti.func
def _finish_step(
    A: ti.template(),
    C: ti.template(),
    S: ti.template(),
    w: i32,
    t: i32,
    sharing: ti.template(),
    trace: ti.template(),
):
    """Steps 6-9 of world ``w``, once every robot's move is decided: apply, station, energy
    (sharing), record; then the neighbour grid is rebuilt for the next step."""
    _apply(A, C, S, w)
    charged = -1
    if ti.static(sharing):
        charged = _station(A, C, S, w)
        _energy(A, C, S, w, t, charged)
    _record(A, C, S, w, t, charged, sharing, trace)
    if ti.static(C.grid):
        _build_grid(A, C, S, w)


@ti.kernel
def run_step(
    sharing: ti.template(),
    trace: ti.template(),
    phase: ti.template(),
    grid: ti.template(),
    t0: i32,
    t1: i32,
    n_worlds: i32,
    n_trials: i32,
    n_robots: i32,
    n_inputs: i32,
    sample_every: i32,
    n_obs_rays: i32,
    n_rob_rays: i32,
    n_sta_rays: i32,
    node_stride: i32,
    lanes: i32,
    grid_n: i32,
    sensor_period: i32,
    collision: i32,
    charge_select: i32,
    charge_delay: i32,
    charging_input: i32,
    energy_order: i32,
    revive: i32,
    params: ND(dtype=f64, ndim=1),
    rays: ND(dtype=f32, ndim=2),
    init_pose: ND(dtype=f32, ndim=3),
    eval_start: ND(dtype=i32, ndim=1),
    order: ND(dtype=i32, ndim=1),
    bias: ND(dtype=f32, ndim=1),
    steep: ND(dtype=f32, ndim=1),
    act: ND(dtype=i32, ndim=1),
    conn_start: ND(dtype=i32, ndim=1),
    conn_code: ND(dtype=i32, ndim=1),
    conn_w: ND(dtype=f32, ndim=1),
    feedforward: ND(dtype=i32, ndim=1),
    pose: ND(dtype=f32, ndim=3),
    energy: ND(dtype=f64, ndim=2),
    death: ND(dtype=i32, ndim=2),
    values: ND(dtype=f32, ndim=1),
    scratch: ND(dtype=f32, ndim=3),
    world: ND(dtype=f64, ndim=2),
    grid_start: ND(dtype=i32, ndim=2),
    grid_fill: ND(dtype=i32, ndim=2),
    grid_items: ND(dtype=i32, ndim=2),
    grid_cell: ND(dtype=i32, ndim=2),
    samples: ND(dtype=f32, ndim=4),
    stats: ND(dtype=f64, ndim=2),
    tr_pose: ND(dtype=f32, ndim=4),
    tr_energy: ND(dtype=f64, ndim=3),
    tr_in: ND(dtype=f32, ndim=4),
    tr_out: ND(dtype=f32, ndim=4),
    tr_charge: ND(dtype=ti.i8, ndim=3),
):
    """Run ``phase`` of the step for ``n_worlds`` worlds (see the module docstring): WORLD and
    WORLD_ARRAYS run steps ``t0 .. t1 - 1`` (starting the worlds when ``t0 == 0``, otherwise
    continuing from the arrays); START, THINK, COLLIDE and SETTLE run one phase of step ``t0``
    in the robot-parallel layout. ``grid``: whether the neighbour grid is used (grid_n > 1)."""
    A = ti.static(
        Arrays(
            params=params,
            rays=rays,
            init_pose=init_pose,
            eval_start=eval_start,
            order=order,
            bias=bias,
            steep=steep,
            act=act,
            conn_start=conn_start,
            conn_code=conn_code,
            conn_w=conn_w,
            feedforward=feedforward,
            pose=pose,
            energy=energy,
            death=death,
            values=values,
            scratch=scratch,
            world=world,
            grid_start=grid_start,
            grid_fill=grid_fill,
            grid_items=grid_items,
            grid_cell=grid_cell,
            samples=samples,
            stats=stats,
            tr_pose=tr_pose,
            tr_energy=tr_energy,
            tr_in=tr_in,
            tr_out=tr_out,
            tr_charge=tr_charge,
        )
    )
    # every constant is bound to a local once, so no use re-reads params or recomputes it
    half = ti.cast(params[P_HALF], f32)
    rad = ti.cast(params[P_RADIUS], f32)
    wheel_base = ti.cast(params[P_WHEEL_BASE], f32)
    vmax = ti.cast(params[P_VMAX], f32)
    dt = ti.cast(params[P_DT], f32)
    obs_range = ti.cast(params[P_OBS_RANGE], f32)
    rob_range = ti.cast(params[P_ROB_RANGE], f32)
    count_range = ti.cast(params[P_COUNT_RANGE], f32)
    sta_range = ti.cast(params[P_STA_RANGE], f32)
    sta_radius = ti.cast(params[P_STA_RADIUS], f32)
    emax = params[P_EMAX]
    drain_idle = params[P_DRAIN_IDLE]
    drain_motor = params[P_DRAIN_MOTOR]
    charge_gain = params[P_CHARGE_RATE] * params[P_DT]
    dt64 = params[P_DT]
    # 1 / (2 vmax), with the float32 vmax the wheel speeds were computed with: a product, not a
    # quotient, so the compiler has no division to rewrite differently in the two state stores
    wheel_scale = 0.5 / ti.cast(vmax, f64)
    tol_sq = ti.cast(params[P_CHARGE_TOL] * params[P_CHARGE_TOL], f32)
    two_r_sq = 4.0 * rad * rad
    charge_sq = ti.cast(params[P_CHARGE_DIST] * params[P_CHARGE_DIST], f32)
    wall_slide = ti.cast(params[P_WALL_SLIDE], f32)
    robot_slide = ti.cast(params[P_ROBOT_SLIDE], f32)
    sta_start = ti.cast(params[P_STA_START], f32)
    limit = half - rad
    obs_reach_sq = (2.0 * rad + obs_range) * (2.0 * rad + obs_range)
    rob_reach_sq = (2.0 * rad + rob_range) * (2.0 * rad + rob_range)
    sta_reach = sta_start + sta_range + sta_radius
    count_sq = count_range * count_range
    obs_ring = ti.static(_ring_of(0, n_obs_rays, rad))
    rob_ring = ti.static(_ring_of(SECTORS * n_obs_rays, n_rob_rays, rad))
    sta_ring = ti.static(_ring_of(SECTORS * (n_obs_rays + n_rob_rays), n_sta_rays, sta_radius))
    cell_size = 2.0 * half / ti.cast(grid_n, f32)
    C = ti.static(
        Consts(
            n_trials=n_trials,
            n_robots=n_robots,
            n_inputs=n_inputs,
            sample_every=sample_every,
            n_obs_rays=n_obs_rays,
            node_stride=node_stride,
            lanes=lanes,
            grid_n=grid_n,
            half=half,
            rad=rad,
            wheel_base=wheel_base,
            vmax=vmax,
            dt=dt,
            obs_range=obs_range,
            rob_range=rob_range,
            sta_range=sta_range,
            emax=emax,
            drain_idle=drain_idle,
            drain_motor=drain_motor,
            charge_gain=charge_gain,
            dt64=dt64,
            wheel_scale=wheel_scale,
            tol_sq=tol_sq,
            two_r_sq=two_r_sq,
            limit=limit,
            obs_reach_sq=obs_reach_sq,
            rob_reach_sq=rob_reach_sq,
            sta_reach=sta_reach,
            count_sq=count_sq,
            obs_ring=obs_ring,
            rob_ring=rob_ring,
            sta_ring=sta_ring,
            cell_size=cell_size,
            charge_sq=charge_sq,
            sensor_period=sensor_period,
            wall_slide=wall_slide,
            robot_slide=robot_slide,
            grid=grid,
            sta_start=sta_start,
            charge_select=charge_select,
            charge_delay=charge_delay,
            charging_input=charging_input,
            energy_order=energy_order,
            revive=revive,
        )
    )
    if ti.static(phase in (WORLD, WORLD_ARRAYS)):
        for i in range(n_worlds * WORLD_SPREAD):  # world w is item w * WORLD_SPREAD
            if i % WORLD_SPREAD == 0:
                w = i // WORLD_SPREAD
                # WORLD: the thread's own copy of its world for all steps (kernels/state.py)
                S = ti.static(world_state(A, w, local=phase == WORLD))
                if t0 == 0:
                    _start(A, C, S, w, trace)
                elif ti.static(phase == WORLD):
                    copy_state(S, ti.static(array_state(A, w)), n_robots)
                for t in range(t0, t1):
                    if ti.static(phase == WORLD):
                        _control_swarm(A, C, S, w, t, sharing, trace)
                    else:
                        for r in range(n_robots):
                            _control(A, C, S, w, r, t, sharing, trace)
                    if collision == STOP:
                        for r in range(n_robots):
                            _collide(A, C, S, w, r)
                    else:
                        _slide(A, C, S, w)
                    _finish_step(A, C, S, w, t, sharing, trace)
                if ti.static(phase == WORLD):
                    copy_state(ti.static(array_state(A, w)), S, n_robots)
    if ti.static(phase == START):
        for w in range(n_worlds):
            _start(A, C, ti.static(array_state(A, w)), w, trace)
    if ti.static(phase == THINK):
        for i in range(n_worlds * n_robots):
            w = i // n_robots
            _control(A, C, ti.static(array_state(A, w)), w, i % n_robots, t0, sharing, trace)
    if ti.static(phase == COLLIDE):
        for i in range(n_worlds * n_robots):
            w = i // n_robots
            if collision == STOP:
                _collide(A, C, ti.static(array_state(A, w)), w, i % n_robots)
            elif i % n_robots == 0:  # the sequential rule: one thread per world
                _slide(A, C, ti.static(array_state(A, w)), w)
    if ti.static(phase == SETTLE):
        for w in range(n_worlds):
            _finish_step(A, C, ti.static(array_state(A, w)), w, t0, sharing, trace)


__all__ = [
    "ARGUMENTS",
    "COLLIDE",
    "LOCAL_ROBOTS",
    "SETTLE",
    "START",
    "SWARM_LANES",
    "THINK",
    "WORLD",
    "WORLD_ARRAYS",
    "run_step",
]
