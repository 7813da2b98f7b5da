"""Step 7, station (paper §4.1; the original's ``StaticPointOfCharge``; docs/model.md, Energy
and the charging station): the held robot is released or kept, a free station selects one, and
the held robot is charged once its delay has passed.
"""

import taichi as ti

from swarmtai.kernels.constants import FAR_SQ, NEAREST
from swarmtai.kernels.state import W_ANCHOR_X, W_ANCHOR_Y, W_CHARGED, W_OWNER, W_PERMANENCE

f32, f64, i32 = ti.f32, ti.f64, ti.i32


@ti.func
def update_station(A: ti.template(), C: ti.template(), S: ti.template(), w: i32) -> i32:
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
        in_zone = ox * ox + oy * oy <= C.charge_distance_sq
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
                if (
                    (C.revive != 0 or S.death[r] < 0)
                    and d_sq <= C.charge_distance_sq
                    and d_sq < nearest
                ):
                    owner = r
                    nearest = d_sq
            elif owner < 0 and r != released and S.death[r] < 0:
                mx = x - S.oldx[r]
                my = y - S.oldy[r]
                if mx * mx + my * my < C.tol_sq and d_sq <= C.charge_distance_sq:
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
