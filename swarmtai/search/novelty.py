"""Novelty: sparseness in behaviour space (paper Eq. 1, after Lehman & Stanley 2011).

The novelty of an individual is the mean Euclidean distance to its k = 15 nearest neighbours in
(the population without itself) united with the archive of earlier behaviours. The archive is
unbounded; each evaluated individual joins it with probability 0.02 (paper §3.2).

Nearest neighbours come from scikit-learn: a BallTree in low dimensions, brute force from
``BRUTE_FROM_DIMENSION`` up, where it is measurably faster (docs/performance.md: at 50-100
dimensions brute force takes 17-23 ms against 125-360 ms for the tree). Both return the same
distances, so the choice never changes a score.

Other behaviour measures (:mod:`swarmtai.behaviours`) bring their own distance: the combined
state count's Bray-Curtis or Euclidean over sparse counts, the average state's normalised
Manhattan. For them :func:`measure_novelty` computes every distance between the population and
population + archive exactly (a brute force; over sparse counts a tree is the wrong tool) and
takes the same mean of the k nearest (:func:`novelty_from_distances`). The archive holds vectors
or sparse counts alike.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from swarmtai.behaviours.base import Behaviour
from swarmtai.behaviours.values import (
    SparseCounts,
    Values,
    concat,
    from_arrays,
    n_rows,
    take,
    to_arrays,
)

BRUTE_FROM_DIMENSION = 20


def novelty(
    behaviours: npt.NDArray[np.float64],
    archive: npt.NDArray[np.float64],
    k: int,
    method: str = "auto",
) -> npt.NDArray[np.float64]:
    """(P,) novelty of each of the P behaviours (P, D) against the others and ``archive`` (A, D).

    Each individual's own point is excluded once; other individuals or archive entries with the
    same behaviour count as neighbours at distance 0. With fewer than k other points, the mean
    runs over all of them.
    """
    from sklearn.neighbors import BallTree, NearestNeighbors  # ~1.3 s import: lazily

    population = np.asarray(behaviours, np.float64)
    points = np.concatenate(
        [population, np.asarray(archive, np.float64).reshape(-1, population.shape[1])]
    )
    n_others = points.shape[0] - 1
    if n_others < 1:
        return np.zeros(population.shape[0])
    neighbours = min(k, n_others) + 1
    if method == "auto":
        method = "brute" if population.shape[1] >= BRUTE_FROM_DIMENSION else "balltree"
    if method == "balltree":
        dist, idx = BallTree(points).query(population, k=neighbours)
    elif method == "brute":
        dist, idx = (
            NearestNeighbors(n_neighbors=neighbours, algorithm="brute")
            .fit(points)
            .kneighbors(population)
        )
    else:
        raise ValueError(f"unknown k-NN method {method!r}")
    scores = np.empty(population.shape[0])
    for i in range(population.shape[0]):
        own = np.nonzero(idx[i] == i)[0]
        # drop the individual itself; if ties at distance 0 hid it, drop the farthest instead
        keep = np.delete(dist[i], own[0] if own.size else neighbours - 1)
        scores[i] = keep.mean()
    return scores


def novelty_from_distances(distances: npt.NDArray[np.float64], k: int) -> npt.NDArray[np.float64]:
    """(P,) novelty from the (P, P + A) distances of the P individuals to the population (its
    first P columns) and the archive: the mean of the k smallest, each individual's distance to
    itself left out (others at distance 0 count, as in :func:`novelty`)."""
    d = np.array(distances, np.float64)
    p = d.shape[0]
    d[np.arange(p), np.arange(p)] = np.inf
    n_others = d.shape[1] - 1
    if n_others < 1:
        return np.zeros(p)
    kk = min(k, n_others)
    return np.partition(d, kk - 1, axis=1)[:, :kk].mean(axis=1)


def measure_novelty(
    measure: Behaviour,
    options: Any,
    population: Values,
    archive: Values,
    k: int,
    method: str = "auto",
    factors: npt.NDArray[np.float64] | None = None,
) -> npt.NDArray[np.float64]:
    """(P,) novelty of ``population`` against itself and ``archive`` under ``measure``'s
    distance: the paper's Euclidean k-NN (:func:`novelty`) for its own characterisations, an
    exact brute force over the measure's distances otherwise (the sparse counts of the state
    count among them). ``factors``: component weights of vector behaviours
    (:mod:`swarmtai.search.weighting`)."""
    if not isinstance(population, SparseCounts) and factors is not None:
        population = np.asarray(population) * factors
        archive = np.asarray(archive).reshape(-1, population.shape[1]) * factors
    if getattr(measure, "euclidean", False):
        return novelty(np.asarray(population), np.asarray(archive), k, method)
    points = concat(population, archive) if n_rows(archive) else population
    return novelty_from_distances(measure.distances(population, points, options), k)


def neighbour_distances(
    measure: Behaviour,
    options: Any,
    population: Values,
    archive: Values,
    factors: npt.NDArray[np.float64] | None = None,
) -> npt.NDArray[np.float64]:
    """(P, P + A) every distance from the P individuals to the population (its first P
    columns, each individual's own distance infinite) and the archive, under ``measure``'s
    distance (Euclidean for the paper's characterisations, on components weighted by
    ``factors``), computed exactly: what local competition needs, which neighbours they are."""
    from scipy.spatial.distance import cdist

    if not isinstance(population, SparseCounts) and factors is not None:
        population = np.asarray(population) * factors
        archive = np.asarray(archive).reshape(-1, population.shape[1]) * factors
    points = concat(population, archive) if n_rows(archive) else population
    if getattr(measure, "euclidean", False):
        d = cdist(np.asarray(population, np.float64), np.asarray(points, np.float64))
    else:
        d = np.array(measure.distances(population, points, options), np.float64)
    p = d.shape[0]
    d[np.arange(p), np.arange(p)] = np.inf
    return d


def empty_like(values: Values) -> Values:
    """No rows, of the form of ``values``."""
    if isinstance(values, SparseCounts):
        return SparseCounts.empty()
    return np.zeros((0, np.asarray(values).shape[1]))


@dataclass
class Archive:
    """The novelty archive: behaviours (vectors, or sparse counts), the generation each entered,
    and, for a strategy that needs it (NSLC's local competition), each entry's fitness."""

    dimension: int
    behaviours: Values = field(default=None)  # type: ignore[assignment]
    generations: npt.NDArray[np.int64] = field(default=None)  # type: ignore[arg-type]
    fitness: npt.NDArray[np.float64] | None = None
    """(A,) the fitness each entry had when it was evaluated (None: not kept)."""

    def __post_init__(self) -> None:
        if self.behaviours is None:
            self.behaviours = np.zeros((0, self.dimension))
        if self.generations is None:
            self.generations = np.zeros(0, np.int64)

    @classmethod
    def like(cls, values: Values, *, keeps_fitness: bool = False) -> Archive:
        """An empty archive for behaviours of the form of ``values`` (keeping each entry's
        fitness if ``keeps_fitness``)."""
        dimension = 0 if isinstance(values, SparseCounts) else int(np.asarray(values).shape[1])
        fitness = np.zeros(0, np.float64) if keeps_fitness else None
        return cls(dimension, empty_like(values), fitness=fitness)

    def __len__(self) -> int:
        return n_rows(self.behaviours)

    def add(
        self,
        behaviours: Values,
        generation: int,
        probability: float,
        rng: np.random.Generator,
        fitness: npt.NDArray[np.float64] | None = None,
    ) -> int:
        """Add each behaviour with ``probability`` (one draw per individual, in order), with its
        ``fitness`` if the archive keeps it; return how many joined."""
        chosen = np.asarray(rng.random(n_rows(behaviours)) < probability, bool)
        self.behaviours = concat(self.behaviours, take(behaviours, chosen))
        self.generations = np.concatenate(
            [self.generations, np.full(int(chosen.sum()), generation, np.int64)]
        )
        if self.fitness is not None:
            if fitness is None:
                raise ValueError("this archive keeps each entry's fitness")
            self.fitness = np.concatenate([self.fitness, np.asarray(fitness, np.float64)[chosen]])
        return int(chosen.sum())

    def truncate(self, size: int) -> None:
        """Keep the first ``size`` entries (used when resuming from a checkpoint)."""
        self.behaviours = take(self.behaviours, np.arange(len(self)) < size)
        self.generations = self.generations[:size]
        if self.fitness is not None:
            self.fitness = self.fitness[:size]

    def to_arrays(self) -> dict[str, npt.NDArray[Any]]:
        """The arrays of ``archive.npz``: ``behaviours`` (or its sparse parts), ``generation``,
        and ``fitness`` where it is kept."""
        out = {**to_arrays(self.behaviours, "behaviours"), "generation": self.generations}
        if self.fitness is not None:
            out["fitness"] = self.fitness
        return out

    @classmethod
    def from_arrays(cls, stored: Mapping[str, npt.NDArray[Any]]) -> Archive:
        """The archive of :meth:`to_arrays`' arrays (as ``archive.npz`` holds them)."""
        rows = from_arrays(stored, "behaviours")
        if rows is None:
            raise ValueError("no behaviours in the archive's arrays")
        archive = cls.like(rows)
        archive.behaviours, archive.generations = rows, stored["generation"]
        if "fitness" in stored:
            archive.fitness = np.asarray(stored["fitness"], np.float64)
        return archive
