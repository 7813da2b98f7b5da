"""The neighbour grid: a world's robots binned into cells at least as wide as the farthest
robot-robot interaction, so that sensing and collisions only look at neighbouring cells.

Swarms smaller than ``swarmtai.sim.taichi_sim.GRID_FROM`` use no grid (the kernel's
compile-time ``grid`` flag is off): every pair in index order, without the cell arithmetic (two
integer divisions per lookup) or the list loads (docs/performance.md). The results are the same
either way (tests/sim/test_scaling.py compares a grid against one cell).
"""

import taichi as ti

i32 = ti.i32


@ti.func
def build_grid(A: ti.template(), C: ti.template(), S: ti.template(), w: i32):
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
def neighbour_cells(A: ti.template(), C: ti.template(), w: i32, r: i32):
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
def cell_robots(A: ti.template(), C: ti.template(), w: i32, cx: i32, cy: i32):
    """(q0, q1): the range of cell (cx, cy)'s entries in the grid's robot list; without the grid
    every robot, in index order."""
    q0, q1 = 0, C.n_robots
    if ti.static(C.grid):
        cell = cx * C.grid_n + cy
        q0, q1 = A.grid_start[w, cell], A.grid_start[w, cell + 1]
    return q0, q1


@ti.func
def cell_robot(A: ti.template(), C: ti.template(), w: i32, q: i32) -> i32:
    """The robot at entry ``q`` of the grid's robot list (without the grid, robot ``q``)."""
    j = q
    if ti.static(C.grid):
        j = A.grid_items[w, q]
    return j
