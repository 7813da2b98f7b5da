"""Pareto ranking turned into NEAT's scores, for the strategies with two objectives
(novelty-based multiobjectivisation, NSLC).

NSGA-II (Deb et al. 2002) orders individuals by the crowded-comparison operator: first by
non-dominated front, then, within a front, by crowding distance (larger first). NEAT selects on
one score per individual, under speciation and fitness sharing. The score used here keeps that
order exactly:

    score_i = (R - r_i) + c_i / m_i

- ``r_i`` is the individual's front (0 the non-dominated one) of the R fronts;
- ``c_i`` is how many members of its front have a strictly smaller crowding distance, ``m_i``
  the front's size, so the second term lies in [0, 1) and equal crowding scores equal.

Every score of front r lies in [R - r, R - r + 1): a tournament between two individuals is won
as NSGA-II's crowded comparison would win it (ties by NEAT's rule, the first drawn), and every
score is at least 1, so fitness sharing gives a species offspring by its members' mean layer.
That last part is where NEAT and NSGA-II differ: NSGA-II keeps the best of parents and offspring
(its elitist survival), NEAT replaces its generation, keeping its species' champions. The choice,
and that it is ours, is written down in docs/variants.md.

The sorting and the crowding distances are pymoo's (Blank & Deb 2020: ``NonDominatedSorting``,
``calc_crowding_distance``, every objective maximised here by sorting its negation); pymoo
normalises each objective's crowding by the front's range and gives a front's extreme points an
infinite distance.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from swarmtai.search.strategies.novelty_search import NoveltyBased


def pareto_fronts(objectives: npt.NDArray[np.float64]) -> list[npt.NDArray[np.int64]]:
    """The non-dominated fronts of (P, M) ``objectives``, all maximised: a list of index arrays,
    the first front first (pymoo's non-dominated sorting)."""
    from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting  # ~0.2 s: lazily

    values = np.asarray(objectives, np.float64)
    if values.shape[0] == 0:
        return []
    return [np.asarray(f, np.int64) for f in NonDominatedSorting().do(-values)]


def crowding_distances(objectives: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """(m,) crowding distances of one front's (m, M) objectives (pymoo's; extremes infinite;
    a front of one or two points: every distance infinite or 0 alike)."""
    from pymoo.operators.survival.rank_and_crowding.metrics import calc_crowding_distance

    values = np.asarray(objectives, np.float64)
    if values.shape[0] <= 2:
        return np.full(values.shape[0], np.inf)
    return np.asarray(calc_crowding_distance(-values), np.float64)


def pareto_scores(
    objectives: npt.NDArray[np.float64],
) -> tuple[npt.NDArray[np.float64], list[npt.NDArray[np.int64]]]:
    """(P,) the scores of the module docstring, and the fronts."""
    values = np.asarray(objectives, np.float64)
    fronts = pareto_fronts(values)
    scores = np.zeros(values.shape[0])
    layers = len(fronts)
    for r, front in enumerate(fronts):
        crowding = crowding_distances(values[front])
        below = (crowding[None, :] < crowding[:, None]).sum(axis=1)
        scores[front] = (layers - r) + below / len(front)
    return scores, fronts


class ParetoRanked(NoveltyBased):
    """A novelty-based strategy that scores by :func:`pareto_scores`, recording the fronts."""

    fronts: int | None = None
    """How many fronts the generation scored last had."""
    front_size: int | None = None
    """The size of its non-dominated front."""

    def rank(self, objectives: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """The Pareto scores of (P, M) ``objectives``, all maximised; the fronts recorded."""
        scores, fronts = pareto_scores(objectives)
        self.fronts, self.front_size = len(fronts), len(fronts[0])
        return scores

    def record(self) -> dict[str, Any]:
        """How many fronts, and the first one's size."""
        return {**super().record(), "fronts": self.fronts, "front_size": self.front_size}
