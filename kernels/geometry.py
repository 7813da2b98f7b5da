"""Geometry helpers of the fused step (docs/model.md), in float32.

They mirror :mod:`swarmtai.sim.reference` one for one; see there for the plain-Python form.
"""

import taichi as ti

BIG = 1.0e9
"""Distance of a ray that hits nothing (any value above every sensor range)."""
SMALL_TURN = 1.0e-4
"""Below this half-turn angle (rad) the arc's sin(h)/h is replaced by 1 - h^2/6."""
TWO_PI = 6.283185307179586
PI = 3.141592653589793


@ti.func
def ray_disc(ox: ti.f32, oy: ti.f32, ux: ti.f32, uy: ti.f32, cx: ti.f32, cy: ti.f32, r_sq: ti.f32):
    """Distance along ray (o, u) to the disc (c, sqrt(r_sq)); 0 from inside; BIG on a miss."""
    mx = ox - cx
    my = oy - cy
    cc = mx * mx + my * my - r_sq
    d = ti.cast(BIG, ti.f32)
    if cc <= 0.0:
        d = 0.0
    else:
        b = mx * ux + my * uy
        if b < 0.0:
            disc = b * b - cc
            if disc >= 0.0:
                d = -b - ti.sqrt(disc)
    return d


@ti.func
def ray_walls(ox: ti.f32, oy: ti.f32, ux: ti.f32, uy: ti.f32, half: ti.f32):
    """Distance along ray (o, u) to the square arena's walls at +-half."""
    t = ti.cast(BIG, ti.f32)
    if ux > 0.0:
        t = ti.min(t, (half - ox) / ux)
    elif ux < 0.0:
        t = ti.min(t, (-half - ox) / ux)
    if uy > 0.0:
        t = ti.min(t, (half - oy) / uy)
    elif uy < 0.0:
        t = ti.min(t, (-half - oy) / uy)
    return ti.max(t, 0.0)


@ti.func
def arc_move(
    x: ti.f32, y: ti.f32, th: ti.f32, vl: ti.f32, vr: ti.f32, wheel_base: ti.f32, dt: ti.f32
):
    """Differential drive with exact arc integration: chord 2 (v/w) sin(w dt/2) along
    theta + w dt/2 (docs/model.md). Returns the proposed (x, y) and the wrapped heading."""
    v = 0.5 * (vl + vr)
    omega = (vr - vl) / wheel_base
    half = 0.5 * omega * dt
    sinc = 1.0 - half * half / 6.0
    if ti.abs(half) >= SMALL_TURN:
        sinc = ti.sin(half) / half
    chord = v * dt * sinc
    heading = th + omega * dt
    heading = heading - TWO_PI * ti.floor((heading + PI) / TWO_PI)
    return x + chord * ti.cos(th + half), y + chord * ti.sin(th + half), heading


@ti.func
def squash(code: ti.i32, x: ti.f32):
    """Output nodes: logistic sigmoid; hidden nodes (code 1): tanh, in an overflow-safe form."""
    out = 0.0
    if code == 1:
        e = ti.exp(-2.0 * ti.abs(x))
        out = (1.0 - e) / (1.0 + e)
        if x < 0.0:
            out = -out
    else:
        out = 1.0 / (1.0 + ti.exp(-x))
    return out
