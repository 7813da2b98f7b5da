"""Complexity of the simplest good solutions (paper Tables 2 and 3).

For each fitness level and each run: the least complex individual (neurons + enabled
connections) of any generation whose fitness reaches the level, and the generation it appeared
in (the first, on ties of complexity). The table averages both over the runs that reached the
level.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from swarmtai.runs import Run


@dataclass(frozen=True)
class ComplexityRow:
    level: float
    runs_reaching: int
    mean_generation: float
    """NaN when no run reached the level."""
    mean_complexity: float
    """NaN when no run reached the level."""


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


def least_complex_per_run(
    runs: Sequence[Run], levels: Sequence[float]
) -> dict[float, list[tuple[int, int]]]:
    """Per level: (complexity, generation) of each run's least complex individual with fitness
    >= level, for the runs that reached it -- the per-run values behind one row of Tables 2-3
    and the samples of the paper's Mann-Whitney test on complexity (§4.5). The fitness is the
    fitness in evolution (the harmonic mean of the run's trials), as the paper's tables use;
    each run reads its population files once (:meth:`Run.fitness_complexity`)."""
    loaded = [run.fitness_complexity() for run in runs]
    return {
        float(level): [x for x in (simplest(gens, level) for gens in loaded) if x is not None]
        for level in levels
    }


def complexity_rows(
    per_level: dict[float, list[tuple[int, int]]], levels: Sequence[float]
) -> list[ComplexityRow]:
    """One row per level from :func:`least_complex_per_run`'s result: the runs that reached
    it, and the mean generation and complexity of their least complex individuals."""
    rows = []
    for level in levels:
        found = per_level[float(level)]
        rows.append(
            ComplexityRow(
                level=float(level),
                runs_reaching=len(found),
                mean_generation=float(np.mean([g for _, g in found])) if found else float("nan"),
                mean_complexity=float(np.mean([c for c, _ in found])) if found else float("nan"),
            )
        )
    return rows


def complexity_table(runs: Sequence[Run], levels: Sequence[float]) -> list[ComplexityRow]:
    """One row per fitness level, averaged over the runs that reached it."""
    return complexity_rows(least_complex_per_run(runs, levels), levels)
