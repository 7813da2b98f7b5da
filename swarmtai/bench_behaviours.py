"""``swarmtai bench behaviours``: what a behaviour measure costs a paper-size generation.

For each task, one batch of the paper's size (200 genomes x 10 trials x 2500 steps) of the
committed evolved population (``benchmarks/TASK-evolved.json.gz``, recurrent networks whose
robots live, where real runs spend their time), measured three ways per measure:

- ``simulation``: the step kernel, with the state accumulators the measure needs (none for the
  paper's own measures);
- ``describe``: the trials' records turned into the measure's values (the state count's
  counting, in NumPy);
- ``novelty``: the k = 15 nearest neighbours of every genome among the population and an
  archive of ``archive_rows`` rows (a 400-generation run's 2 % archive holds about 1600),
  made of the population's own values repeated.

Each is the median of ``repeats`` timings, and the generation's cost is their sum; the ratio is
against the task's paper measure (b_simple, b_cmcl) in the same process.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from swarmtai.behaviours import BEHAVIOURS
from swarmtai.behaviours.values import concat, n_rows
from swarmtai.neat.phenotype import compile_genome, flatten
from swarmtai.search.novelty import measure_novelty
from swarmtai.tasks import TASKS, get_task
from swarmtai.tasks.placement import random_poses
from swarmtai.world.params import SimParams

GENERIC = tuple(name for name, b in BEHAVIOURS.items() if b.tasks is None)
"""The measures of every task (the generic ones), compared with each task's
``generic_baseline``."""


def _median_seconds(work: Callable[[], Any], repeats: int) -> tuple[float, Any]:
    times, out = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        out = work()
        times.append(time.perf_counter() - start)
    return float(np.median(times)), out


def bench_behaviours(
    *,
    arch: str = "cpu",
    tasks: tuple[str, ...] = tuple(TASKS),
    repeats: int = 2,
    archive_rows: int = 1600,
    genomes: int = 200,
    trials: int = 10,
    steps: int = 2500,
    benchmarks: Path = Path("benchmarks"),
    seed: int = 0,
) -> dict[str, Any]:
    """Seconds per phase of a generation with each measure (module docstring)."""
    from swarmtai.bench import load_task_population

    rng = np.random.default_rng(seed)
    out: dict[str, Any] = {"arch": arch, "genomes": genomes, "trials": trials, "steps": steps}
    out["archive_rows"] = archive_rows
    out["tasks"] = {}
    for name in tasks:
        task = get_task(name)
        params = SimParams(steps=steps)  # the paper's other values
        population = load_task_population(benchmarks / f"{name}-evolved.json.gz", name)
        members = [population[i % len(population)] for i in range(genomes)]
        batch = flatten([compile_genome(g) for g in members])
        poses = random_poses(trials, task.n_robots, params, rng, energy=task.energy)
        rows = {
            measure_name: _measure(
                task, params, batch, poses, measure_name, arch, repeats, archive_rows
            )
            for measure_name in (task.generic_baseline, *GENERIC)
        }
        base = rows[task.generic_baseline]["generation"]
        for row in rows.values():
            row["ratio"] = row["generation"] / base
        out["tasks"][name] = rows
    return out


def _measure(
    task: Any,
    params: SimParams,
    batch: Any,
    poses: np.ndarray,
    measure_name: str,
    arch: str,
    repeats: int,
    archive_rows: int,
) -> dict[str, float]:
    """One measure's row: the three phases' median seconds and their sum."""
    from swarmtai.sim.taichi_sim import TaichiSimulator

    measure = BEHAVIOURS[measure_name]
    options = measure.options({})
    sim = TaichiSimulator(task, params, arch=arch, states=measure.sampling(options))
    sim.run(batch, poses, steps=50)  # compiles this variant outside the timing
    simulate, result = _median_seconds(partial(sim.run, batch, poses), repeats)
    describe, values = _median_seconds(
        partial(measure.describe, task, result, params, options), repeats
    )
    archive = values
    while n_rows(archive) < archive_rows:
        archive = concat(archive, values)
    novelty, _ = _median_seconds(
        partial(measure_novelty, measure, options, values, archive, 15), repeats
    )
    return {
        "simulation": simulate,
        "describe": describe,
        "novelty": novelty,
        "generation": simulate + describe + novelty,
        "archive_rows": n_rows(archive),
    }


def format_behaviours(result: dict[str, Any]) -> str:
    """A table of :func:`bench_behaviours`'s result."""
    lines = [
        f"paper-size generation ({result['genomes']} genomes x {result['trials']} trials x "
        f"{result['steps']} steps, committed evolved populations; archive "
        f"{result['archive_rows']} rows), seconds:",
        "task         measure        simulation  describe  novelty  generation  ratio",
    ]
    for task, rows in result["tasks"].items():
        for name, r in rows.items():
            lines.append(
                f"{task:<12} {name:<14} {r['simulation']:>10.2f} {r['describe']:>9.3f} "
                f"{r['novelty']:>8.3f} {r['generation']:>11.2f}  x{r['ratio']:.2f}"
            )
    return "\n".join(lines)
