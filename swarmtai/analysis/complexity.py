"""Complexity of the simplest good solutions (paper Tables 2 and 3).

The tables' caption: for each fitness level, "the network complexity (sum of the number of
neurons and the number of connections) of the least complex individual with a fitness score
above a certain *Fitness level*", and "the average generation in which the least complex
individual was generated", averaged over the runs. Which individuals the minimum ranges over
the paper does not say, so both readings are computed (docs/reproduction.md, "Tables 2-3"):

- ``best`` -- each generation's best individual (highest fitness in evolution), the only one
  whose complexity the original code keeps (it saves each generation's best genome and logs no
  per-individual complexity); the paper's tables are compared with this reading first;
- ``all`` -- every individual of every generation: a minimum over about population-size times
  more noisy candidates, so earlier generations and lower complexities.

Per run and level: the least complex candidate whose fitness reaches the level, and the
generation it appeared in (the first, on ties of complexity); a table row averages both over
the runs that reached the level. Beside them, ours and not the paper's: the *first-reach*
generation, the first generation whose best fitness reaches the level (the same in both
readings, and a lower bound of either reading's generation by construction).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from swarmtai.analysis.fitness import first_reaching
from swarmtai.runs.read import Run

READINGS = ("best", "all")
"""Which individuals Tables 2-3 range over: each generation's best, or all (module docstring)."""


@dataclass(frozen=True)
class ComplexityRow:
    level: float
    runs_reaching: int
    mean_generation: float
    """NaN when no run reached the level."""
    mean_complexity: float
    """NaN when no run reached the level."""
    mean_first_reach: float = float("nan")
    """The mean first-reach generation (ours, not the paper's) over the same runs; NaN when no
    run reached the level or when it was not computed."""


def simplest(
    generations: Sequence[tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]], level: float
) -> tuple[int, int] | None:
    """(complexity, generation) of the least complex individual with fitness >= level, given
    each generation's (fitness, complexity) arrays; the first generation wins ties."""
    best: tuple[int, int] | None = None
    for g, (fitness, complexity) in enumerate(generations):
        ok = fitness >= level
        if ok.any():
            c = int(complexity[ok].min())
            if best is None or c < best[0]:
                best = (c, g)
    return best


def candidates(
    run: Run, reading: str = "all"
) -> list[tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]]]:
    """Each generation's (fitness, complexity) candidates: every individual (``all``, from the
    population files, read once) or the generation's best alone (``best``, from its record's
    ``best_fitness`` and ``best_complexity``)."""
    if reading == "all":
        return run.fitness_complexity()
    if reading != "best":
        raise ValueError(f"unknown reading {reading!r} (known: {', '.join(READINGS)})")
    return [
        (np.array([float(r["best_fitness"])]), np.array([int(r["best_complexity"])]))
        for r in run.records
    ]


def least_complex_per_run(
    runs: Sequence[Run], levels: Sequence[float], reading: str = "all"
) -> dict[float, list[tuple[int, int]]]:
    """Per level: (complexity, generation) of each run's least complex candidate with fitness
    >= level (:func:`candidates` of ``reading``), for the runs that reached it -- the per-run
    values behind one row of Tables 2-3 and the samples of the paper's Mann-Whitney test on
    complexity (§4.5). The fitness is the fitness in evolution (the run's trials combined), as
    the paper's tables use."""
    loaded = [candidates(run, reading) for run in runs]
    return {
        float(level): [x for x in (simplest(gens, level) for gens in loaded) if x is not None]
        for level in levels
    }


def first_reach_per_run(runs: Sequence[Run], levels: Sequence[float]) -> dict[float, list[int]]:
    """Per level: the first generation whose best fitness in evolution reaches it, for each run
    that reached it (ours, not the paper's: module docstring)."""
    firsts = [first_reaching(run.column("best_fitness"), levels) for run in runs]
    out: dict[float, list[int]] = {}
    for i, level in enumerate(levels):
        out[float(level)] = [g for g in (f[i] for f in firsts) if g is not None]
    return out


def complexity_rows(
    per_level: dict[float, list[tuple[int, int]]],
    levels: Sequence[float],
    first_reach: dict[float, list[int]] | None = None,
) -> list[ComplexityRow]:
    """One row per level from :func:`least_complex_per_run`'s result (and, when given,
    :func:`first_reach_per_run`'s): the runs that reached it, and the mean generation and
    complexity of their least complex candidates."""
    rows = []
    for level in levels:
        found = per_level[float(level)]
        firsts = [] if first_reach is None else first_reach[float(level)]
        rows.append(
            ComplexityRow(
                level=float(level),
                runs_reaching=len(found),
                mean_generation=float(np.mean([g for _, g in found])) if found else float("nan"),
                mean_complexity=float(np.mean([c for c, _ in found])) if found else float("nan"),
                mean_first_reach=float(np.mean(firsts)) if firsts else float("nan"),
            )
        )
    return rows


def complexity_table(
    runs: Sequence[Run], levels: Sequence[float], reading: str = "all"
) -> list[ComplexityRow]:
    """One row per fitness level, averaged over the runs that reached it, in ``reading``, with
    the mean first-reach generation beside."""
    return complexity_rows(
        least_complex_per_run(runs, levels, reading), levels, first_reach_per_run(runs, levels)
    )
