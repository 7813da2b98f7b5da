"""The fused world kernel: every genome x trial x robot, all steps, in one launch.

Layout (STACK_NOTES.md): the outermost loop runs in parallel over worlds (world ``w`` is genome
``w // n_trials``, trial ``w % n_trials``); inside it, the time loop and the robots run serially.
Each world's slots are written by one thread only, so no atomics are used and results are
bit-identical for any thread count. Robot-robot sensing and collisions look only at robots in
neighbouring cells of a uniform grid rebuilt every step (one cell for small swarms), so large
swarms cost O(N) per robot-step instead of O(N^2).

Per step (DESIGN.md §2-4, mirrored by :mod:`swarmtai.sim.reference`):

1. sense: ray-cast proximity rings, count / station / energy / charging inputs;
2. network: nodes in topological order, recurrent links read the previous step (§5). Node
   values are flat: node ``i`` of robot ``r`` in world ``w`` has two slots, this step's and the
   previous step's, at ``(w * n_robots + r) * node_stride + 2 * i + parity`` (parity = step % 2);
3. act: ``vl = (2 o0 - 1) vmax``, ``vr = (2 o1 - 1) vmax``; ``o2 > 0.5`` stops both wheels;
4. move: exact arc proposal, then the deterministic collision rule;
5. energy (sharing): station claim/keep/release, drain, charge, death;
6. record: float64 accumulators, 5 s position samples, optional full trace.

All arrays are NumPy arrays passed as ``ti.types.ndarray``: a kernel is specialised on dtype and
ndim only, so new batch sizes and network sizes never recompile.
"""

import taichi as ti
from swarmtai.kernels.geometry import BIG, PI, TWO_PI, arc_move, ray_disc, ray_walls, squash

f32, f64, i32 = ti.f32, ti.f64, ti.i32
ND = ti.types.ndarray

# Slots of the float64 parameter vector (see swarmtai.sim.taichi_sim.pack_params).
(
    P_HALF,
    P_RADIUS,
    P_WHEEL_BASE,
    P_VMAX,
    P_DT,
    P_OBS_RANGE,
    P_ROB_RANGE,
    P_COUNT_RANGE,
    P_STA_RANGE,
    P_STA_RADIUS,
    P_EMAX,
    P_DRAIN_IDLE,
    P_DRAIN_MOTOR,
    P_CHARGE_RATE,
    P_CHARGE_TOL,
) = range(15)
N_PARAMS = 15

# Slots of the per-robot scratch array.
S_VL, S_VR, S_QX, S_QY, S_QTH, S_OLDX, S_OLDY, S_OK = range(8)
N_SCRATCH = 8

# Statistics slots (must match swarmtai.sim.result.STAT_NAMES).
ENERGY_SUM, ALIVE_STEPS, ALIVE_ENERGY, ALIVE_SPEED, ALIVE_DISTANCE = range(5)

SECTORS = 8
N_OUT = 3
OBS, ROB, STA = 0, 8, 16
COUNT, ENERGY, CHARGING = 16, 24, 25


@ti.func
def _ring(
    dist: ti.template(),
    rays: ti.template(),
    ray0: i32,
    n_rays: i32,
    c: f32,
    s: f32,
    px: f32,
    py: f32,
    rad: f32,
    cx: f32,
    cy: f32,
    r_sq: f32,
):
    """Lower the 8 sector distances ``dist`` (a local vector) by this ring's rays against the
    disc (c, sqrt(r_sq)). Rays start on the perimeter of the robot at (px, py), heading (c, s).

    Every ray is radial (its line passes through the robot's centre) and the 8 n rays of a ring
    are evenly spaced, ray k at ``(k + 1/2) 2 pi / (8 n) - pi / 8``. A disc of radius R whose
    centre is d > R + r away can therefore only be hit by rays within asin(R / d) of its
    bearing (and never from behind), so only those few rays are cast (with a 1e-3 rad margin;
    the ray test itself decides): the readings are exactly those of casting every ray.
    """
    dx = cx - px
    dy = cy - py
    d = ti.sqrt(dx * dx + dy * dy)
    big_r = ti.sqrt(r_sq)
    n_total = SECTORS * n_rays
    k_lo = 0
    k_hi = n_total - 1
    if d > big_r + rad + 1.0e-4:
        spacing = TWO_PI / ti.cast(n_total, f32)
        first = 0.5 * spacing - PI / SECTORS
        bearing = ti.atan2(c * dy - s * dx, c * dx + s * dy)
        window = ti.asin(ti.min(big_r / d, 1.0)) + 1.0e-3
        k_lo = ti.cast(ti.ceil((bearing - window - first) / spacing), i32)
        k_hi = ti.cast(ti.floor((bearing + window - first) / spacing), i32)
    for kk in range(k_lo, k_hi + 1):
        k = (kk % n_total + n_total) % n_total
        ca = rays[ray0 + k, 0]
        sa = rays[ray0 + k, 1]
        ux = c * ca - s * sa
        uy = s * ca + c * sa
        d_hit = ray_disc(px + rad * ux, py + rad * uy, ux, uy, cx, cy, r_sq)
        i = k // n_rays
        dist[i] = ti.min(dist[i], d_hit)


