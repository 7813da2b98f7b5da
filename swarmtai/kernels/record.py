"""Step 9, record: the float64 statistics of F_s, b_simple and b_extra (paper Eq. 6-8), the 5 s
position samples of aggregation's behaviours (Eq. 2-5) and, when asked for, the full trace.
"""

import taichi as ti

from swarmtai.kernels.state import ALIVE
from swarmtai.sim.layout import POSE
from swarmtai.sim.result import (
    ALIVE_DISTANCE,
    ALIVE_ENERGY,
    ALIVE_SPEED,
    ALIVE_STEPS,
    ENERGY_SUM,
)

f64, i32 = ti.f64, ti.i32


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

    The float64 sums over the robots run in robot order. Their loop has an exit that is never
    taken (no death step is below ALIVE) but that the compiler cannot rule out, so it does not
    vectorise the loop: a vectorised sum adds in another order, and float addition is not
    associative, so the last bits would depend on whether the state lives in the thread's
    variables or in the arrays, and the layouts must agree bit for bit (remove the exit and
    tests/sim/test_layouts.py fails on the sharing statistics)."""
    if ti.static(energy):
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
    record_state(A, C, S, w, t, charged, trace)


@ti.func
def record_state(
    A: ti.template(),
    C: ti.template(),
    S: ti.template(),
    w: i32,
    t: i32,
    charged: i32,
    trace: ti.template(),
):
    """The state after step ``t``: every ``sample_every`` steps the positions, and with
    ``trace`` the poses, energies and which robot the station ``charged``."""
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
def record_settled(
    A: ti.template(),
    C: ti.template(),
    S: ti.template(),
    w: i32,
    t: i32,
    t1: i32,
    trace: ti.template(),
):
    """Record steps ``t + 1 .. t1 - 1`` of a world that :func:`~swarmtai.kernels.energy.settled`
    after step ``t``, as :func:`record` would: the same positions at every sample, and with
    ``trace`` the same poses and energies (0) and no charge; the statistics add nothing, and
    the inputs and outputs of the dead stay unwritten (NaN)."""
    for s in range(t + 1, t1):
        record_state(A, C, S, w, s, -1, trace)
