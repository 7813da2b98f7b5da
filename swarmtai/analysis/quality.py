"""Quality-diversity measures of any run, whatever its method: the best fitness found in each
cell of one fixed grid over the task's behaviour, its QD-score and its coverage (Mouret & Clune
2015; Pugh, Soros & Stanley 2016), computed from the population files.

- **The grid** is the task's ``exploration`` behaviour over its first two components (sharing:
  b_simple's survivors / N x mean energy / Emax, the paper's Fig. 8), ``BINS`` = 10 cells per
  axis over [0, 1], a value in cell ``floor(v * BINS)`` clipped to the grid -- the grid of
  ``sharing-map-elites``, so MAP-Elites' own grid and this measure agree cell for cell.
- **Every evaluated individual counts**, of every generation, with its fitness in evolution (the
  trial mean of ``run.trials`` trials, as MAP-Elites inserts it). The grid keeps each cell's
  highest fitness.
- **QD-score**: the sum of the cells' best fitness (fitness lies in [0, 1], so no offset is
  needed); **coverage**: the share of cells with any individual.

A method's heat map pools its runs: each cell's best fitness over all of them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from swarmtai.runs.read import Run

BINS = 10
"""Cells per axis of the measures' grid."""


def cell_index(points: npt.NDArray[np.float64], bins: int = BINS) -> npt.NDArray[np.int64]:
    """(N, 2) cell indices of (N, 2) points in [0, 1]^2: ``floor(v * bins)`` clipped."""
    return np.clip(np.floor(np.asarray(points, np.float64) * bins), 0, bins - 1).astype(np.int64)


def best_per_cell(
    points: npt.NDArray[np.float64], fitness: npt.NDArray[np.float64], bins: int = BINS
) -> npt.NDArray[np.float64]:
    """(bins, bins) the highest fitness of the points in each cell, indexed [x-bin, y-bin];
    NaN where no point fell."""
    grid = np.full((bins, bins), -np.inf)
    index = cell_index(points, bins)
    np.maximum.at(grid, (index[:, 0], index[:, 1]), np.asarray(fitness, np.float64))
    grid[np.isneginf(grid)] = np.nan
    return grid


def run_grid(run: Run, behaviour: str, bins: int = BINS) -> npt.NDArray[np.float64]:
    """:func:`best_per_cell` of every individual ``run`` evaluated, over the first two
    components of ``behaviour``."""
    points = run.behaviours(behaviour)[..., :2].reshape(-1, 2)
    fitness = np.concatenate([f for f, _ in run.fitness_complexity()])
    return best_per_cell(points, fitness, bins)


def pooled_grid(grids: Sequence[npt.NDArray[np.float64]]) -> npt.NDArray[np.float64]:
    """Each cell's best over several grids (NaN where every one is empty)."""
    stack = np.stack([np.where(np.isnan(g), -np.inf, g) for g in grids])
    best = stack.max(axis=0)
    return np.where(np.isneginf(best), np.nan, best)


@dataclass(frozen=True)
class QualityDiversity:
    """A grid's QD-score and coverage."""

    qd_score: float
    coverage: float
    """The share of cells filled, in [0, 1]."""

    @classmethod
    def of(cls, grid: npt.NDArray[np.float64]) -> QualityDiversity:
        filled = ~np.isnan(grid)
        return cls(float(np.sum(grid[filled])), float(filled.mean()))


def method_measures(
    runs: Sequence[Run], behaviour: str, bins: int = BINS
) -> tuple[list[QualityDiversity], npt.NDArray[np.float64]]:
    """Each run's measures, and the method's pooled grid (its heat map)."""
    grids = [run_grid(r, behaviour, bins) for r in runs]
    return [QualityDiversity.of(g) for g in grids], pooled_grid(grids)
