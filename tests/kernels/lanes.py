"""Running an elementwise ``ti.func`` on scalars or on a swarm's vectors of lanes, for the
kernel tests that check a lone robot's scalar and a swarm's vector lane give the same bits."""

from collections.abc import Callable
from typing import Any

import numpy as np


def run_elementwise(
    kernel_for: Callable[[Any], Any], x: np.ndarray, n_out: int, *extra: int, vector: bool
) -> list[np.ndarray]:
    """``kernel_for(element)(x, out_1, ..., out_n, *extra)`` on every x in float32, with
    ``element`` ti.f32 (one scalar per item) or LaneVector (x zero-padded to whole vectors of
    LANES lanes); the ``n_out`` outputs, flat, one value per x."""
    import taichi as ti

    from swarmtai.kernels.network import LANES, LaneVector

    x32 = np.ascontiguousarray(x, np.float32)
    if not vector:
        outs = [np.zeros_like(x32) for _ in range(n_out)]
        kernel_for(ti.f32)(x32, *outs, *extra)
        return outs
    n = -(-len(x32) // LANES) * LANES
    padded = np.zeros(n, np.float32)
    padded[: len(x32)] = x32
    outs = [np.zeros((n // LANES, LANES), np.float32) for _ in range(n_out)]
    kernel_for(LaneVector)(padded.reshape(-1, LANES), *outs, *extra)
    return [out.ravel()[: len(x32)] for out in outs]