@ti.func
def _build_grid(
    pose: ti.template(),
    w: i32,
    n_robots: i32,
    grid_n: i32,
    cell_size: f32,
    half: f32,
    grid_start: ti.template(),
    grid_fill: ti.template(),
    grid_items: ti.template(),
    grid_cell: ti.template(),
):
    """Bin world ``w``'s robots into a grid_n x grid_n grid of cells at least as wide as the
    farthest interaction (2 r + robot range), by counting sort. A robot then only needs the
    robots of its own and the 8 neighbouring cells; with grid_n = 1 every robot is in one cell
    and the loops visit all pairs. Either way the results are the same."""
    n_cells = grid_n * grid_n
    for c in range(n_cells + 1):
        grid_start[w, c] = 0
    for r in range(n_robots):
        cx = ti.min(
            ti.max(ti.cast(ti.floor((pose[w, r, 0] + half) / cell_size), i32), 0), grid_n - 1
        )
        cy = ti.min(
            ti.max(ti.cast(ti.floor((pose[w, r, 1] + half) / cell_size), i32), 0), grid_n - 1
        )
        cell = cx * grid_n + cy
        grid_cell[w, r] = cell
        grid_start[w, cell + 1] = grid_start[w, cell + 1] + 1
    for c in range(n_cells):
        grid_start[w, c + 1] = grid_start[w, c + 1] + grid_start[w, c]
        grid_fill[w, c] = grid_start[w, c]
    for r in range(n_robots):
        cell = grid_cell[w, r]
        grid_items[w, grid_fill[w, cell]] = r
        grid_fill[w, cell] = grid_fill[w, cell] + 1


