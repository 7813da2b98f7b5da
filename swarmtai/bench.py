"""``swarmtai bench sim``: throughput of the Taichi step beside the NumPy reference.

Both run the same work: the paper's batch (200 genomes x 10 trials x 2500 steps) of random
initial fully connected genomes. The reference is far slower, so it runs a slice of that batch
(``reference_worlds`` worlds x ``reference_steps`` steps) and its rate is robot-steps per second
of that slice. Two populations are measured, because dead and stopped robots are cheap:

- ``random``: random initial genomes, the normal energy model (the figure the targets quote);
- ``moving``: the same genomes with the stop output disabled (o2 bias -10) and no energy drain,
  so every robot stays alive and drives for the whole trial.
"""

from __future__ import annotations

import dataclasses
import time
from typing import Any

import numpy as np

from swarmtai.neat.genome import Genome, fully_connected
from swarmtai.neat.phenotype import compile_genome, flatten
from swarmtai.sim import reference
from swarmtai.sim.params import SimParams
from swarmtai.tasks import get_task
from swarmtai.tasks.placement import random_poses


def _never_stop(genome: Genome) -> Genome:
    """The genome with its stop output's bias set to -10 (o2 = sigmoid(-10) < 0.5)."""
    stop_id = genome.n_inputs + 2
    nodes = tuple(
        dataclasses.replace(n, bias=-10.0) if n.id == stop_id else n for n in genome.nodes
    )
    return dataclasses.replace(genome, nodes=nodes)


def bench_sim(
    *,
    arch: str = "cpu",
    genomes: int = 200,
    trials: int = 10,
    steps: int = 2500,
    reference_worlds: int = 2,
    reference_steps: int = 200,
    seed: int = 0,
    tasks: tuple[str, ...] = ("aggregation", "sharing"),
) -> dict[str, Any]:
    """Measure robot-steps per second of both simulators on both tasks (see module docstring)."""
    from swarmtai.sim.taichi_sim import TaichiSimulator

    out: dict[str, Any] = {
        "arch": arch,
        "genomes": genomes,
        "trials": trials,
        "steps": steps,
        "reference_worlds": reference_worlds,
        "reference_steps": reference_steps,
    }
    for name in tasks:
        task = get_task(name)
        params = SimParams(steps=steps)
        rng = np.random.default_rng(seed)
        population: list[Genome] = [
            fully_connected(task.n_inputs, task.n_outputs, rng) for _ in range(genomes)
        ]
        poses = random_poses(trials, task.n_robots, params, rng, avoid_station=task.sharing)
        cases = {
            "random": (population, params),
            "moving": (
                [_never_stop(g) for g in population],
                dataclasses.replace(params, drain_idle=0.0, drain_motor=0.0),
            ),
        }
        row: dict[str, Any] = {"robots": task.n_robots}
        for case, (members, case_params) in cases.items():
            phenotypes = [compile_genome(g) for g in members]
            batch = flatten(phenotypes)
            sim = TaichiSimulator(task, case_params, arch=arch)
            sim.run(batch, poses, steps=2)  # compile (or load from the offline cache)
            start = time.perf_counter()
            sim.run(batch, poses, steps=steps)
            seconds = time.perf_counter() - start
            work = genomes * trials * task.n_robots * steps
            rate = work / seconds
            n_ref_genomes = max(1, reference_worlds // trials)
            ref_trials = min(trials, reference_worlds)
            start = time.perf_counter()
            reference.simulate(
                task,
                case_params,
                phenotypes[:n_ref_genomes],
                poses[:ref_trials],
                steps=reference_steps,
            )
            ref_seconds = time.perf_counter() - start
            ref_rate = n_ref_genomes * ref_trials * task.n_robots * reference_steps / ref_seconds
            prefix = "" if case == "random" else "moving_"
            row[f"{prefix}taichi_robot_steps_per_s"] = rate
            row[f"{prefix}reference_robot_steps_per_s"] = ref_rate
            row[f"{prefix}ratio"] = rate / ref_rate
            row[f"{prefix}taichi_seconds"] = seconds
        out[name] = row
    return out


def format_sim(result: dict[str, Any]) -> str:
    """A human-readable table of :func:`bench_sim`'s result."""
    lines = [
        f"bench sim on {result['arch']}: {result['genomes']} genomes x {result['trials']} trials "
        f"x {result['steps']} steps (reference: {result['reference_worlds']} worlds x "
        f"{result['reference_steps']} steps)",
        f"{'task':<12}{'case':<8}{'taichi M/s':>12}{'reference k/s':>15}{'ratio':>9}{'seconds':>9}",
    ]
    for name in ("aggregation", "sharing"):
        if name not in result:
            continue
        row = result[name]
        for case, prefix in (("random", ""), ("moving", "moving_")):
            lines.append(
                f"{name:<12}{case:<8}{row[prefix + 'taichi_robot_steps_per_s'] / 1e6:>12.2f}"
                f"{row[prefix + 'reference_robot_steps_per_s'] / 1e3:>15.2f}"
                f"{row[prefix + 'ratio']:>9.0f}{row[prefix + 'taichi_seconds']:>9.2f}"
            )
    return "\n".join(lines)
