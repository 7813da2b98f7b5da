"""The public API: what notebooks and scripts use, importable from one place.

``from swarmtai import api`` (or ``from swarmtai.api import load_runs, plots, ...``) gives:

- runs: :func:`load_run` (one run directory: its records, populations, archive and best
  genomes), :class:`Run`;
- analysis of many runs (paper §3.3-3.5, §4.3-4.5): :func:`load_runs` / :func:`load_tasks`
  (a folder of runs grouped by method), :class:`RunSet`, :func:`method_label`,
  :func:`best_so_far`, :func:`highest_fitness`, :func:`mann_whitney`, :func:`compare_methods`,
  :func:`complexity_table`, :func:`exploration_histogram`, :func:`train_map` and
  :func:`pooled_behaviours` (Kohonen maps, Table 1), :func:`task_tables` and
  :func:`markdown_table` (the report's tables), :mod:`plots` (the paper's figures),
  :func:`a12` and :func:`a12_interval` (Vargha-Delaney effect sizes);
- genomes: :func:`load_genome`, :func:`save_genome`, :func:`load_population`, :class:`Genome`;
- tasks: :func:`get_task`, :data:`TASKS`;
- behaviour measures: :data:`BEHAVIOURS` (the registry: each measure's options, values and
  distance), :class:`SparseCounts` (a state count's values; ``Run.behaviour_values`` and
  ``Run.archive_behaviours`` read them from a run);
- :func:`projection`, the fixed projection the rerun recording draws long behaviours with;
- doing, not only reading: :func:`evaluate` (one genome on a task, as ``swarmtai evaluate``:
  a :class:`GenomeEvaluation`) and :func:`evolve` (a run of a preset, as ``swarmtai evolve``,
  read back as a :class:`Run`).

Importing it starts nothing (no Taichi, no rerun): the simulator is initialised only when a
simulation runs. The names here are kept stable; modules not named here may change.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Literal

from swarmtai.analysis import plots
from swarmtai.analysis.collection import RunSet, load_runs, load_tasks, method_label
from swarmtai.analysis.complexity import complexity_table
from swarmtai.analysis.evidence import a12, a12_interval
from swarmtai.analysis.exploration import exploration_histogram
from swarmtai.analysis.fitness import best_so_far, compare_methods, highest_fitness, mann_whitney
from swarmtai.analysis.quality import QualityDiversity, method_measures
from swarmtai.analysis.report_tables import markdown_table, task_tables
from swarmtai.analysis.som import BehaviourMap, pooled_behaviours, train_map
from swarmtai.assessment import GenomeEvaluation
from swarmtai.behaviours import BEHAVIOURS
from swarmtai.behaviours.values import SparseCounts
from swarmtai.evolve import evolve_run, refuse_on_resume, started_run
from swarmtai.neat.genome import Genome
from swarmtai.neat.genome_json import load_genome, load_population, save_genome
from swarmtai.observers import make_observers, projection
from swarmtai.runs.lifecycle import resumed_run
from swarmtai.runs.read import Run, load_run
from swarmtai.tasks import TASKS, get_task

__all__ = [
    "BEHAVIOURS",
    "TASKS",
    "BehaviourMap",
    "Genome",
    "GenomeEvaluation",
    "QualityDiversity",
    "Run",
    "RunSet",
    "SparseCounts",
    "a12",
    "a12_interval",
    "best_so_far",
    "compare_methods",
    "complexity_table",
    "evaluate",
    "evolve",
    "exploration_histogram",
    "get_task",
    "highest_fitness",
    "load_genome",
    "load_population",
    "load_run",
    "load_runs",
    "load_tasks",
    "mann_whitney",
    "markdown_table",
    "method_label",
    "method_measures",
    "plots",
    "pooled_behaviours",
    "projection",
    "refuse_on_resume",
    "save_genome",
    "started_run",
    "task_tables",
    "train_map",
]


def evaluate(
    genome: Genome | str | Path,
    task: str,
    *,
    trials: int = 10,
    seed: int = 0,
    start: Any = None,
    sim: Mapping[str, Any] | None = None,
    robots: int | None = None,
    measures: Literal["task", "all"] = "task",
    arch: str = "cpu",
) -> GenomeEvaluation:
    """Evaluate one genome on ``task`` (``"sharing"``, ``"aggregation"``), as ``swarmtai
    evaluate`` does: ``trials`` trials from seeded placements (``seed``) or all from ``start``
    ((robots, 3) x, y, theta); ``sim`` model values by name (``{"charge_distance": 0.02}``);
    ``measures="all"`` adds every behaviour measure registered for the task. ``genome`` is a
    :class:`Genome` or a genome file. Returns the fitness, the trials, the behaviours and the
    simulation's records (:class:`GenomeEvaluation`; ``.to_dict()`` is ``--json``'s object).
    """
    from swarmtai.assessment import evaluate_genome
    from swarmtai.typed import section_from_dict
    from swarmtai.world.params import SimParams

    if not isinstance(genome, Genome):
        genome = load_genome(genome)
    return evaluate_genome(
        genome,
        task,
        trials=trials,
        seed=seed,
        start=start,
        params=section_from_dict(SimParams, dict(sim or {}), "sim"),  # checked as --set is
        robots=robots,
        measures=measures,
        arch=arch,
    )


def evolve(
    preset: str,
    out: str | Path,
    *,
    seed: int | None = None,
    generations: int | None = None,
    population: int | None = None,
    trials: int | None = None,
    overrides: Sequence[str] = (),
    overwrite: bool = False,
    resume: bool = False,
    progress: bool = False,
    arch: str = "cpu",
) -> Run:
    """Run a preset into the run directory ``out``, as ``swarmtai evolve --preset`` does
    (``overrides``: ``"section.key=value"`` strings, as ``--set``), and read it back as a
    :class:`Run`. ``resume=True`` continues the run in ``out`` instead (with its stored
    configuration: the other arguments must be left out); ``progress=True`` prints the
    progress lines on stderr. Bad input is a :class:`~swarmtai.errors.SwarmtaiError`, raised
    before anything is written; the recording (run.rrd) is written as the preset asks.
    """
    out = Path(out)
    if resume:
        refuse_on_resume(
            {
                "seed": seed,
                "generations": generations,
                "population": population,
                "trials": trials,
                "overrides": overrides or None,
                "overwrite": overwrite or None,
            }
        )
        with resumed_run(out) as run:
            if not run.complete:
                evolve_run(
                    run, arch=arch, observers=make_observers(run.config, out, progress=progress)
                )
        return load_run(out)
    with started_run(
        preset,
        out,
        seed=seed,
        generations=generations,
        population=population,
        trials=trials,
        overrides=overrides,
        overwrite=overwrite,
        arch=arch,
    ) as run:
        evolve_run(run, arch=arch, observers=make_observers(run.config, out, progress=progress))
    return load_run(out)
