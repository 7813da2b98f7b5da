"""One step of one world, as docs/model.md numbers it and :mod:`swarmtai.sim.reference` mirrors
it, composed from the model's steps (each a ``ti.func`` in its own module, with its rule in its
docstring):

1. sense (:mod:`~swarmtai.kernels.sense`), on every ``sensor_period``-th step;
2. network (:mod:`~swarmtai.kernels.network`);
3. actuate and 4. propose move (:mod:`~swarmtai.kernels.motion`);
5. collide (:mod:`~swarmtai.kernels.collide`): the stop rule or the slide rule;
6. apply (:mod:`~swarmtai.kernels.motion`);
7. station (:mod:`~swarmtai.kernels.station`) and 8. energy (:mod:`~swarmtai.kernels.energy`),
   with the energy model (the sharing task);
9. record (:mod:`~swarmtai.kernels.record`).

Steps 1-4 are one robot's (:func:`control`) or, in the WORLD layout, the swarm's
(:func:`control_swarm`: every robot perceives, then the networks run side by side and the
robots act side by side, as vectors of the swarm's lanes); 6-9 are one world's
(:func:`finish_step`, which then rebuilds the neighbour grid for the next step).
:func:`run_world` is a world's whole time loop; :mod:`~swarmtai.kernels.launch`
drives these in either layout.
"""

import taichi as ti

from swarmtai.kernels.collide import collide, slide
from swarmtai.kernels.constants import STATE_WINDOWS, STOP
from swarmtai.kernels.energy import settled, update_energy
from swarmtai.kernels.grid import build_grid
from swarmtai.kernels.motion import act, act_swarm, apply_moves
from swarmtai.kernels.network import (
    LANES,
    LaneVector,
    evaluate,
    evaluate_held,
    evaluate_swarm,
    evaluate_swarm_held,
    robot_partials,
    robot_values,
    world_vectors,
)
from swarmtai.kernels.record import record, record_settled
from swarmtai.kernels.sense import is_sensor_step, orient, orient_swarm, perceive
from swarmtai.kernels.state import (
    ALIVE,
    N_STATS,
    W_ANCHOR_X,
    W_ANCHOR_Y,
    W_CHARGED,
    W_OWNER,
    W_PERMANENCE,
    array_state,
    copy_state,
    world_state,
)
from swarmtai.kernels.station import update_station
from swarmtai.world.layout import POSE

i32 = ti.i32


