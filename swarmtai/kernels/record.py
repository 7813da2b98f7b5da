"""Step 9, record: the float64 statistics of F_s, b_simple and b_extra (paper Eq. 6-8), the 5 s
position samples of aggregation's behaviours (Eq. 2-5), the sampled sensor-effector states of
the generic behaviour measures (swarmtai.world.states) and, when asked for, the full trace.
"""

import taichi as ti

import swarmtai.world.states as st
from swarmtai.kernels.constants import STATE_KEYS, STATE_WINDOWS
from swarmtai.kernels.network import robot_values, value
from swarmtai.world.layout import AGGREGATION, POSE, SHARING, STOP_THRESHOLD
from swarmtai.world.result import (
    ALIVE_DISTANCE,
    ALIVE_ENERGY,
    ALIVE_SPEED,
    ALIVE_STEPS,
    ENERGY_SUM,
)

f32, f64, i32, i64 = ti.f32, ti.f64, ti.i32, ti.i64

STATE_LAYOUT = {
    energy: (
        st.rings(spec),
        st.singles(spec),
        tuple(float(x) for x in st.dead_vector(spec)),
        4 * len(st.rings(spec)),
        len(st.singles(spec)),
    )
    for energy, spec in ((False, AGGREGATION), (True, SHARING))
}
"""Per world (energy model off, on): the first inputs of its sector rings, its single inputs,
its dead vector (swarmtai.world.states), its quadrant values and single values: constants the
record step unrolls over."""


@ti.func
def record(
    A: ti.template(),
    C: ti.template(),
    S: ti.template(),
    w: i32,
    t: i32,
    charged: i32,
    energy: ti.template(),
    trace: ti.template(),
):
    """Step 9, record: (with the energy model) the step's float64 statistics of F_s, b_simple and
    b_extra (Eq. 6-8: the energy sum with dead robots at 0; over the living robots, when there are
    any, the mean energy, speed and distance to the station); every ``sample_every`` steps the
    positions (aggregation's behaviours, Eq. 2-5); with ``trace`` the full state.

    The float64 sums over the robots run in robot order: without fast-math the compiler may not
    reorder them (swarmtai.sim.backend), so both layouts and both state stores add alike
    (tests/sim/test_layouts.py)."""
    if ti.static(energy):
        n_alive = 0
        step_energy = ti.cast(0.0, f64)
        step_speed = ti.cast(0.0, f64)
        step_dist = ti.cast(0.0, f64)
        for r in range(C.n_robots):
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
    record_state(A, C, S, w, t, charged, energy, trace)


@ti.func
def record_state(
    A: ti.template(),
    C: ti.template(),
    S: ti.template(),
    w: i32,
    t: i32,
    charged: i32,
    energy: ti.template(),
    trace: ti.template(),
):
    """The state after step ``t``: every ``sample_every`` steps the positions, every
    ``state_every`` steps the sensor-effector states (:func:`record_states`), and with
    ``trace`` the poses, energies and which robot the station ``charged``."""
    if ti.static(C.states):
        if (t + 1) % C.state_every == 0:
            record_states(A, C, S, w, (t + 1) // C.state_every - 1, t % 2, energy)
    if (t + 1) % C.sample_every == 0:
        i_s = (t + 1) // C.sample_every - 1
        for r in range(C.n_robots):
            A.samples[w, i_s, r, 0] = S.x[r]
            A.samples[w, i_s, r, 1] = S.y[r]
    if ti.static(trace):
        for r in range(C.n_robots):
            for k in ti.static(range(POSE)):
                A.trace_pose[w, t + 1, r, k] = S[k][r]
            A.trace_energy[w, t + 1, r] = S.energy[r]
            A.trace_charging[w, t, r] = ti.cast(1 if charged == r else 0, ti.i8)


@ti.func
def record_settled(
    A: ti.template(),
    C: ti.template(),
    S: ti.template(),
    w: i32,
    t: i32,
    t1: i32,
    energy: ti.template(),
    trace: ti.template(),
):
    """Record steps ``t + 1 .. t1 - 1`` of a world that :func:`~swarmtai.kernels.energy.settled`
    after step ``t``, as :func:`record` would: the same positions at every sample, and with
    ``trace`` the same poses and energies (0) and no charge; the statistics add nothing, and
    the inputs and outputs of the dead stay unwritten (NaN)."""
    for s in range(t + 1, t1):
        record_state(A, C, S, w, s, -1, energy, trace)


@ti.func
def record_states(
    A: ti.template(),
    C: ti.template(),
    S: ti.template(),
    w: i32,
    i: i32,
    cur: i32,
    energy: ti.template(),
):
    """Sample ``i`` of the robots' sensor-effector states (swarmtai.world.states, after Gomes &
    Christensen 2013): each robot's vector from the inputs its network read this step and the
    outputs it gave (parity ``cur``), the dead vector for a dead robot; with STATE_KEYS its key
    (the levels of the values, ``#{cuts <= v}``, as the digits of a base-``bins`` number; -1 if
    dead), with STATE_WINDOWS the vector added to its window's sum, robot by robot."""
    rings, singles, dead, n_q, n_1 = ti.static(STATE_LAYOUT[energy])
    window = i // C.state_per_window
    for r in range(C.n_robots):
        me = robot_values(C, w, r)
        alive = S.death[r] < 0
        key = ti.cast(0, i64)
        weight = ti.cast(1, i64)
        for j in ti.static(range(len(dead))):
            v = ti.cast(0.0, f32)
            if ti.static(j < n_q):
                first = ti.static(rings[j // 4])
                quadrant = ti.static(st.QUADRANTS[j % 4])
                a = value(A, me + 2 * (first + quadrant[0]) * C.lanes)
                b = value(A, me + 2 * (first + quadrant[1]) * C.lanes)
                c = value(A, me + 2 * (first + quadrant[2]) * C.lanes)
                v = ti.min(ti.min(a, b), c)
            elif ti.static(j < n_q + n_1):
                v = value(A, me + 2 * singles[j - n_q] * C.lanes)
            else:  # left wheel, right wheel, stop flag
                stop = value(A, me + (2 * (C.n_inputs + 2) + cur) * C.lanes) > STOP_THRESHOLD
                if ti.static(j == n_q + n_1 + 2):
                    v = ti.select(stop, 1.0, -1.0)
                else:
                    o = ti.static(j - n_q - n_1)
                    wheel = 2.0 * value(A, me + (2 * (C.n_inputs + o) + cur) * C.lanes) - 1.0
                    v = ti.select(stop, 0.0, wheel)
            if not alive:
                v = dead[j]
            if ti.static(C.states & STATE_KEYS):
                level = 0
                for k in range(C.state_bins - 1):
                    if ti.cast(v, f64) >= A.state_cuts[k]:
                        level += 1
                key = key + level * weight
                weight = weight * C.state_bins
            if ti.static(C.states & STATE_WINDOWS):
                A.state_windows[w, window, j] = A.state_windows[w, window, j] + ti.cast(v, f64)
        if ti.static(C.states & STATE_KEYS):
            A.state_keys[w, i, r] = ti.select(alive, key, ti.cast(-1, i64))
