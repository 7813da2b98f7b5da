"""Swarm size as a parameter: any N from 2 up, the neighbour grid, and the reference (issue 6)."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from swarmtai.neat.phenotype import compile_genome
from swarmtai.sim.reference import ReferenceSimulator
from swarmtai.sim.taichi_sim import TaichiSimulator, grid_size
from swarmtai.tasks import get_task
from swarmtai.tasks.placement import random_poses, separation
from swarmtai.world.params import SimParams
from tests.genomes import random_complex
from tests.sim.test_agreement import agreeing_prefix
from tests.sim.test_collisions import assert_no_overlap


def _batch(task, rng, genomes=2, trials=2):
    phenotypes = [
        compile_genome(random_complex(task.n_inputs, rng, drive=1.0)) for _ in range(genomes)
    ]
    poses = random_poses(trials, task.n_robots, SimParams(), rng, energy=task.energy)
    return phenotypes, poses


def test_separation_keeps_the_papers_spacing_for_its_swarms() -> None:
    p = SimParams()
    assert separation(p, 5) == separation(p, 7) == 0.5
    assert separation(p, 100) == pytest.approx(0.6 * 2.8 / 10)
    poses = random_poses(3, 100, p, np.random.default_rng(0), energy=True)
    d = np.linalg.norm(poses[:, :, None, :2] - poses[:, None, :, :2], axis=-1) + 10 * np.eye(100)
    assert d.min() >= separation(p, 100)


def test_grid_size() -> None:
    p = SimParams()
    assert grid_size(p, 7) == 1
    assert grid_size(p, 20) == 9  # cells of 3 m / 9 = 0.333 m >= 2 * 0.04 + 0.25
    assert grid_size(p, 16) == 9  # 81 cells <= 8 x 16
    huge = dataclasses.replace(p, arena_half=1000.0)
    assert grid_size(huge, 20) == 12  # 2000 m / 0.33 m would be 6060; isqrt(8 x 20) = 12
    assert grid_size(huge, 100) == 28  # isqrt(800)


@pytest.mark.parametrize(
    ("task_name", "robots"), [("sharing", 20), ("aggregation", 100), ("sharing", 100)]
)
def test_neighbour_grid_gives_the_same_results_as_all_pairs(
    taichi_cpu, task_name: str, robots: int
) -> None:
    task = get_task(task_name, robots)
    rng = np.random.default_rng(robots)
    phenotypes, poses = _batch(task, rng)
    grid = TaichiSimulator(task).run(phenotypes, poses, steps=400, trace=True)
    pairs = TaichiSimulator(task, grid=1).run(phenotypes, poses, steps=400, trace=True)
    assert np.array_equal(grid.trace.pose, pairs.trace.pose)
    assert np.array_equal(grid.trace.inputs, pairs.trace.inputs, equal_nan=True)
    assert np.array_equal(grid.stats, pairs.stats)
    assert_no_overlap(grid.trace.pose)
    assert np.nanmin(grid.trace.inputs[..., 8:16]) < 0.0  # robots did see each other


@pytest.mark.parametrize(
    ("task_name", "robots", "steps"),
    [("sharing", 2, 200), ("aggregation", 20, 100), ("sharing", 100, 30)],
)
def test_scaled_swarms_agree_with_the_reference(
    taichi_cpu, task_name: str, robots: int, steps: int
) -> None:
    task = get_task(task_name, robots)
    rng = np.random.default_rng(7)
    phenotypes, poses = _batch(task, rng, genomes=1, trials=1)
    a = TaichiSimulator(task).run(phenotypes, poses, steps=steps, trace=True).trace
    b = ReferenceSimulator(task).run(phenotypes, poses, steps=steps, trace=True).trace
    assert agreeing_prefix(a, b).min() == steps + 1
    assert np.nanmax(np.abs(a.inputs - b.inputs)) < 1e-3
    if task_name == "aggregation":
        count = b.inputs[..., 16]
        assert np.all((count >= -1) & (count <= 1))


def test_evaluate_with_another_swarm_size(capsys, taichi_cpu) -> None:
    from pathlib import Path

    from tests.test_cli import run_cli

    genome = Path(__file__).resolve().parents[2] / "examples" / "aggregation-initial.json"
    args = ["evaluate", str(genome), "--task", "aggregation", "--robots", "30", "--trials", "2"]
    code, out, err = run_cli(capsys, *args, "--steps", "100", "--json")
    assert code == 0, err
    report = json.loads(out)
    assert report["robots"] == 30
    assert len(report["behaviour"]["cl"]) == 2
    assert 0 < report["behaviour"]["cl"][0] <= 1
    code, _, err = run_cli(
        capsys, "evaluate", str(genome), "--task", "aggregation", "--robots", "1"
    )
    assert code == 2
    assert "--robots" in err
