"""Novelty search: the score is the individual's novelty against the population and the
archive (paper Eq. 1, §2.3), and :class:`NoveltyBased`, what every novelty-based strategy
shares: the archive, and novelty on the run's weighted behaviour.

Each generation the novelty of every individual is computed first, against the population and
the archive of earlier generations; then each individual joins the archive with probability
``search.archive_probability`` (0.02, §3.2), one draw per individual from the scoring
generator.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import numpy.typing as npt

from swarmtai.search.novelty import Archive, measure_novelty
from swarmtai.search.strategies.base import Generation, Strategy
from swarmtai.search.weighting import component_weights


class NoveltyBased(Strategy):
    """A strategy that computes novelty on the run's behaviour and keeps an archive."""

    uses_behaviour = True
    _archive: Archive | None = None

    @property
    def archive(self) -> Archive | None:
        return self._archive

    def novelty(self, generation: Generation, rng: np.random.Generator) -> npt.NDArray[np.float64]:
        """(P,) novelty of the generation's behaviours (Eq. 1; components weighted as
        ``search.behaviour_weights`` and ``behaviour_scaling`` say), then the archive's draws."""
        c = self.context
        behaviours = generation.behaviours
        if self._archive is None:
            self._archive = Archive.like(behaviours, keeps_fitness=self.keeps_fitness)
        factors = None
        if c.weights or c.scaling != "none":
            factors = component_weights(
                np.asarray(behaviours),
                np.asarray(self._archive.behaviours),
                c.weights,
                c.scaling,
            )
        scores = measure_novelty(
            c.measure,
            c.behaviour_options,
            behaviours,
            self._archive.behaviours,
            c.k,
            c.knn,
            factors,
        )
        fitness = generation.fitness if self.keeps_fitness else None
        self._archive.add(behaviours, generation.number, c.archive_probability, rng, fitness)
        return scores

    def restore(self, state: Mapping[str, Any], archive: Archive | None) -> None:
        """The archive's rows that count (None: none yet)."""
        self._archive = archive


class NoveltySearch(NoveltyBased):
    """Pure novelty search: the score is the novelty."""

    name = "novelty"
    label = "NS"
    source = "paper §2.3, Eq. 1 (Lehman & Stanley 2011)"
    format_1 = True

    def score(self, generation: Generation, rng: np.random.Generator) -> npt.NDArray[np.float64]:
        """The novelty of each individual."""
        return self.novelty(generation, rng)
