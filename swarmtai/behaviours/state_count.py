"""Combined state count (Gomes & Christensen, "Generic behaviour similarity measures for
evolutionary swarm robotics", GECCO 2013; docs/extensions.md): how often the swarm's robots were
in each discretised sensor-effector state.

- **Per trial.** Every ``every`` steps each robot's state vector (:mod:`swarmtai.world.states`:
  12 values in aggregation, 17 in sharing) is discretised into ``bins`` levels, rounding half up,
  and the combined state counted 1/N (N robots); a dead robot counts in the one "dead" state. The
  simulator keeps one key per robot and sample; the counting is done here, in NumPy.
- **Trials merged** by the mean: the counts summed key by key, divided by the number of trials.
- **Cutoff:** every state whose merged count is below ``cutoff`` times the genome's total
  (the number of samples) is dropped, without renormalising (the original's
  ``StateCountNovelty.filter``); the archive and population keep the filtered counts.
- **Distance:** Bray-Curtis, ``sum |a_s - b_s| / (sum A + sum B)`` over the union of states, in
  [0, 1] (``StateCountBrayCurtis``), or Euclidean ``sqrt(sum (a_s - b_s)^2)``
  (``StateCountNovelty``). Two empty counts are at distance 0 (the original's 0/0).

Defaults (docs/extensions.md): ``bins`` 3, ``every`` 5 steps and ``cutoff`` 0.05, the values
the author's own later code records; the distance Bray-Curtis.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
import numpy.typing as npt

from swarmtai.behaviours.base import Behaviour
from swarmtai.behaviours.values import SparseCounts, Values
from swarmtai.errors import SwarmtaiError
from swarmtai.world.params import SimParams
from swarmtai.world.result import SimResult
from swarmtai.world.states import StateSampling, max_bins, vector_size

if TYPE_CHECKING:
    import scipy.sparse as sp

DISTANCES = ("bray-curtis", "euclidean")


@dataclass(frozen=True)
class StateCountOptions:
    """``search.behaviour_options`` of ``state-count``."""

    every: int = 5
    """Steps between two samples of the robots' states (u)."""
    bins: int = 3
    """Levels each value is discretised into."""
    cutoff: float = 0.05
    """States below this fraction of a genome's total count are dropped."""
    distance: str = "bray-curtis"

    def __post_init__(self) -> None:
        if not 1 <= self.every <= 100_000:
            raise SwarmtaiError(f"search.behaviour_options.every must be >= 1, got {self.every}")
        if not 2 <= self.bins <= 1000:
            raise SwarmtaiError(
                f"search.behaviour_options.bins must be in 2..1000, got {self.bins} (and "
                "within what the task's state keys hold)"
            )
        if not 0.0 <= self.cutoff < 1.0:
            raise SwarmtaiError(
                f"search.behaviour_options.cutoff must lie in [0, 1), got {self.cutoff}"
            )
        if self.distance not in DISTANCES:
            raise SwarmtaiError(
                f"search.behaviour_options.distance must be one of {', '.join(DISTANCES)}, "
                f"got {self.distance!r}"
            )


def count_states(keys: npt.NDArray[np.int64], cutoff: float) -> SparseCounts:
    """(G, T, E, R) keys -> per genome the merged, filtered counts (module docstring): each key
    counts 1/R per robot and sample, the trials are averaged, states below ``cutoff`` x the total
    (E) dropped."""
    n_g, n_t, n_e, n_r = keys.shape
    rows = np.sort(keys.reshape(n_g, -1), axis=1)
    length = rows.shape[1]
    flat = rows.reshape(-1)
    new = np.ones(flat.size, bool)
    if flat.size:
        new[1:] = flat[1:] != flat[:-1]
        new[::length] = True  # every genome's first entry starts a run
    starts = np.flatnonzero(new)
    runs = np.diff(np.append(starts, flat.size))
    counts = runs / (n_r * n_t)
    genome = starts // max(length, 1)
    keep = counts >= cutoff * n_e
    indptr = np.concatenate([[0], np.cumsum(np.bincount(genome[keep], minlength=n_g))])
    return SparseCounts(indptr.astype(np.int64), flat[starts[keep]], counts[keep])


