"""Step 1, sense (paper §3.1, §4.1; docs/model.md, Sensors): a robot's readings, written into
its input slots on every ``sensor_period``-th step (the original's 5 Hz sensors); in between every
input holds its last reading (:func:`~swarmtai.kernels.network.set_input` writes both slots).
"""

import taichi as ti

import swarmtai.world.layout as layout
from swarmtai.kernels.constants import INPUT_SELECTED
from swarmtai.kernels.geometry import cos_sin, ray_walls
from swarmtai.kernels.grid import cell_robot, cell_robots, neighbour_cells
from swarmtai.kernels.network import robot_values, set_input
from swarmtai.kernels.rings import cast_ring
from swarmtai.kernels.state import LOCAL_ROBOTS, W_CHARGED, W_OWNER, lanes
from swarmtai.world.layout import CHARGING, COUNT, ENERGY, OBSTACLE, ROBOT, SECTORS, STATION

f32, i32 = ti.f32, ti.i32

scaled_reading = ti.func(layout.scaled_reading)
reading_scale = ti.func(layout.reading_scale)


@ti.func
def reading(value, full):
    """:func:`swarmtai.world.layout.reading`, composed from the same two functions (as a
    ``ti.func`` of its own: Taichi warns when a ``ti.func`` calls plain Python functions)."""
    return scaled_reading(value, reading_scale(full))


@ti.func
def is_sensor_step(C: ti.template(), t: i32) -> i32:
    """Whether step ``t`` is a sensor update (every ``sensor_period``-th step, 5 Hz by default)."""
    return 1 if t % C.sensor_period == 0 else 0


@ti.func
def perceive(
    A: ti.template(),
    C: ti.template(),
    S: ti.template(),
    w: i32,
    r: i32,
    sensing: i32,
    energy: ti.template(),
):
    """Step 1 for robot ``r``: if it lives and the step is a sensor update (``sensing``), its
    readings, from the poses at the start of the step and its heading's cos and sin
    (:func:`orient` or :func:`orient_swarm` first)."""
    if S.death[r] < 0 and sensing:
        sense(A, C, S, w, r, S.x[r], S.y[r], S.cos[r], S.sin[r], robot_values(C, w, r), energy)


@ti.func
def orient(S: ti.template(), r: i32):
    """Robot ``r``'s heading's cos and sin into ``S.cos``, ``S.sin``: the step's one
    trigonometry (sensing and the move use them)."""
    c, s = cos_sin(S.th[r])
    S.cos[r] = c
    S.sin[r] = s


@ti.func
def orient_swarm(S: ti.template()):
    """:func:`orient` for all LOCAL_ROBOTS lanes of a thread-local state at once (one vector
    :func:`~swarmtai.kernels.geometry.cos_sin`; each lane as :func:`orient` computes it)."""
    c, s = cos_sin(lanes(S.th))
    for r in ti.static(range(LOCAL_ROBOTS)):
        S.cos[r] = c[r]
        S.sin[r] = s[r]


@ti.func
def sense(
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
    energy: ti.template(),
):
    """Sense (paper §3.1, §4.1): write robot ``r``'s readings into its input slots (``me``:
    :func:`robot_values`): ray-cast obstacle and robot rings, then the count sensor
    (aggregation) or, with the energy model, the station ring, energy and charging flag; a ring
    reads ``2 d / range - 1``. The station ring's rays start ``station_ray_start`` from the robot's
    centre and see only the station, which nothing occludes (the original's
    ``setChargingStationSensor``); within ``station_inside_sq`` of the station's centre every such
    ray starts inside it and reads 0, so none is cast (the readings are the same:
    :data:`~swarmtai.kernels.constants.INSIDE_MARGIN`). The charging flag is +1 while the
    station holds the robot (``charging_input = selected``, the original's ``isCharging``) or if
    the last station step charged it (``charged``)."""
    obstacle_distance = ti.Vector([C.obstacle_range] * SECTORS, dt=f32)
    robot_distance = ti.Vector([C.robot_range] * SECTORS, dt=f32)
    # walls, only when one is within the obstacle sensor's reach
    reach = C.rad + C.obstacle_range
    if C.half - ti.abs(px) < reach or C.half - ti.abs(py) < reach:
        for i in ti.static(range(SECTORS)):
            for j in range(C.n_obstacle_rays):
                k = i * C.n_obstacle_rays + j
                ux = c * A.rays[k, 0] - s * A.rays[k, 1]
                uy = s * A.rays[k, 0] + c * A.rays[k, 1]
                d = ray_walls(px + C.rad * ux, py + C.rad * uy, ux, uy, C.half)
                obstacle_distance[i] = ti.min(obstacle_distance[i], d)
    near = 0
    x0, x1, y0, y1 = neighbour_cells(A, C, w, r)
    for cx in range(x0, x1 + 1):
        for cy in range(y0, y1 + 1):
            q0, q1 = cell_robots(A, C, w, cx, cy)
            for q in range(q0, q1):
                j = cell_robot(A, C, w, q)
                if j != r:
                    qx = S.x[j]
                    qy = S.y[j]
                    d_sq = (qx - px) * (qx - px) + (qy - py) * (qy - py)
                    if d_sq < C.count_sq:
                        near += 1
                    if d_sq < C.obstacle_reach_sq:
                        cast_ring(
                            obstacle_distance, A.rays, C.obstacle_ring, c, s, px, py, C.rad, qx, qy
                        )
                    if d_sq < C.robot_reach_sq:
                        cast_ring(robot_distance, A.rays, C.robot_ring, c, s, px, py, C.rad, qx, qy)
    for k in ti.static(range(SECTORS)):
        set_input(A, C, me, OBSTACLE + k, scaled_reading(obstacle_distance[k], C.obstacle_scale))
        set_input(A, C, me, ROBOT + k, scaled_reading(robot_distance[k], C.robot_scale))
    if ti.static(energy):
        station_distance = ti.Vector([C.station_range] * SECTORS, dt=f32)
        p_sq = px * px + py * py
        if p_sq < C.station_inside_sq:  # every ray starts inside the station: every sector reads 0
            station_distance = ti.Vector([0.0] * SECTORS, dt=f32)
        elif p_sq < C.station_reach * C.station_reach:
            cast_ring(
                station_distance,
                A.rays,
                C.station_ring,
                c,
                s,
                px,
                py,
                C.station_ray_start,
                0.0,
                0.0,
            )
        for k in ti.static(range(SECTORS)):
            set_input(A, C, me, STATION + k, scaled_reading(station_distance[k], C.station_scale))
        set_input(A, C, me, ENERGY, ti.cast(scaled_reading(S.energy[r], C.energy_scale), f32))
        flag = W_OWNER if C.charging_input == INPUT_SELECTED else W_CHARGED
        charging = ti.cast(S.world[flag], i32) == r
        set_input(A, C, me, CHARGING, 1.0 if charging else -1.0)
    else:
        set_input(A, C, me, COUNT, reading(ti.cast(near, f32), ti.cast(C.n_robots - 1, f32)))
