"""Geometry helpers of the fused step (docs/model.md), in float32.

They mirror :mod:`swarmtai.sim.reference` one for one (see there for the plain-Python form),
except :func:`cos_sin`, the heading's cosine and sine as arithmetic, where the reference takes
NumPy's float64 ``cos`` and ``sin``.
"""

import taichi as ti

BIG = 1.0e9
"""Distance of a ray that hits nothing (any value above every sensor range)."""
TWO_PI = 6.283185307179586
PI = 3.141592653589793
HALF_PI = 1.5707963267948966

ATAN_COEFFS = (0.9998663, -0.3303048, 0.1801592, -0.08515627, 0.02084507)
"""atan(z) ~ z (c0 + c1 z^2 + ... + c4 z^8) on [0, 1]: a near-minimax fit (Lawson's iteration
on Chebyshev nodes), off by at most 1.2e-5 rad in float32."""
ATAN_ERROR = 2.0e-5
"""Radians: the most :func:`atan2_near` may be off ``atan2`` (checked by
tests/kernels/test_windows.py)."""


SIN_POLY = (-1.9515295891e-4, 8.3321608736e-3, -1.6666654611e-1)
"""sin(r) ~ r + r z (s2 + z (s1 + z s0)), z = r^2, on [-pi/4, pi/4] (Cephes' ``sinf``)."""
COS_POLY = (2.443315711809948e-5, -1.388731625493765e-3, 4.166664568298827e-2)
"""cos(r) ~ 1 - z / 2 + z^2 (c2 + z (c1 + z c0)) on [-pi/4, pi/4] (Cephes' ``cosf``)."""
HALF_PI_PARTS = (1.5703125, 4.837512969970703125e-4, 7.54978995489188216e-8)
"""pi / 2 in three parts (Cephes): the first two have few bits, so ``n`` times them is exact for
the quarter turns ``n`` of any heading up to 8192 rad (poses files allow 1000)."""
SINCOS_ERROR = 1.0e-7
"""The most :func:`cos_sin` may be off cos and sin for headings up to 1000 rad (measured 9.2e-8;
the library's float32 ``cosf`` 6.9e-8; tests/kernels/test_geometry.py)."""


@ti.func
def cos_sin(x):
    """(cos x, sin x), elementwise on a scalar or a vector (Cephes' ``sinf`` and ``cosf`` as
    arithmetic): x = n pi/2 + r with n = round(2 x / pi), both polynomials of r, and the pair
    chosen and signed by the quarter turn n mod 4. On a swarm's vector of headings it is one
    vector evaluation instead of two library calls per robot (docs/performance.md); each lane
    computes what a scalar heading computes, so the layouts stay bit-identical."""
    n = ti.floor(x * (2 / PI) + 0.5)
    r = ((x - n * HALF_PI_PARTS[0]) - n * HALF_PI_PARTS[1]) - n * HALF_PI_PARTS[2]
    z = r * r
    sin_r = r + r * z * (SIN_POLY[2] + z * (SIN_POLY[1] + z * SIN_POLY[0]))
    cos_r = 1.0 - 0.5 * z + z * z * (COS_POLY[2] + z * (COS_POLY[1] + z * COS_POLY[0]))
    q = ti.cast(n, ti.i32) & 3
    s = ti.select(q == 0, sin_r, ti.select(q == 1, cos_r, ti.select(q == 2, -sin_r, -cos_r)))
    c = ti.select(q == 0, cos_r, ti.select(q == 1, -sin_r, ti.select(q == 2, -cos_r, sin_r)))
    return c, s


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
def atan2_near(y: ti.f32, x: ti.f32):
    """``atan2(y, x)`` to within ATAN_ERROR, for bounds only (the rays that can hit a disc,
    docs/model.md), never for a value the model reads: the octant's ratio through the
    ATAN_COEFFS polynomial, about a third of the library call's cost."""
    ax = ti.abs(x)
    ay = ti.abs(y)
    z = ti.min(ax, ay) / ti.max(ti.max(ax, ay), 1.0e-30)
    z2 = z * z
    c0, c1, c2, c3, c4 = ATAN_COEFFS
    a = z * (c0 + z2 * (c1 + z2 * (c2 + z2 * (c3 + z2 * c4))))
    if ay > ax:
        a = HALF_PI - a
    if x < 0.0:
        a = PI - a
    if y < 0.0:
        a = -a
    return a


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
def arc_move(x, y, th, c, s, vl, vr, inv_wheel_base: ti.f32, dt: ti.f32, lanes: ti.template()):
    """Differential drive with exact arc integration: chord 2 (v/w) sin(w dt/2) along
    theta + w dt/2 (docs/model.md), given the heading's (c, s) = (cos, sin) theta. The half-turn
    h = w dt / 2 is small (at most 0.23 rad with the paper's robot), so sin(h) / h and cos(h)
    come from their series (:func:`half_turn_series`; the library's sin and cos only beyond
    SERIES_TURN) and the chord's direction from the angle-sum rule, with no other
    trigonometric call. ``inv_wheel_base`` is 1 / the wheel base (a product per step,
    not a quotient). Returns the proposed (x, y) and the wrapped heading. With ``lanes`` the
    arguments are vectors of a swarm's robots, each lane computed as one robot's scalars are
    (the same floats: IEEE arithmetic per lane, no fast-math)."""
    v = 0.5 * (vl + vr)
    omega = (vr - vl) * inv_wheel_base
    half = 0.5 * omega * dt
    sinc, cos_half = half_turn_series(half)
    if ti.static(lanes):  # the library's sine and cosine for just the lanes that need them
        wide = ti.abs(half) > SERIES_TURN
        if wide.any():
            for k in range(half.n):  # a loop, not unrolled: one copy of the calls to compile
                if wide[k]:
                    sinc[k], cos_half[k] = half_turn_library(half[k])
    elif ti.abs(half) > SERIES_TURN:
        sinc, cos_half = half_turn_library(half)
    chord = v * dt * sinc
    heading = th + omega * dt
    heading = heading - TWO_PI * ti.floor((heading + PI) * (1 / TWO_PI))
    sin_half = half * sinc
    return (
        x + chord * (c * cos_half - s * sin_half),
        y + chord * (s * cos_half + c * sin_half),
        heading,
    )


SERIES_TURN = 0.5
"""Radians: up to this half-turn :func:`arc_move` sums the series (their next terms,
h^10 / 11! and h^10 / 10!, are below 3e-10 there); beyond it, the library's sin and cos."""


@ti.func
def half_turn_library(h: ti.f32):
    """(sin(h) / h, cos(h)) from the library, for a half-turn beyond SERIES_TURN."""
    return ti.sin(h) / h, ti.cos(h)


@ti.func
def half_turn_series(h):
    """The Taylor series of (sin(h) / h, cos(h)) to h^8, elementwise on a scalar or a vector
    (valid for |h| <= SERIES_TURN)."""
    h2 = h * h
    # products by the reciprocals, not quotients: without fast-math every division is computed
    # (a dozen cycles each, eight per robot and step); the series' last bit may differ
    sinc = 1.0 - h2 * (1 / 6) * (
        1.0 - h2 * (1 / 20) * (1.0 - h2 * (1 / 42) * (1.0 - h2 * (1 / 72)))
    )
    cos_h = 1.0 - h2 * 0.5 * (1.0 - h2 * (1 / 12) * (1.0 - h2 * (1 / 30) * (1.0 - h2 * (1 / 56))))
    return sinc, cos_h
