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
- :func:`projection`, the fixed projection the rerun recording draws long behaviours with.

Importing it starts nothing (no Taichi, no rerun): the simulator is initialised only when a
simulation runs. The names here are kept stable; modules not named here may change.
"""

from __future__ import annotations

from swarmtai.analysis import plots
from swarmtai.analysis.collection import RunSet, load_runs, load_tasks, method_label
from swarmtai.analysis.complexity import complexity_table
from swarmtai.analysis.evidence import a12, a12_interval
from swarmtai.analysis.exploration import exploration_histogram
from swarmtai.analysis.fitness import best_so_far, compare_methods, highest_fitness, mann_whitney
from swarmtai.analysis.report import markdown_table, task_tables
from swarmtai.analysis.som import BehaviourMap, pooled_behaviours, train_map
from swarmtai.behaviours import BEHAVIOURS
from swarmtai.behaviours.values import SparseCounts
from swarmtai.neat.genome import Genome
from swarmtai.neat.genome_json import load_genome, load_population, save_genome
from swarmtai.observers import projection
from swarmtai.runs import Run, load_run
from swarmtai.tasks import TASKS, get_task

__all__ = [
    "BEHAVIOURS",
    "TASKS",
    "BehaviourMap",
    "Genome",
    "Run",
    "RunSet",
    "SparseCounts",
    "a12",
    "a12_interval",
    "best_so_far",
    "compare_methods",
    "complexity_table",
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
    "plots",
    "pooled_behaviours",
    "projection",
    "save_genome",
    "task_tables",
    "train_map",
]