@ti.func
def start(A: ti.template(), C: ti.template(), S: ti.template(), w: i32, trace: ti.template()):
    """The start state of world ``w`` (its own start poses, full energy, zero network state)."""
    for r in range(C.n_robots):
        for k in ti.static(range(POSE)):
            S[k][r] = A.init_pose[w, r, k]  # S.x, S.y, S.th
        S.energy[r] = C.emax
        S.death[r] = ALIVE
        if ti.static(trace):
            for k in ti.static(range(POSE)):
                A.trace_pose[w, 0, r, k] = S[k][r]
            A.trace_energy[w, 0, r] = C.emax
    first = world_vectors(C, w)
    for i in range(C.node_stride * C.lanes // LANES):  # every robot's values (and spare lanes)
        A.values[first + i] = LaneVector([0.0] * LANES)
    for k in ti.static(range(N_STATS)):
        S.stats[k] = 0.0
    if ti.static(C.states & STATE_WINDOWS):
        for k in range(A.state_windows.shape[1] * A.state_windows.shape[2]):
            A.state_windows[w, k // A.state_windows.shape[2], k % A.state_windows.shape[2]] = 0.0
    S.world[W_OWNER] = -1.0
    S.world[W_ANCHOR_X] = 0.0
    S.world[W_ANCHOR_Y] = 0.0
    S.world[W_PERMANENCE] = 0.0
    S.world[W_CHARGED] = -1.0
    if ti.static(C.grid):
        build_grid(A, C, S, w)


@ti.func
def control(
    A: ti.template(),
    C: ti.template(),
    S: ti.template(),
    w: i32,
    r: i32,
    t: i32,
    energy: ti.template(),
    trace: ti.template(),
):
    """Steps 1-4 for robot ``r`` of world ``w`` at step ``t`` (one robot: the robot-parallel
    layout and large swarms): perceive, network, actuate, propose move."""
    sensing = is_sensor_step(C, t)
    g = w // C.n_trials
    orient(S, r)
    perceive(A, C, S, w, r, sensing, energy)
    if S.death[r] < 0:
        me = robot_values(C, w, r)
        mp = robot_partials(C, w, r)
        if sensing or C.every_step:
            evaluate(A, C, g, me, mp, t % 2)
        else:
            evaluate_held(A, C, g, me, mp, t % 2)
    act(A, C, S, w, r, t, trace)


@ti.func
def control_swarm(
    A: ti.template(),
    C: ti.template(),
    S: ti.template(),
    w: i32,
    t: i32,
    energy: ti.template(),
    trace: ti.template(),
):
    """Steps 1-4 for every robot of world ``w`` at step ``t`` (the WORLD layout): each robot
    perceives, the swarm's networks run side by side (:func:`evaluate_swarm`), and the robots
    actuate and propose their moves side by side (:func:`act_swarm`). The same as
    :func:`control` robot by robot: sensing reads the poses at the start of the step and the
    moves are only proposed."""
    sensing = is_sensor_step(C, t)
    g = w // C.n_trials
    orient_swarm(S)
    for r in range(C.n_robots):
        perceive(A, C, S, w, r, sensing, energy)
    if sensing or C.every_step:
        evaluate_swarm(A, C, S, g, w, t % 2)
    else:
        evaluate_swarm_held(A, C, S, g, w, t % 2)
    act_swarm(A, C, S, w, t, trace)


@ti.func
def finish_step(
    A: ti.template(),
    C: ti.template(),
    S: ti.template(),
    w: i32,
    t: i32,
    energy: ti.template(),
    trace: ti.template(),
):
    """Steps 6-9 of world ``w``, once every robot's move is decided: apply, station, energy
    (with the energy model), record; then the neighbour grid is rebuilt for the next step."""
    apply_moves(A, C, S, w)
    charged = -1
    if ti.static(energy):
        charged = update_station(A, C, S, w)
        update_energy(A, C, S, w, t, charged)
    record(A, C, S, w, t, charged, energy, trace)
    if ti.static(C.grid):
        build_grid(A, C, S, w)


@ti.func
def run_world(
    A: ti.template(),
    C: ti.template(),
    w: i32,
    t0: i32,
    t1: i32,
    local: ti.template(),
    energy: ti.template(),
    trace: ti.template(),
):
    """Steps ``t0 .. t1 - 1`` of world ``w`` on one thread (the WORLD layouts), starting it when
    ``t0 == 0``, otherwise continuing from the arrays. With ``local`` the thread keeps the
    world's state in its own variables from the first step to the last and stores it back at
    the end (:mod:`~swarmtai.kernels.state`; without it, WORLD_ARRAYS, every step reads and
    writes the arrays, for swarms larger than LOCAL_ROBOTS)."""
    S = ti.static(world_state(A, w, local=local))
    if t0 == 0:
        start(A, C, S, w, trace)
    elif ti.static(local):
        copy_state(S, ti.static(array_state(A, w)), C.n_robots)
    for t in range(t0, t1):
        if ti.static(local):
            control_swarm(A, C, S, w, t, energy, trace)
        else:
            for r in range(C.n_robots):
                control(A, C, S, w, r, t, energy, trace)
        if C.collision == STOP:
            for r in range(C.n_robots):
                collide(A, C, S, w, r)
        else:
            slide(A, C, S, w)
        finish_step(A, C, S, w, t, energy, trace)
        if ti.static(energy):
            if settled(C, S):  # every robot dead for good: the rest is known (exact)
                record_settled(A, C, S, w, t, t1, energy, trace)
                break
    if ti.static(local):
        copy_state(ti.static(array_state(A, w)), S, C.n_robots)
