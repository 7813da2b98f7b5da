"""Steps 3, 4 and 6: actuate, propose the move, apply it (paper §3.1; docs/model.md).

The move is the exact arc of the differential drive (:func:`~swarmtai.kernels.geometry.arc_move`);
it is only proposed here, kept in the scratch slots until collide
(:mod:`~swarmtai.kernels.collide`) accepts or refuses it, and applied once every robot's move is
decided.
"""

import taichi as ti

import swarmtai.world.layout as layout
from swarmtai.kernels.constants import N_OUT
from swarmtai.kernels.geometry import arc_move
from swarmtai.kernels.network import LANES, living_lanes, robot_values, value, world_vectors
from swarmtai.kernels.state import LOCAL_ROBOTS, lanes
from swarmtai.world.layout import STOP_THRESHOLD

f32, i32 = ti.f32, ti.i32

wheel_speed = ti.func(layout.wheel_speed)


@ti.func
def wheel_commands(o_left, o_right, o_stop, vmax: f32):
    """Step 3, actuate (§3.1): ``vl = (2 o0 - 1) vmax``, ``vr = (2 o1 - 1) vmax``; a stop
    output ``o2`` above STOP_THRESHOLD sets both to 0. Elementwise on one robot's outputs or a
    swarm's lanes. Returns (vl, vr)."""
    moves = o_stop <= STOP_THRESHOLD
    return ti.select(moves, wheel_speed(o_left, vmax), 0.0), ti.select(
        moves, wheel_speed(o_right, vmax), 0.0
    )


@ti.func
def actuate(A: ti.template(), C: ti.template(), me: i32, cur: i32):
    """Step 3 for the robot whose node values start at ``me`` (:func:`wheel_commands` of its
    three outputs). Returns (vl, vr)."""
    out = me + cur * C.lanes  # output o's value: out + 2 (n_inputs + o) lanes
    o_left = value(A, out + 2 * C.n_inputs * C.lanes)
    o_right = value(A, out + 2 * (C.n_inputs + 1) * C.lanes)
    return wheel_commands(o_left, o_right, value(A, out + 2 * (C.n_inputs + 2) * C.lanes), C.vmax)


@ti.func
def propose_move(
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
    qx, qy, qth = arc_move(px, py, th, c, s, vl, vr, C.inv_wheel_base, C.dt, False)
    keep_proposal(S, r, px, py, vl, vr, qx, qy, qth)


@ti.func
def keep_proposal(S: ti.template(), r: i32, px, py, vl, vr, qx, qy, qth):
    """Robot ``r``'s proposed move in its scratch slots, with its start position and wheel
    speeds, until collide and apply."""
    S.oldx[r] = px
    S.oldy[r] = py
    S.vl[r] = vl
    S.vr[r] = vr
    S.qx[r] = qx
    S.qy[r] = qy
    S.qth[r] = qth


@ti.func
def act(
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
        left, right = actuate(A, C, robot_values(C, w, r), t % 2)
        vl = left
        vr = right
        if ti.static(trace):
            trace_network(A, C, w, r, t)
    propose_move(C, S, r, S.x[r], S.y[r], S.th[r], S.cos[r], S.sin[r], vl, vr)


@ti.func
def trace_network(A: ti.template(), C: ti.template(), w: i32, r: i32, t: i32):
    """The trace of robot ``r``'s inputs and outputs in step ``t`` (a living robot's)."""
    me = robot_values(C, w, r)
    for i in range(C.n_inputs + N_OUT):
        x = value(A, me + (2 * i + t % 2) * C.lanes)
        if i < C.n_inputs:
            A.trace_inputs[w, t, r, i] = x
        else:
            A.trace_outputs[w, t, r, i - C.n_inputs] = x


@ti.func
def act_swarm(
    A: ti.template(), C: ti.template(), S: ti.template(), w: i32, t: i32, trace: ti.template()
):
    """Steps 3-4 for every robot of world ``w`` at once (the WORLD layout, its state in the
    thread's vectors of LOCAL_ROBOTS lanes): :func:`actuate` and :func:`propose_move` on the
    swarm's lanes, one vector operation for all robots (an output's slot is one stored vector,
    :mod:`~swarmtai.kernels.network`). Each lane computes what :func:`act` computes for its
    robot, with the same floats (tests/sim/test_layouts.py); a dead robot's and the spare lanes
    propose to stay. About a tenth of an evolved step before (docs/performance.md)."""
    ti.static_assert(LANES == LOCAL_ROBOTS)
    if ti.static(trace):
        for r in range(C.n_robots):
            if S.death[r] < 0:
                trace_network(A, C, w, r, t)
    out = world_vectors(C, w) + 2 * C.n_inputs + t % 2  # output 0's vector
    o_left, o_right, o_stop = A.values[out], A.values[out + 2], A.values[out + 4]
    left, right = wheel_commands(o_left, o_right, o_stop, C.vmax)
    living = living_lanes(C, S)
    vl = ti.select(living, left, 0.0)  # the dead stay
    vr = ti.select(living, right, 0.0)
    x, y, th = lanes(S.x), lanes(S.y), lanes(S.th)
    qx, qy, qth = arc_move(
        x, y, th, lanes(S.cos), lanes(S.sin), vl, vr, C.inv_wheel_base, C.dt, True
    )
    for r in ti.static(range(LANES)):
        keep_proposal(S, r, x[r], y[r], vl[r], vr[r], qx[r], qy[r], qth[r])


@ti.func
def apply_moves(A: ti.template(), C: ti.template(), S: ti.template(), w: i32):
    """Step 6, apply: every accepted move takes effect; every robot takes its new heading."""
    for r in range(C.n_robots):
        if S.ok[r] != 0.0:  # the move is allowed (written as 0.0 or 1.0)
            S.x[r] = S.qx[r]
            S.y[r] = S.qy[r]
        S.th[r] = S.qth[r]
