"""The kernel casts only the rays that can hit a disc (docs/model.md, "Sensors"): the rays
within asin(R / d) of the disc's bearing (bounded above by tan(asin(R / d))), widened by
BEARING_MARGIN, with the bearing from a polynomial atan2. Casting fewer rays must never change a
reading: a ray the window wrongly left out would read the range instead of a hit, a difference
of up to 2."""

import math

import numpy as np
import pytest

from swarmtai.neat.phenotype import compile_genome
from swarmtai.sim.reference import ReferenceSimulator
from swarmtai.sim.taichi_sim import TaichiSimulator
from swarmtai.tasks import get_task
from swarmtai.world.params import SimParams
from tests.genomes import always_stop


def _atan2_near(y: np.ndarray, x: np.ndarray) -> np.ndarray:
    import taichi as ti

    from swarmtai.kernels.geometry import atan2_near

    @ti.kernel
    def run(
        y: ti.types.ndarray(dtype=ti.f32, ndim=1),
        x: ti.types.ndarray(dtype=ti.f32, ndim=1),
        out: ti.types.ndarray(dtype=ti.f32, ndim=1),
    ):
        for i in range(y.shape[0]):
            out[i] = atan2_near(y[i], x[i])

    out = np.zeros(len(y), np.float32)
    run(y.astype(np.float32), x.astype(np.float32), out)
    return out.astype(np.float64)


def test_the_polynomial_atan2_is_within_its_error_bound(taichi_cpu) -> None:
    from swarmtai.kernels.geometry import ATAN_ERROR

    angles = np.linspace(-math.pi, math.pi, 100_001)
    radii = np.geomspace(1e-3, 10.0, len(angles))
    y, x = radii * np.sin(angles), radii * np.cos(angles)
    exact = np.arctan2(y.astype(np.float32), x.astype(np.float32)).astype(np.float64)
    off = np.abs(np.angle(np.exp(1j * (_atan2_near(y, x) - exact))))
    assert off.max() < ATAN_ERROR
    assert off.max() > ATAN_ERROR / 10  # a polynomial, not the library's atan2
    # the axes and the diagonals, where the octant changes
    y = np.array([0.0, 1.0, 0.0, -1.0, 1.0, 1.0, -1.0, -1.0])
    x = np.array([1.0, 0.0, -1.0, 0.0, 1.0, -1.0, 1.0, -1.0])
    assert np.allclose(_atan2_near(y, x), np.arctan2(y, x), atol=ATAN_ERROR)


@pytest.mark.parametrize("task_name", ["sharing", "aggregation"])
@pytest.mark.parametrize("seed", range(3))
def test_a_crowd_reads_what_casting_every_ray_reads(taichi_cpu, task_name, seed) -> None:
    """30 robots packed into a 0.8 m square around the station, at random headings: every robot
    has several others within its robot and obstacle rings, at every bearing and distance. At
    the start state (both simulators sense the same poses) the kernel's windowed readings equal
    the reference's, which casts every ray, to float32 precision: a grazing ray loses digits
    in float32 (``-b - sqrt(b^2 - c)`` near tangency; up to 1.03e-5 of a reading measured, the
    reference computing in float64), far below the up to 2 of a ray left out."""
    task = get_task(task_name, 30)
    params = SimParams()
    rng = np.random.default_rng(seed)
    poses = []
    while len(poses) < 30:
        x, y = rng.uniform(-0.4, 0.4, 2)
        apart = all(
            (x - a) ** 2 + (y - b) ** 2 >= (2 * params.robot_radius) ** 2 for a, b, _ in poses
        )
        off_station = not task.energy or x * x + y * y > (params.robot_radius + 0.04) ** 2
        if apart and off_station:
            poses.append((x, y, rng.uniform(-math.pi, math.pi)))
    trial = np.array(poses)[None]
    phenotype = compile_genome(always_stop(task.n_inputs))
    kernel = TaichiSimulator(task, params).run([phenotype], trial, steps=1, trace=True)
    ref = ReferenceSimulator(task, params).run([phenotype], trial, steps=1, trace=True)
    a = kernel.trace.inputs[0, 0, 0].astype(np.float64)
    b = ref.trace.inputs[0, 0, 0]
    assert np.abs(a - b).max() < 1e-4
    assert (b[:, 8:16] < 1.0).sum() > 30  # robot rings see many neighbours
