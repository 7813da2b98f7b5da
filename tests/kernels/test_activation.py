"""The activations' exponential (swarmtai.kernels.activation): Cephes' ``expf`` written as
arithmetic, so that a swarm's lanes run it as vector code. Checked against float64 truth, at its
edges, and for giving a lone robot's scalar the same bits as a swarm's vector lane."""

import functools

import numpy as np
import pytest

from tests.kernels.lanes import run_elementwise


@functools.cache
def _kernel(element: object):
    """One kernel body for scalars (ti.f32) and for vectors of lanes (LaneVector), built and
    compiled once per element type, not per call."""
    import taichi as ti

    from swarmtai.kernels.activation import exp_nonpositive, squash

    @ti.kernel
    def run(
        x: ti.types.ndarray(dtype=element, ndim=1),
        out: ti.types.ndarray(dtype=element, ndim=1),
        c: ti.i32,
        e: ti.i32,
    ):
        for i in range(x.shape[0]):
            if e:
                out[i] = exp_nonpositive(x[i])
            else:
                out[i] = squash(c, x[i])

    return run


def _run(x: np.ndarray, code: int | None, vector: bool) -> np.ndarray:
    """exp_nonpositive (``code`` None) or squash(code, .) of every x, in float32, as scalars or
    as vectors of LANES lanes."""
    flags = (0 if code is None else code, int(code is None))
    return run_elementwise(_kernel, x, 1, *flags, vector=vector)[0]


def test_the_exponential_is_within_one_rounding_of_the_truth(taichi_cpu) -> None:
    x = np.concatenate([np.linspace(-87.0, 0.0, 400_001), -np.geomspace(1e-8, 87.0, 10_001)])
    x = x.astype(np.float32)
    got = _run(x, None, vector=False).astype(np.float64)
    truth = np.exp(x.astype(np.float64))
    rel = np.abs(got / truth - 1.0)
    assert rel.max() < 1.2e-7  # one float32 rounding (2^-23; measured 7.8e-8)
    assert rel.max() > 0.0  # an approximation, not the library's exp
    assert _run(np.array([0.0]), None, vector=False)[0] == 1.0


def test_below_its_floor_the_exponential_stays_a_normal_float(taichi_cpu) -> None:
    x = np.array([-87.0, -88.0, -100.0, -1e30, -np.inf], np.float32)
    got = _run(x, None, vector=False)
    assert np.all(got == got[0])  # held at e^-87
    assert np.isclose(got[0], np.exp(-87.0), rtol=3e-7)
    assert got[0] >= np.finfo(np.float32).tiny


@pytest.mark.parametrize("code", [0, 1])
def test_the_activations_are_the_sigmoid_and_tanh_to_float32_precision(taichi_cpu, code) -> None:
    x = np.linspace(-60.0, 60.0, 240_001).astype(np.float32)
    x64 = x.astype(np.float64)
    truth = np.tanh(x64) if code == 1 else 1.0 / (1.0 + np.exp(-x64))
    got = _run(x, code, vector=False).astype(np.float64)
    assert np.abs(got - truth).max() < 1.2e-7  # measured 8.8e-8
    if code == 1:
        assert np.array_equal(_run(-x, code, vector=False), -_run(x, code, vector=False))  # odd
        assert _run(np.array([0.0]), code, vector=False)[0] == 0.0
        assert _run(np.array([60.0, -60.0]), code, vector=False).tolist() == [1.0, -1.0]
    else:
        assert _run(np.array([0.0]), code, vector=False)[0] == 0.5
        assert _run(np.array([60.0]), code, vector=False)[0] == 1.0
        assert 0.0 < _run(np.array([-60.0]), code, vector=False)[0] < 1e-25


@pytest.mark.parametrize("code", [None, 0, 1])
def test_a_lane_of_a_vector_gets_the_bits_of_the_scalar(taichi_cpu, code) -> None:
    """A swarm's network (vector lanes) and one robot's (scalar) must round alike, or the two
    layouts' results part (tests/sim/test_layouts.py)."""
    rng = np.random.default_rng(0)
    x = rng.normal(0.0, 8.0, 100_003).astype(np.float32)
    if code is None:
        x = -np.abs(x)
    assert np.array_equal(_run(x, code, vector=True), _run(x, code, vector=False))
