"""The Taichi kernel against the NumPy reference: same inputs, same trajectories.

The kernel runs in float32 and the reference in float64, so values agree within float32
rounding. Random genomes carry hidden nodes, recurrent links and self-loops; placements are
random; both tasks are covered.
"""

from __future__ import annotations

import numpy as np
import pytest

from swarmtai.neat.genome import fully_connected
from swarmtai.neat.phenotype import compile_genome
from swarmtai.sim.reference import ReferenceSimulator
from swarmtai.tasks.placement import random_poses
from tests.genomes import random_complex

STEPS = 300


def agreeing_prefix(a, b, tol: float = 1e-3) -> np.ndarray:
    """(G, T) number of leading steps during which every robot's pose agrees within ``tol``."""
    dx = np.abs(a.pose[..., :2].astype(float) - b.pose[..., :2]).max(-1)
    dth = np.abs(np.angle(np.exp(1j * (a.pose[..., 2].astype(float) - b.pose[..., 2]))))
    off = (np.maximum(dx, dth) > tol).any(-1)  # (G, T, steps + 1)
    steps = off.shape[-1]
    return np.where(off.any(-1), off.argmax(-1), steps)


@pytest.mark.parametrize("task", ["aggregation", "sharing"])
def test_traces_agree(taichi_sims, task: str) -> None:
    """Sensors have discontinuities (a ray grazing a disc hits or misses; a ray nearly parallel
    to a wall reads a distance very sensitive to the heading), so float32 and float64 runs
    separate eventually, as any two floating-point implementations would. Each world is
    compared up to the step where its poses first differ by 1e-3: every world must agree for
    at least 50 steps, most for the whole run, and within the agreeing steps all values match."""
    sim = taichi_sims[task]
    ref = ReferenceSimulator(sim.spec, sim.params)
    rng = np.random.default_rng(21)
    genomes = [random_complex(sim.spec.n_inputs, rng, hidden=h) for h in (1, 3, 6)]
    genomes.append(fully_connected(sim.spec.n_inputs, 3, rng))
    phenotypes = [compile_genome(g) for g in genomes]
    assert sum(int(p.conn_recurrent.sum()) for p in phenotypes) > 10
    poses = random_poses(2, sim.spec.robots, sim.params, rng, energy=sim.spec.energy)
    a = sim.run(phenotypes, poses, steps=STEPS, trace=True).trace
    b = ref.run(phenotypes, poses, steps=STEPS, trace=True).trace
    # at the start state every reading agrees to float32 precision
    assert np.abs(a.inputs[:, :, 0] - b.inputs[:, :, 0]).max() < 1e-5
    prefix = agreeing_prefix(a, b)
    assert prefix.min() >= 50
    assert np.mean(prefix == STEPS + 1) >= 0.5
    mask = np.arange(STEPS)[None, None, :] < prefix[..., None] - 1  # (G, T, steps)
    inputs = np.abs(a.inputs - b.inputs)[mask]
    outputs = np.abs(a.outputs - b.outputs)[mask]
    assert np.array_equal(np.isnan(inputs), np.isnan(outputs[..., :1].repeat(inputs.shape[-1], -1)))
    assert np.nanquantile(inputs, 0.999) < 1e-3
    assert np.nanquantile(outputs, 0.999) < 1e-3
    assert np.abs(a.energy[:, :, 1:] - b.energy[:, :, 1:])[mask].max() < 1e-2
    assert np.mean(a.charging[mask] == b.charging[mask]) > 0.999
    # the trajectories are not trivial: robots moved and sensors saw things
    assert np.abs(np.diff(b.pose[..., :2], axis=2)).sum() > 5.0
    assert np.nanmin(b.inputs[..., :16]) < 0.5


def test_records_agree_over_a_sharing_run(taichi_sims) -> None:
    """Per-trial records that feed F_s and b_extra, over 1700 steps with deaths."""
    sim = taichi_sims["sharing"]
    ref = ReferenceSimulator(sim.spec, sim.params)
    rng = np.random.default_rng(4)
    phenotypes = [compile_genome(random_complex(26, rng, drive=d)) for d in (0.0, 3.0, 6.0)]
    poses = random_poses(1, 5, sim.params, rng, energy=True)
    a = sim.run(phenotypes, poses, steps=1700)
    b = ref.run(phenotypes, poses, steps=1700)
    assert np.array_equal(a.death_step, b.death_step)
    assert np.any(a.death_step > 0)
    assert np.allclose(a.stats, b.stats, rtol=1e-5)
    assert np.allclose(a.final_pose[..., :2], b.final_pose[..., :2], atol=1e-3)