@ti.kernel
def run_worlds(
    sharing: ti.template(),
    trace: ti.template(),
    n_worlds: i32,
    n_trials: i32,
    n_robots: i32,
    n_inputs: i32,
    n_steps: i32,
    sample_every: i32,
    n_obs_rays: i32,
    n_rob_rays: i32,
    n_sta_rays: i32,
    params: ND(dtype=f64, ndim=1),
    rays: ND(dtype=f32, ndim=2),
    init_pose: ND(dtype=f32, ndim=3),
    eval_start: ND(dtype=i32, ndim=1),
    order: ND(dtype=i32, ndim=1),
    bias: ND(dtype=f32, ndim=1),
    act: ND(dtype=i32, ndim=1),
    conn_start: ND(dtype=i32, ndim=1),
    conn_code: ND(dtype=i32, ndim=1),
    conn_w: ND(dtype=f32, ndim=1),
    pose: ND(dtype=f32, ndim=3),
    energy: ND(dtype=f64, ndim=2),
    death: ND(dtype=i32, ndim=2),
    values: ND(dtype=f32, ndim=1),
    node_stride: i32,
    scratch: ND(dtype=f32, ndim=3),
    grid_n: i32,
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
    """Simulate ``n_worlds`` worlds for ``n_steps`` steps (see the module docstring)."""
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
    vmax64 = ti.cast(vmax, f64)  # the float32 vmax the wheel speeds were computed with
    tol_sq = ti.cast(params[P_CHARGE_TOL] * params[P_CHARGE_TOL], f32)
    rad_sq = rad * rad
    two_r_sq = 4.0 * rad * rad
    sta_sq = sta_radius * sta_radius
    limit = half - rad
    obs_reach_sq = (2.0 * rad + obs_range) * (2.0 * rad + obs_range)
    rob_reach_sq = (2.0 * rad + rob_range) * (2.0 * rad + rob_range)
    sta_reach = rad + sta_range + sta_radius
    count_sq = count_range * count_range
    cell_size = 2.0 * half / ti.cast(grid_n, f32)
    rob_ray0 = SECTORS * n_obs_rays
    sta_ray0 = rob_ray0 + SECTORS * n_rob_rays

    # small blocks of worlds per task balance the threads when worlds are few (a few hundred)
    ti.loop_config(block_dim=8)
    for w in range(n_worlds):
        g = w // n_trials
        trial = w % n_trials
        e0 = eval_start[g]
        e1 = eval_start[g + 1]
        # ---- start state
        for r in range(n_robots):
            for k in ti.static(range(3)):
                pose[w, r, k] = init_pose[trial, r, k]
            energy[w, r] = emax
            death[w, r] = -1
            for i in range(node_stride):
                values[(w * n_robots + r) * node_stride + i] = 0.0
            if ti.static(trace):
                for k in ti.static(range(3)):
                    tr_pose[w, 0, r, k] = pose[w, r, k]
                tr_energy[w, 0, r] = emax
        for k in ti.static(range(5)):
            stats[w, k] = 0.0
        energy_sum = ti.cast(0.0, f64)
        alive_steps = ti.cast(0.0, f64)
        alive_energy = ti.cast(0.0, f64)
        alive_speed = ti.cast(0.0, f64)
        alive_dist = ti.cast(0.0, f64)
        owner = -1
        anchor_x = ti.cast(0.0, f32)
        anchor_y = ti.cast(0.0, f32)

        for t in range(n_steps):
            cur = t % 2
            if grid_n > 1 or t == 0:  # with one cell the list never changes
                _build_grid(
                    pose,
                    w,
                    n_robots,
                    grid_n,
                    cell_size,
                    half,
                    grid_start,
                    grid_fill,
                    grid_items,
                    grid_cell,
                )
            # ---- 1-3: sense, think, act (from the poses at the start of the step)
            for r in range(n_robots):
                px = pose[w, r, 0]
                py = pose[w, r, 1]
                th = pose[w, r, 2]
                scratch[w, r, S_OLDX] = px
                scratch[w, r, S_OLDY] = py
                vl = ti.cast(0.0, f32)
                vr = ti.cast(0.0, f32)
                if death[w, r] < 0:
                    c = ti.cos(th)
                    s = ti.sin(th)
                    obs = ti.Vector([obs_range] * SECTORS, dt=f32)
                    rob = ti.Vector([rob_range] * SECTORS, dt=f32)
                    # walls, only when one is within the obstacle sensor's reach
                    if half - ti.abs(px) < rad + obs_range or half - ti.abs(py) < rad + obs_range:
                        for k in range(SECTORS * n_obs_rays):
                            ux = c * rays[k, 0] - s * rays[k, 1]
                            uy = s * rays[k, 0] + c * rays[k, 1]
                            d = ray_walls(px + rad * ux, py + rad * uy, ux, uy, half)
                            i = k // n_obs_rays
                            obs[i] = ti.min(obs[i], d)
                    near = 0
                    cell = grid_cell[w, r]
                    gx = cell // grid_n
                    gy = cell % grid_n
                    for cx in range(ti.max(gx - 1, 0), ti.min(gx + 1, grid_n - 1) + 1):
                        for cy in range(ti.max(gy - 1, 0), ti.min(gy + 1, grid_n - 1) + 1):
                            nb = cx * grid_n + cy
                            for q in range(grid_start[w, nb], grid_start[w, nb + 1]):
                                j = grid_items[w, q]
                                if j != r:
                                    qx = pose[w, j, 0]
                                    qy = pose[w, j, 1]
                                    d_sq = (qx - px) * (qx - px) + (qy - py) * (qy - py)
                                    if d_sq < count_sq:
                                        near += 1
                                    if d_sq < obs_reach_sq:
                                        _ring(
                                            obs,
                                            rays,
                                            0,
                                            n_obs_rays,
                                            c,
                                            s,
                                            px,
                                            py,
                                            rad,
                                            qx,
                                            qy,
                                            rad_sq,
                                        )
                                    if d_sq < rob_reach_sq:
                                        _ring(
                                            rob,
                                            rays,
                                            rob_ray0,
                                            n_rob_rays,
                                            c,
                                            s,
                                            px,
                                            py,
                                            rad,
                                            qx,
                                            qy,
                                            rad_sq,
                                        )
                    # distances -> readings 2 d / range - 1 (DESIGN.md §2)
                    base = (w * n_robots + r) * node_stride
                    me = base + cur  # slot of node i in this step: me + 2 i
                    for k in ti.static(range(SECTORS)):
                        values[me + 2 * (OBS + k)] = 2.0 * obs[k] / obs_range - 1.0
                        values[me + 2 * (ROB + k)] = 2.0 * rob[k] / rob_range - 1.0
                    if ti.static(sharing):
                        sta = ti.Vector([sta_range] * SECTORS, dt=f32)
                        if px * px + py * py < sta_reach * sta_reach:
                            _ring(
                                sta, rays, sta_ray0, n_sta_rays, c, s, px, py, rad, 0.0, 0.0, sta_sq
                            )
                        for k in ti.static(range(SECTORS)):
                            values[me + 2 * (STA + k)] = 2.0 * sta[k] / sta_range - 1.0
                        values[me + 2 * ENERGY] = ti.cast(2.0 * energy[w, r] / emax - 1.0, f32)
                        values[me + 2 * CHARGING] = 1.0 if owner == r else -1.0
                    else:
                        values[me + 2 * COUNT] = (
                            2.0 * ti.cast(near, f32) / ti.cast(n_robots - 1, f32) - 1.0
                        )
                    # network (§5): topological order; a link's code is 2 * src + recurrent, so
                    # it reads slot base + code ^ cur: this step's value, or the previous one's
                    for e in range(e0, e1):
                        total = bias[e]
                        for q in range(conn_start[e], conn_start[e + 1]):
                            total = total + conn_w[q] * values[base + (conn_code[q] ^ cur)]
                        values[me + 2 * order[e]] = squash(act[e], total)
                    # actuators (§3.1)
                    o0 = values[me + 2 * n_inputs]
                    o1 = values[me + 2 * (n_inputs + 1)]
                    o2 = values[me + 2 * (n_inputs + 2)]
                    if o2 <= 0.5:
                        vl = (2.0 * o0 - 1.0) * vmax
                        vr = (2.0 * o1 - 1.0) * vmax
                    if ti.static(trace):
                        for i in range(n_inputs):
                            tr_in[w, t, r, i] = values[me + 2 * i]
                        for i in ti.static(range(N_OUT)):
                            tr_out[w, t, r, i] = values[me + 2 * (n_inputs + i)]
                qx, qy, qth = arc_move(px, py, th, vl, vr, wheel_base, dt)
                scratch[w, r, S_VL] = vl
                scratch[w, r, S_VR] = vr
                scratch[w, r, S_QX] = qx
                scratch[w, r, S_QY] = qy
                scratch[w, r, S_QTH] = qth
            # ---- 4: deterministic collision rule (DESIGN.md §2)
            for r in range(n_robots):
                qx = scratch[w, r, S_QX]
                qy = scratch[w, r, S_QY]
                ok = 1
                if ti.abs(qx) > limit or ti.abs(qy) > limit:
                    ok = 0
                cell = grid_cell[w, r]
                gx = cell // grid_n
                gy = cell % grid_n
                for cx in range(ti.max(gx - 1, 0), ti.min(gx + 1, grid_n - 1) + 1):
                    for cy in range(ti.max(gy - 1, 0), ti.min(gy + 1, grid_n - 1) + 1):
                        nb = cx * grid_n + cy
                        for q in range(grid_start[w, nb], grid_start[w, nb + 1]):
                            j = grid_items[w, q]
                            if j != r and ok == 1:
                                ax = qx - pose[w, j, 0]
                                ay = qy - pose[w, j, 1]
                                bx = qx - scratch[w, j, S_QX]
                                by = qy - scratch[w, j, S_QY]
                                if ax * ax + ay * ay < two_r_sq or bx * bx + by * by < two_r_sq:
                                    ok = 0
                scratch[w, r, S_OK] = ti.cast(ok, f32)
            for r in range(n_robots):
                if scratch[w, r, S_OK] > 0.5:
                    pose[w, r, 0] = scratch[w, r, S_QX]
                    pose[w, r, 1] = scratch[w, r, S_QY]
                pose[w, r, 2] = scratch[w, r, S_QTH]
            # ---- 5: station, charging, drain, death (§4.1)
            if ti.static(sharing):
                released = -1
                if owner >= 0:
                    ox = pose[w, owner, 0]
                    oy = pose[w, owner, 1]
                    on_station = ox * ox + oy * oy <= sta_sq
                    still = (ox - anchor_x) * (ox - anchor_x) + (oy - anchor_y) * (
                        oy - anchor_y
                    ) <= tol_sq
                    if not (death[w, owner] < 0 and on_station and still):
                        released = owner
                        owner = -1
                if owner < 0:
                    for r in range(n_robots):
                        if owner < 0 and r != released and death[w, r] < 0:
                            x = pose[w, r, 0]
                            y = pose[w, r, 1]
                            mx = x - scratch[w, r, S_OLDX]
                            my = y - scratch[w, r, S_OLDY]
                            if mx * mx + my * my < tol_sq and x * x + y * y <= sta_sq:
                                owner = r
                                anchor_x = x
                                anchor_y = y
                n_alive = 0
                step_energy = ti.cast(0.0, f64)
                step_speed = ti.cast(0.0, f64)
                step_dist = ti.cast(0.0, f64)
                for r in range(n_robots):
                    if death[w, r] < 0:
                        vl64 = ti.cast(scratch[w, r, S_VL], f64)
                        vr64 = ti.cast(scratch[w, r, S_VR], f64)
                        spent = (
                            drain_idle
                            + drain_motor * (ti.abs(vl64) + ti.abs(vr64)) / (2.0 * vmax64)
                        ) * dt64
                        e_new = energy[w, r] - spent
                        if owner == r:
                            e_new = e_new + charge_gain
                        e_new = ti.min(e_new, emax)
                        if e_new <= 0.0:
                            e_new = 0.0
                            death[w, r] = t + 1
                            if owner == r:
                                owner = -1
                        else:
                            n_alive += 1
                            x = ti.cast(pose[w, r, 0], f64)
                            y = ti.cast(pose[w, r, 1], f64)
                            step_energy = step_energy + e_new
                            step_speed = step_speed + ti.abs(0.5 * (vl64 + vr64)) / vmax64
                            step_dist = step_dist + ti.sqrt(x * x + y * y)
                        energy[w, r] = e_new
                # ---- 6: statistics (Eq. 6-8); dead robots hold 0 energy
                energy_sum = energy_sum + step_energy
                if n_alive > 0:
                    inv = 1.0 / ti.cast(n_alive, f64)
                    alive_steps = alive_steps + 1.0
                    alive_energy = alive_energy + step_energy * inv
                    alive_speed = alive_speed + step_speed * inv
                    alive_dist = alive_dist + step_dist * inv
            if (t + 1) % sample_every == 0:
                i_s = (t + 1) // sample_every - 1
                for r in range(n_robots):
                    samples[w, i_s, r, 0] = pose[w, r, 0]
                    samples[w, i_s, r, 1] = pose[w, r, 1]
            if ti.static(trace):
                for r in range(n_robots):
                    for k in ti.static(range(3)):
                        tr_pose[w, t + 1, r, k] = pose[w, r, k]
                    tr_energy[w, t + 1, r] = energy[w, r]
                    tr_charge[w, t, r] = ti.cast(1 if owner == r else 0, ti.i8)
        stats[w, ENERGY_SUM] = energy_sum
        stats[w, ALIVE_STEPS] = alive_steps
        stats[w, ALIVE_ENERGY] = alive_energy
        stats[w, ALIVE_SPEED] = alive_speed
        stats[w, ALIVE_DISTANCE] = alive_dist


__all__ = ["BIG", "N_PARAMS", "N_SCRATCH", "run_worlds"]
