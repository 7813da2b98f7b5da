"""Minimal criteria novelty search, MCNS (Lehman & Stanley 2010; the paper's §2.2): novelty
search in which an individual that fails a fixed, domain-given criterion scores 0, so it is not
selected for reproduction.

- The criterion is on the task fitness: an individual meets it when its fitness is at least
  ``search.minimal_criterion`` (the same ">=" as PMCNS's Eq. 10; 0, the default, lets everyone
  through, which is novelty search). On sharing, 0.18 = 0.9 / 5 is one robot of five alive at
  the end, on average over the trials (Eq. 6): the report's "viable".
- An individual that meets it scores its novelty (Eq. 1); any other scores 0.
- **Nobody meets it**: every score is 0. The paper's §2.2 describes this case: "if no
  individuals are found that meet the minimal criteria, search is effectively random". So it is
  here, by NEAT's own tie rules (docs/evolution.md): with every score 0 the species get
  offspring in proportion to their sizes and every tournament is won by its first, uniformly
  drawn, entrant. The run is not reseeded; the record's ``meets`` says how many met it.
- Novelty is computed, and the archive grows, for every individual, met or not, as PMCNS does
  (§5.1), so the archive holds where the search has been.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from swarmtai.search.strategies.base import Generation, unit_interval
from swarmtai.search.strategies.novelty_search import NoveltyBased


def mcns_scores(
    novelty_scores: npt.NDArray[np.float64], fitness: npt.NDArray[np.float64], criterion: float
) -> npt.NDArray[np.float64]:
    """Novelty for individuals whose fitness is at least ``criterion``, 0 for the others
    (all 0 when nobody meets it)."""
    return np.where(fitness >= criterion, novelty_scores, 0.0)


@dataclass(frozen=True)
class McnsOptions:
    """MCNS's key of ``[search]``."""

    minimal_criterion: float = 0.0
    """The fitness an individual needs to score its novelty (fitness is normalised to [0, 1])."""

    def __post_init__(self) -> None:
        unit_interval(self, "minimal_criterion")


class Mcns(NoveltyBased):
    """Novelty for those that meet a fixed criterion on fitness (module docstring)."""

    name = "mcns"
    label = "MCNS"
    source = "Lehman & Stanley 2010, in the paper's §2.2"
    Options = McnsOptions

    meets: int | None = None
    """How many individuals of the generation scored last met the criterion."""

    def score(self, generation: Generation, rng: np.random.Generator) -> npt.NDArray[np.float64]:
        """The novelty of those who meet the criterion, 0 for the others."""
        novelty = self.novelty(generation, rng)
        criterion = self.options.minimal_criterion
        self.meets = int(np.count_nonzero(generation.fitness >= criterion))
        return mcns_scores(novelty, generation.fitness, criterion)

    def record(self) -> dict[str, Any]:
        """The criterion as ``mc``, and how many met it."""
        return {**super().record(), "mc": self.options.minimal_criterion, "meets": self.meets}
