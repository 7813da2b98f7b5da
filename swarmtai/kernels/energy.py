"""Step 8, energy (paper §4.1; docs/model.md, Energy and the charging station): drain, charge,
death and revival, in float64.
"""

import taichi as ti

from swarmtai.kernels.constants import CHARGE_FIRST, NEAREST
from swarmtai.kernels.network import freeze
from swarmtai.kernels.state import ALIVE, W_OWNER

f64, i32 = ti.f64, ti.i32


@ti.func
def update_energy(
    A: ti.template(), C: ti.template(), S: ti.template(), w: i32, t: i32, charged: i32
):
    """Step 8, energy (§4.1), in float64. A living robot drains ``drain_idle`` plus
    ``drain_motor`` times its mean absolute wheel speed over vmax, per second; the robot the
    station ``charged`` gains ``charge_rate`` per second. ``charge-first`` (the original: the
    station acts before the robots): the charge, capped at E_max, then the drain of a robot
    whose energy is above 0; ``together``: ``min(E_max, E - drain + charge)``. A robot at 0 dies
    at step t + 1 (its network state frozen, :func:`freeze`); a dead robot lifted above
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
                    freeze(A, C, w, r, t)
            elif S.death[r] >= 0:
                S.death[r] = ALIVE
            S.energy[r] = e_new


@ti.func
def settled(C: ti.template(), S: ti.template()) -> i32:
    """1 if nothing can change any more in this world (with the energy model): every robot is
    dead, the station holds none, and none can be selected again (``revive`` off, the ``still``
    rule, which selects only the living, or no robot within the charging distance). From then
    on a step moves nothing (the dead propose to stay), charges nothing and adds 0 to every
    statistic, so the remaining steps are known without running them
    (:func:`~swarmtai.kernels.record.record_settled`)."""
    quiet = 1 if ti.cast(S.world[W_OWNER], i32) < 0 else 0
    for r in range(C.n_robots):
        if S.death[r] < 0:
            quiet = 0
        elif C.revive != 0 and C.charge_select == NEAREST:
            if S.x[r] * S.x[r] + S.y[r] * S.y[r] <= C.charge_distance_sq:
                quiet = 0
    return quiet
