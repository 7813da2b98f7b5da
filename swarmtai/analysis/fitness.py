"""Fitness over time and between methods (paper Fig. 2, 6, 11 and their box plots)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from swarmtai.runs.read import Run


def best_so_far(runs: Sequence[Run]) -> npt.NDArray[np.float64]:
    """(runs, generations) post-evaluated best-so-far fitness; shorter runs are padded with NaN."""
    length = max(r.generations for r in runs)
    out = np.full((len(runs), length), np.nan)
    for i, run in enumerate(runs):
        out[i, : run.generations] = run.column("best_so_far")
    return out


def highest_fitness(runs: Sequence[Run]) -> npt.NDArray[np.float64]:
    """(runs,) the highest post-evaluated fitness each run reached (its final best so far)."""
    return np.array([float(np.nanmax(r.column("best_so_far"))) for r in runs])


def first_reaching(values: npt.ArrayLike, levels: Sequence[float]) -> list[int | None]:
    """For each level, the first generation whose value reaches it (None: never), as Table 3
    counts generations on the best fitness in evolution."""
    v = np.asarray(values, float)
    return [int(np.argmax(v >= x)) if (v >= x).any() else None for x in levels]


@dataclass(frozen=True)
class MannWhitney:
    """A two-sided Mann-Whitney U test between two samples."""

    statistic: float
    p_value: float


def mann_whitney(a: npt.ArrayLike, b: npt.ArrayLike) -> MannWhitney:
    """Two-sided Mann-Whitney U test (scipy.stats.mannwhitneyu), as in the paper's §3.3."""
    from scipy.stats import mannwhitneyu

    result = mannwhitneyu(np.asarray(a, float), np.asarray(b, float), alternative="two-sided")
    return MannWhitney(float(result.statistic), float(result.pvalue))


def compare_methods(
    groups: Mapping[str, Sequence[Run]],
) -> list[tuple[str, str, MannWhitney]]:
    """Mann-Whitney U tests of the per-run highest fitness for every pair of methods."""
    names = list(groups)
    highest = {m: highest_fitness(groups[m]) for m in names}
    return [
        (a, b, mann_whitney(highest[a], highest[b]))
        for i, a in enumerate(names)
        for b in names[i + 1 :]
    ]


def per_generation_tests(
    a: Sequence[Run], b: Sequence[Run]
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Mann-Whitney U p-values of the best-so-far fitness of ``a`` against ``b`` at every
    generation both groups reached in every run (the paper's "from generation 5 to 40, p <
    0.01", §3.3), and the sign of the median difference (+1: ``a`` above). Both (G,)."""
    curves_a, curves_b = best_so_far(a), best_so_far(b)
    length = min(min(r.generations for r in a), min(r.generations for r in b))
    p_values = np.ones(length)
    sign = np.zeros(length)
    for g in range(length):
        x, y = curves_a[:, g], curves_b[:, g]
        p_values[g] = mann_whitney(x, y).p_value
        sign[g] = np.sign(np.median(x) - np.median(y))
    return p_values, sign
