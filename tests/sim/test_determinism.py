"""Determinism (docs/model.md, "Determinism"): bit-identical results twice in a row, across
processes and thread counts; new batches of the same task never recompile the kernel."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from swarmtai.neat.genome import fully_connected
from swarmtai.neat.phenotype import compile_genome
from swarmtai.tasks.placement import random_poses
from tests.genomes import random_complex

ROOT = Path(__file__).resolve().parents[2]


def _batch(sim, seed: int, n: int, trials: int):
    rng = np.random.default_rng(seed)
    genomes = [random_complex(sim.spec.n_inputs, rng) for _ in range(n)]
    poses = random_poses(trials, sim.spec.robots, sim.params, rng, energy=sim.spec.energy)
    return [compile_genome(g) for g in genomes], poses


def test_same_batch_twice_is_bit_identical(taichi_sims) -> None:
    sim = taichi_sims["sharing"]
    phenotypes, poses = _batch(sim, 1, 6, 3)
    a = sim.run(phenotypes, poses, steps=600)
    b = sim.run(phenotypes, poses, steps=600)
    for field in ("final_pose", "final_energy", "death_step", "samples", "stats"):
        assert np.array_equal(getattr(a, field), getattr(b, field)), field


def test_new_batches_do_not_recompile(taichi_sims) -> None:
    """Different genome counts, network sizes and trial counts reuse the compiled kernel."""
    from swarmtai.kernels.launch import run_step

    sim = taichi_sims["aggregation"]
    sim.run(*_batch(sim, 2, 3, 2), steps=60)
    compiled = len(run_step._primal.compiled_kernels)
    sim.run(*_batch(sim, 3, 9, 4), steps=120)
    rng = np.random.default_rng(0)
    sim.run([compile_genome(fully_connected(17, 3, rng))], _batch(sim, 4, 1, 1)[1], steps=60)
    assert len(run_step._primal.compiled_kernels) == compiled


def _evaluate_in_subprocess(threads: str | None) -> str:
    env = dict(os.environ)
    if threads is not None:
        env["TI_CPU_MAX_NUM_THREADS"] = threads
    cmd = [
        sys.executable,
        "-m",
        "swarmtai.cli",
        "evaluate",
        str(ROOT / "examples" / "sharing-initial.json"),
    ]
    cmd += ["--task", "sharing", "--trials", "3", "--seed", "7", "--steps", "500", "--json"]
    done = subprocess.run(cmd, capture_output=True, text=True, env=env, check=True)
    return done.stdout


def test_identical_across_processes_and_thread_counts() -> None:
    first = _evaluate_in_subprocess(None)
    assert first == _evaluate_in_subprocess(None)
    assert first == _evaluate_in_subprocess("1")
