"""Node activations (NEAT4J's ``NEATNeuron``; docs/evolution.md): the logistic sigmoid for output
nodes, tanh for hidden nodes, in float32.

Both are computed from one exponential of a non-positive argument, :func:`exp_nonpositive`,
written as arithmetic (Cephes' ``expf``: a degree-5 polynomial after reducing by powers of
two), so that the same code runs on one robot's scalar and on a swarm's vector of lanes
(:mod:`~swarmtai.kernels.network`), where the compiler turns it into vector instructions: the
library's ``expf`` is a call per lane, and was a tenth of an evolved step (docs/performance.md).
Its relative error is below 1.2e-7, one float32 rounding (measured 7.8e-8;
tests/kernels/test_activation.py); the NumPy reference uses NumPy's exponential, so the two
agree within that.
"""

import taichi as ti

f32, i32 = ti.f32, ti.i32

LOG2E = 1.44269504088896341
LN2_HI = 0.693359375
"""ln 2 in two parts (Cephes): ``LN2_HI`` has few bits, so ``n * LN2_HI`` is exact."""
LN2_LO = -2.12194440e-4
EXP_POLY = (1.9875691500e-4, 1.3981999507e-3, 8.3334519073e-3, 4.1665795894e-2, 1.6666665459e-1)
"""Cephes' ``expf`` coefficients, highest degree first, then 1/2, r and 1 (see below)."""
EXP_FLOOR = -87.0
"""Arguments below are raised to it: e^-87 = 1.6e-38, still a normal float32, so the power of two
built from the exponent bits is valid; the activations it feeds differ from their limits (0, 1,
-1) by less than a float32 can show."""


@ti.func
def exp_nonpositive(x):
    """e^x for x <= 0, elementwise on a scalar or a vector (Cephes ``expf``): x = n ln 2 + r with
    n = round(x / ln 2), e^r from its polynomial, times 2^n built from the exponent bits."""
    y = ti.max(x, EXP_FLOOR)
    n = ti.floor(y * LOG2E + 0.5)
    r = y - n * LN2_HI - n * LN2_LO
    p = EXP_POLY[0] * r + EXP_POLY[1]
    for k in ti.static(range(2, len(EXP_POLY))):
        p = p * r + EXP_POLY[k]
    p = (p * r + 0.5) * (r * r) + r + 1.0
    return p * ti.bit_cast((ti.cast(n, i32) + 127) << 23, f32)


@ti.func
def squash(code: ti.i32, x):
    """Output nodes: logistic sigmoid; hidden nodes (code 1): tanh; elementwise on a scalar or a
    vector. The steepness has already multiplied ``x``. Both from e = exp(-k |x|), overflow-safe:
    tanh |x| = (1 - e) / (1 + e) with k = 2, sigmoid = 1 / (1 + e) for x >= 0 and e / (1 + e)
    below with k = 1."""
    out = x
    if code == 1:
        e = exp_nonpositive(-2.0 * ti.abs(x))
        t = (1.0 - e) / (1.0 + e)
        out = ti.select(x < 0.0, -t, t)
    else:
        e = exp_nonpositive(-ti.abs(x))
        d = 1.0 / (1.0 + e)
        out = ti.select(x < 0.0, e * d, d)
    return out
