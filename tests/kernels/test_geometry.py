"""The heading's cosine and sine (swarmtai.kernels.geometry.cos_sin): Cephes' ``sinf`` and
``cosf`` written as arithmetic, so that a swarm's headings run as one vector evaluation. Checked
against float64 truth over every heading a poses file allows, at the quarter turns, and for
giving a lone robot's scalar the same bits as a swarm's vector lane."""

import functools
import math

import numpy as np

from tests.kernels.lanes import run_elementwise


@functools.cache
def _kernel(element: object):
    """One kernel for scalars (ti.f32) or vectors of lanes (LaneVector), compiled once."""
    import taichi as ti

    from swarmtai.kernels.geometry import cos_sin

    @ti.kernel
    def run(
        x: ti.types.ndarray(dtype=element, ndim=1),
        cos: ti.types.ndarray(dtype=element, ndim=1),
        sin: ti.types.ndarray(dtype=element, ndim=1),
    ):
        for i in range(x.shape[0]):
            c, s = cos_sin(x[i])
            cos[i] = c
            sin[i] = s

    return run


def _run(x: np.ndarray, vector: bool) -> tuple[np.ndarray, np.ndarray]:
    """(cos, sin) of every x in float32, as scalars or as vectors of LANES lanes."""
    c, s = run_elementwise(_kernel, x, 2, vector=vector)
    return c, s


def test_cos_sin_are_within_float32_precision_of_the_truth(taichi_cpu) -> None:
    from swarmtai.kernels.geometry import SINCOS_ERROR
    from swarmtai.tasks.placement import MAX_ANGLE

    x = np.concatenate(
        [np.linspace(-math.pi, math.pi, 400_001), np.linspace(-MAX_ANGLE, MAX_ANGLE, 200_001)]
    ).astype(np.float32)
    c, s = _run(x, vector=False)
    x64 = x.astype(np.float64)
    assert np.abs(c - np.cos(x64)).max() < SINCOS_ERROR
    assert np.abs(s - np.sin(x64)).max() < SINCOS_ERROR
    assert np.abs(c - np.cos(x64)).max() > 0.0  # an approximation, not the library's


def test_the_quarter_turns(taichi_cpu) -> None:
    """0 and +-pi/2, pi as float32 rounds them: (1, 0) exactly at 0, and the other quarter
    turns within SINCOS_ERROR of the truth for the float32 angle (the quadrant chosen right:
    a wrong quadrant is off by 1 or 2)."""
    from swarmtai.kernels.geometry import SINCOS_ERROR

    x = np.array([0.0, math.pi / 2, -math.pi / 2, math.pi, -math.pi, 1.5 * math.pi], np.float32)
    c, s = _run(x, vector=False)
    assert (c[0], s[0]) == (1.0, 0.0)
    x64 = x.astype(np.float64)
    assert np.allclose(c, np.cos(x64), rtol=0, atol=SINCOS_ERROR)
    assert np.allclose(s, np.sin(x64), rtol=0, atol=SINCOS_ERROR)


def test_a_vector_lane_gives_the_scalars_bits(taichi_cpu) -> None:
    x = np.random.default_rng(2).uniform(-7.0, 7.0, 4001).astype(np.float32)
    scalar = _run(x, vector=False)
    vector = _run(x, vector=True)
    assert np.array_equal(scalar[0], vector[0])
    assert np.array_equal(scalar[1], vector[1])