def _matrices(a: SparseCounts, b: SparseCounts) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Both counts as CSR matrices over the columns of the states either holds."""
    import scipy.sparse as sp  # imported when distances are first taken, not at start-up

    columns, inverse = np.unique(np.concatenate([a.keys, b.keys]), return_inverse=True)
    width = max(columns.size, 1)

    def matrix(c: SparseCounts, cols: npt.NDArray[np.int64]) -> sp.csr_matrix:
        return sp.csr_matrix((c.counts, cols, c.indptr), shape=(len(c), width))

    return matrix(a, inverse[: a.keys.size]), matrix(b, inverse[a.keys.size :])


def shared_minimum(a: SparseCounts, b: SparseCounts) -> npt.NDArray[np.float64]:
    """(len(a), len(b)) ``sum_s min(a_s, b_s)`` over the states both rows hold: for each state,
    the minimum of every pair of rows holding it (an exact brute force over sparse columns)."""
    ma, mb = (m.tocsc() for m in _matrices(a, b))
    out = np.zeros((len(a), len(b)))
    both = np.flatnonzero((np.diff(ma.indptr) > 0) & (np.diff(mb.indptr) > 0))
    for j in both.tolist():
        ra = ma.indices[ma.indptr[j] : ma.indptr[j + 1]]
        rb = mb.indices[mb.indptr[j] : mb.indptr[j + 1]]
        va = ma.data[ma.indptr[j] : ma.indptr[j + 1]]
        vb = mb.data[mb.indptr[j] : mb.indptr[j + 1]]
        out[np.ix_(ra, rb)] += np.minimum.outer(va, vb)
    return out


def bray_curtis(a: SparseCounts, b: SparseCounts) -> npt.NDArray[np.float64]:
    """(len(a), len(b)) Bray-Curtis distances: ``sum |a - b| = A + B - 2 sum min(a, b)``, over
    ``A + B``; 0 between two empty counts."""
    total = a.totals()[:, None] + b.totals()[None, :]
    differ = np.maximum(total - 2.0 * shared_minimum(a, b), 0.0)
    return np.divide(differ, total, out=np.zeros_like(total), where=total > 0)


def euclidean(a: SparseCounts, b: SparseCounts) -> npt.NDArray[np.float64]:
    """(len(a), len(b)) Euclidean distances over the union of states (a sparse product)."""
    ma, mb = _matrices(a, b)
    cross = np.asarray((ma @ mb.T).todense())
    sq_a = np.asarray(ma.multiply(ma).sum(axis=1)).reshape(-1, 1)
    sq_b = np.asarray(mb.multiply(mb).sum(axis=1)).reshape(1, -1)
    return np.sqrt(np.maximum(sq_a + sq_b - 2.0 * cross, 0.0))


class StateCount(Behaviour):
    """``state-count``: the combined state count (module docstring)."""

    name: ClassVar[str] = "state-count"
    sparse: ClassVar[bool] = True
    Options: ClassVar[type] = StateCountOptions

    def check_task(self, options: Any, task: Any) -> None:
        """A state of the task's V values in ``bins`` levels is one int64 key (the levels as
        base-``bins`` digits): ``bins ** V`` must stay below 2^63, so at most
        :func:`~swarmtai.world.states.max_bins` levels (13 for sharing, 38 for aggregation)."""
        size = vector_size(task.spec)
        most = max_bins(size)
        if options.bins > most:
            raise SwarmtaiError(
                f"search.behaviour_options.bins = {options.bins} is too many for {task.name}: "
                f"its states of {size} values pack into an int64 key for at most {most} levels"
            )

    source: ClassVar[str] = "combined state count (Gomes & Christensen, GECCO 2013)"

    def sampling(self, options: Any) -> StateSampling:
        return StateSampling(every=options.every, bins=options.bins)

    def check(self, options: Any, params: SimParams) -> None:
        if params.steps < options.every:
            raise SwarmtaiError(
                f"state-count samples every {options.every} steps; a trial of {params.steps} "
                "steps holds no sample"
            )

    def trials(self, task: Any, result: SimResult, params: SimParams, options: Any) -> Any:
        """The (G, T, E, R) state keys the simulator kept."""
        if result.state_keys is None:
            raise ValueError("state-count needs a simulator that keeps the state keys")
        return result.state_keys

    def merge(self, trials: Any, options: Any) -> Values:
        return count_states(trials, options.cutoff)

    def distances(self, queries: Values, points: Values, options: Any) -> npt.NDArray[np.float64]:
        assert isinstance(queries, SparseCounts)
        assert isinstance(points, SparseCounts)
        if options.distance == "euclidean":
            return euclidean(queries, points)
        return bray_curtis(queries, points)
