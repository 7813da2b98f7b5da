"""Evaluate genomes on a task: simulate a batch, then turn its records into scores.

:func:`evaluate` is where a task meets a simulator: the evolution loop (every generation and
its post-evaluation), ``swarmtai evaluate``, ``replay`` and the calibration call it to get the
fitness and behaviours of many genomes at once (paper §3.2, §4.2: the harmonic mean over
trials).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import numpy.typing as npt

from swarmtai.neat.genome import Genome
from swarmtai.neat.phenotype import Phenotype, compile_genome
from swarmtai.tasks.base import Task, combine_trials
from swarmtai.world.layout import WorldSpec
from swarmtai.world.params import SimParams
from swarmtai.world.result import SimResult


class Simulator(Protocol):
    """What both simulators offer (:class:`~swarmtai.sim.taichi_sim.TaichiSimulator`,
    :class:`~swarmtai.sim.reference.ReferenceSimulator`): a world and its parameters. They know
    nothing of tasks; this module joins the two."""

    spec: WorldSpec
    params: SimParams

    def run(
        self,
        phenotypes: Sequence[Phenotype],
        poses: npt.NDArray[np.float64],
        *,
        steps: int | None = None,
        trace: bool = False,
    ) -> SimResult:
        """Simulate every genome in every trial: poses (T, R, 3) shared by all genomes, or
        (G, T, R, 3), each genome's own trials."""


@dataclass(frozen=True)
class Evaluation:
    """Scores of G genomes over T trials."""

    trial_fitness: npt.NDArray[np.float64]
    """(G, T) task fitness of every trial."""
    fitness: npt.NDArray[np.float64]
    """(G,) the trials combined: by the harmonic mean (paper §3.2), or the arithmetic mean
    (``run.trial_mean = "arithmetic"``)."""
    behaviours: dict[str, npt.NDArray[np.float64]]
    """Every behaviour characterisation of the task: name -> (G, D)."""
    result: SimResult


def evaluate(
    task: Task,
    simulator: Simulator,
    genomes: Sequence[Genome],
    poses: npt.NDArray[np.float64],
    *,
    trace: bool = False,
    trial_mean: str = "harmonic",
) -> Evaluation:
    """Simulate ``genomes`` in the trials ``poses`` ((T, R, 3) or (G, T, R, 3)) and score them
    with ``task``'s fitness (its trials combined by ``trial_mean``) and behaviours."""
    phenotypes = [compile_genome(g) for g in genomes]
    return evaluate_phenotypes(
        task, simulator, phenotypes, poses, trace=trace, trial_mean=trial_mean
    )


def evaluate_phenotypes(
    task: Task,
    simulator: Simulator,
    phenotypes: Sequence[Phenotype],
    poses: npt.NDArray[np.float64],
    *,
    trace: bool = False,
    trial_mean: str = "harmonic",
) -> Evaluation:
    """:func:`evaluate` for phenotypes compiled already."""
    if simulator.spec.name != task.name:
        raise ValueError(f"a {simulator.spec.name} simulator cannot score the {task.name} task")
    params = simulator.params
    result = simulator.run(phenotypes, poses, trace=trace)
    trial_fitness = task.trial_fitness(result, params)
    return Evaluation(
        trial_fitness=trial_fitness,
        fitness=combine_trials(trial_fitness, trial_mean),
        behaviours=task.behaviours(result, params),
        result=result,
    )
