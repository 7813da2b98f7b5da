"""Step 5, collide (docs/model.md, Collisions): the simultaneous stop rule (:func:`collide`) or
the sequential slide rule (:func:`slide`, the original's Simbad response at its mean factors).
"""

import taichi as ti

from swarmtai.kernels.grid import cell_robot, cell_robots, neighbour_cells

f32, i32 = ti.f32, ti.i32


@ti.func
def collide(A: ti.template(), C: ti.template(), S: ti.template(), w: i32, r: i32):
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
        x0, x1, y0, y1 = neighbour_cells(A, C, w, r)
        for cx in range(x0, x1 + 1):
            for cy in range(y0, y1 + 1):
                q0, q1 = cell_robots(A, C, w, cx, cy)
                for q in range(q0, q1):
                    j = cell_robot(A, C, w, q)
                    if j != r and ok == 1:
                        ax = qx - S.x[j]
                        ay = qy - S.y[j]
                        bx = qx - S.qx[j]
                        by = qy - S.qy[j]
                        if ax * ax + ay * ay < C.two_r_sq or bx * bx + by * by < C.two_r_sq:
                            ok = 0
    S.ok[r] = ti.cast(ok, f32)


@ti.func
def placed(S: ti.template(), j: i32, r: i32):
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
def free(
    A: ti.template(), C: ti.template(), S: ti.template(), w: i32, r: i32, qx: f32, qy: f32
) -> i32:
    """What robot ``r`` at (qx, qy) would overlap: -2 a wall, else the lowest-index robot (where
    :func:`placed` has it), -1 nothing."""
    hit = -1
    if ti.abs(qx) > C.limit or ti.abs(qy) > C.limit:
        hit = -2
    x0, x1, y0, y1 = neighbour_cells(A, C, w, r)
    for cx in range(x0, x1 + 1):
        for cy in range(y0, y1 + 1):
            q0, q1 = cell_robots(A, C, w, cx, cy)
            for q in range(q0, q1):
                j = cell_robot(A, C, w, q)
                if j != r and hit != -2 and (hit == -1 or j < hit):
                    jx, jy = placed(S, j, r)
                    if (qx - jx) * (qx - jx) + (qy - jy) * (qy - jy) < C.two_r_sq:
                        hit = j
    return hit


@ti.func
def slide(A: ti.template(), C: ti.template(), S: ti.template(), w: i32):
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
        hit = free(A, C, S, w, r, qx, qy)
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
                jx, jy = placed(S, hit, r)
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
            if free(A, C, S, w, r, qx, qy) != -1:
                ok = 0
        if ok == 0:
            qx = px
            qy = py
        S.qx[r] = qx
        S.qy[r] = qy
        S.ok[r] = ti.cast(ok, f32)
