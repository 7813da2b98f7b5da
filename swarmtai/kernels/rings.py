"""Ray rings: the 8-sector proximity sensors cast against discs (paper §3.1, §4.1).

A ring has ``n`` rays per sector, ``8 n`` in all, evenly spaced: ray ``k`` at angle
``(k + 1/2) 2 pi / (8 n) - pi / 8`` from the heading. :func:`cast_ring` lowers a robot's 8 sector
distances by the few rays of a ring that can hit one disc (docs/model.md, Sensors).
"""

from collections import namedtuple

import taichi as ti

from swarmtai.kernels.geometry import PI, TWO_PI, atan2_near, ray_disc
from swarmtai.kernels.state import variable
from swarmtai.world.layout import SECTORS

f32, i32 = ti.f32, ti.i32

CULL_MARGIN = 1.0e-4
"""Metres: a disc nearer than R + r + this is tested with every ray of the ring."""
BEARING_MARGIN = 1.0e-3
"""Radians added to the half-width of the bearing window of rays that can hit a disc: it covers
float32 rounding and the bearing's ATAN_ERROR (remove it and rays at the window's edge are
missed: tests/sim/test_sensors.py and the agreement tests with the reference fail)."""

Ring = namedtuple("Ring", "ray0 n_rays n_total per_radian first inv_rays disc disc_sq")
"""One ring of rays, as :func:`cast_ring` casts it: its first ray in the ray table, its rays per
sector and in all, rays per radian, the angle of its first ray, 1 / rays per sector, and the
radius (and its square) of the discs it looks for."""


def ring_of(ray0, n_rays, disc):
    """The :data:`Ring` of ``n_rays`` rays per sector starting at ``ray0`` in the ray table,
    looking for discs of radius ``disc``; called in the kernel's prologue, its values are the
    launch's variables (computed once, not at every use)."""
    n_total = SECTORS * n_rays
    spacing = TWO_PI / ti.cast(n_total, f32)
    values = {
        "ray0": ray0,
        "n_rays": n_rays,
        "n_total": n_total,
        "per_radian": 1.0 / spacing,
        "first": 0.5 * spacing - PI / SECTORS,
        "inv_rays": 1.0 / ti.cast(n_rays, f32),
        "disc": disc,
        "disc_sq": disc * disc,
    }
    return Ring(**{name: variable(value) for name, value in values.items()})


@ti.func
def cast_ring(
    dist: ti.template(),
    rays: ti.template(),
    ring: ti.template(),
    c: f32,
    s: f32,
    px: f32,
    py: f32,
    rad: f32,
    cx: f32,
    cy: f32,
):
    """Lower the 8 sector distances ``dist`` (a local vector) by this ring's rays against the
    disc (c, ring.disc). Rays start on the perimeter of the robot at (px, py), heading (c, s).

    Every ray is radial (its line passes through the robot's centre) and the 8 n rays of a ring
    are evenly spaced, ray k at ``(k + 1/2) 2 pi / (8 n) - pi / 8``. A disc of radius R whose
    centre is d > R + r away can therefore only be hit by rays within asin(R / d) of its
    bearing (and never from behind), so only those few rays are cast, within
    ``tan(asin(R / d)) >= asin(R / d)`` plus BEARING_MARGIN of the bearing (the ray test itself
    decides): the readings are exactly those of casting every ray.
    """
    dx = cx - px
    dy = cy - py
    d = ti.sqrt(dx * dx + dy * dy)
    k_lo = 0
    k_hi = ring.n_total - 1
    if d > ring.disc + rad + CULL_MARGIN:
        bearing = atan2_near(c * dy - s * dx, c * dx + s * dy)
        ratio = ring.disc / d  # < 1/2 here: sin of the half-width
        window = ratio / ti.sqrt(1.0 - ratio * ratio) + BEARING_MARGIN
        k_lo = ti.cast(ti.ceil((bearing - window - ring.first) * ring.per_radian), i32)
        k_hi = ti.cast(ti.floor((bearing + window - ring.first) * ring.per_radian), i32)
    # ray k (wrapped into the ring: the window is narrower than a turn) is ray j of sector i,
    # stepped along rather than divided out
    k = k_lo
    if k < 0:
        k += ring.n_total
    if k >= ring.n_total:
        k -= ring.n_total
    i = ti.cast((ti.cast(k, f32) + 0.5) * ring.inv_rays, i32)
    j = k - i * ring.n_rays
    for _ in range(k_hi - k_lo + 1):
        ca = rays[ring.ray0 + k, 0]
        sa = rays[ring.ray0 + k, 1]
        ux = c * ca - s * sa
        uy = s * ca + c * sa
        d_hit = ray_disc(px + rad * ux, py + rad * uy, ux, uy, cx, cy, ring.disc_sq)
        dist[i] = ti.min(dist[i], d_hit)
        k += 1
        j += 1
        if j == ring.n_rays:
            j = 0
            i += 1
        if k == ring.n_total:
            k = 0
            i = 0
