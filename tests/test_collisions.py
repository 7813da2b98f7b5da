"""The deterministic collision rule: robots never overlap each other or the walls (DESIGN.md §2)."""

from __future__ import annotations

import numpy as np
import pytest

from swarmtai.neat.phenotype import compile_genome
from swarmtai.tasks.placement import random_poses
from tests.genomes import random_complex

TOL = 1e-6  # float32 positions, checked in float64


def assert_no_overlap(pose: np.ndarray, radius: float = 0.04, half: float = 1.5) -> None:
    """pose (..., steps, R, 3)."""
    xy = pose[..., :2].astype(np.float64)
    assert np.all(np.abs(xy) <= half - radius + TOL)
    delta = xy[..., :, None, :] - xy[..., None, :, :]
    dist = np.linalg.norm(delta, axis=-1)
    n = xy.shape[-2]
    dist[..., np.arange(n), np.arange(n)] = np.inf
    assert dist.min() >= 2 * radius - TOL


@pytest.mark.parametrize("task", ["aggregation", "sharing"])
def test_long_random_runs_never_overlap(taichi_sims, task: str) -> None:
    sim = taichi_sims[task]
    rng = np.random.default_rng(11)
    genomes = [random_complex(sim.task.n_inputs, rng) for _ in range(12)]
    poses = random_poses(4, sim.task.n_robots, sim.params, rng, avoid_station=sim.task.sharing)
    result = sim.run([compile_genome(g) for g in genomes], poses, trace=True)
    assert_no_overlap(result.trace.pose)
    # the runs are not trivial: robots moved and ran into each other or the walls
    travelled = np.abs(np.diff(result.trace.pose[..., :2], axis=2)).sum()
    assert travelled > 100.0


def test_head_on_collision_keeps_previous_positions(make_sim) -> None:
    """Two robots driving at each other stop where the next step would overlap: the gap closes
    by 2 x 12 mm per step, 0.21 m -> 0.09 m after 5 steps; the 6th (0.066 m) is refused."""
    from tests.genomes import full_speed

    sim = make_sim("aggregation")
    far = [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0), (0.0, 1.0)]
    poses = np.array([[[-0.105, 0.0, 0.0], [0.105, 0.0, np.pi], *[[x, y, 0.0] for x, y in far]]])
    result = sim.run([compile_genome(full_speed(17))], poses, steps=20, trace=True)
    gap = np.abs(result.trace.pose[0, 0, :, 1, 0] - result.trace.pose[0, 0, :, 0, 0])
    assert gap[5] == pytest.approx(0.21 - 5 * 0.024, abs=1e-6)
    assert np.all(gap[5:] == gap[5])
    assert_no_overlap(result.trace.pose)
