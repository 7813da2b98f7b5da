"""Novelty search with local competition, NSLC (Lehman & Stanley 2011): two objectives, novelty
and local competition, ranked by Pareto dominance and crowding distance as
:mod:`~swarmtai.search.strategies.pareto` describes.

- **The neighbourhood** of an individual is its k nearest behaviours (``search.k`` = 15) among
  the rest of the population and the archive, under the run's behaviour distance (component
  weights included). Equal distances are ordered population first, then archive, each in
  order.
- **Novelty** is the mean distance to them (Eq. 1).
- **Local competition** is the share of them the individual outperforms: whose fitness is
  strictly below its own (the archive keeps each entry's fitness at the time it was evaluated).
  With fewer than k others, the share runs over all of them; alone, it is 0.
- The archive grows as in novelty search (probability ``search.archive_probability`` each).

So an individual is not rewarded for being fit, but for being fitter than the individuals that
behave like it: a repertoire of behaviours, each as good as its niche allows.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import numpy.typing as npt

from swarmtai.search.novelty import Archive, neighbour_distances
from swarmtai.search.strategies.base import Generation
from swarmtai.search.strategies.pareto import ParetoRanked
from swarmtai.search.weighting import component_weights


def local_competition(
    distances: npt.NDArray[np.float64],
    fitness: npt.NDArray[np.float64],
    others_fitness: npt.NDArray[np.float64],
    k: int,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """(novelty, local competition) of P individuals from their (P, P + A) ``distances``
    (:func:`~swarmtai.search.novelty.neighbour_distances`), their ``fitness`` (P,) and the
    fitness of every column (P + A,): the mean distance to the k nearest others, and the share
    of them with a strictly lower fitness (module docstring; ties to the lower column)."""
    p, columns = distances.shape
    n_others = columns - 1
    if n_others < 1:
        return np.zeros(p), np.zeros(p)
    kk = min(k, n_others)
    nearest = np.argsort(distances, axis=1, kind="stable")[:, :kk]
    novelty = np.take_along_axis(distances, nearest, axis=1).mean(axis=1)
    beaten = np.asarray(fitness, np.float64)[:, None] > np.asarray(others_fitness)[nearest]
    return novelty, beaten.mean(axis=1)


class Nslc(ParetoRanked):
    """Pareto ranking on (novelty, local competition) (module docstring)."""

    name = "nslc"
    label = "NSLC"
    source = "Lehman & Stanley 2011 (novelty search with local competition); NSGA-II"
    keeps_fitness = True

    def score(self, generation: Generation, rng: np.random.Generator) -> npt.NDArray[np.float64]:
        """Pareto scores of (novelty, local competition); then the archive's draws."""
        c = self.context
        behaviours, fitness = generation.behaviours, np.asarray(generation.fitness, np.float64)
        if self._archive is None:
            self._archive = Archive.like(behaviours, keeps_fitness=True)
        archive = self._archive
        assert archive.fitness is not None
        factors = None
        if c.weights or c.scaling != "none":
            factors = component_weights(
                np.asarray(behaviours), np.asarray(archive.behaviours), c.weights, c.scaling
            )
        distances = neighbour_distances(
            c.measure, c.behaviour_options, behaviours, archive.behaviours, factors
        )
        novelty, competition = local_competition(
            distances, fitness, np.concatenate([fitness, archive.fitness]), c.k
        )
        archive.add(behaviours, generation.number, c.archive_probability, rng, fitness)
        return self.rank(np.stack([novelty, competition], axis=1))

    def restore(self, state: Mapping[str, Any], archive: Archive | None) -> None:
        """The archive's rows that count, with their fitness (validated before a resume)."""
        if archive is not None and archive.fitness is None:
            raise ValueError("an NSLC archive keeps each entry's fitness")
        super().restore(state, archive)
