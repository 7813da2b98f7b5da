"""Node activations (NEAT4J's ``NEATNeuron``; docs/evolution.md): the logistic sigmoid for output
nodes, tanh for hidden nodes, in float32.

A polynomial exponential written as arithmetic (so that a swarm's 8 lanes could run it as vector
code) was measured and not kept: the compiler does not vectorise it, and it ran at 0.78 of the
library's ``expf`` on the committed evolved population (docs/performance.md).
"""

import taichi as ti


@ti.func
def squash(code: ti.i32, x: ti.f32):
    """Output nodes: logistic sigmoid; hidden nodes (code 1): tanh, in an overflow-safe form.
    The steepness has already multiplied ``x``."""
    out = 0.0
    if code == 1:
        e = ti.exp(-2.0 * ti.abs(x))
        out = (1.0 - e) / (1.0 + e)
        if x < 0.0:
            out = -out
    else:
        out = 1.0 / (1.0 + ti.exp(-x))
    return out
