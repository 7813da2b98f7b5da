"""Novelty-based multiobjectivisation (Mouret 2011; the paper's §2.2): novelty and task fitness
as two objectives, ranked by Pareto dominance and crowding distance (NSGA-II), the rank made
NEAT's score as :mod:`~swarmtai.search.strategies.pareto` describes.

Novelty is computed, and the archive grows, as in novelty search (Eq. 1, §3.2). Mouret (2011)
found it "only led to marginally better results" than pure novelty search on a deceptive maze
(the paper's §2.2).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from swarmtai.search.strategies.base import Generation
from swarmtai.search.strategies.pareto import ParetoRanked


class NoveltyMultiobjective(ParetoRanked):
    """Pareto ranking on (fitness, novelty) (module docstring)."""

    name = "nsga-novelty"
    label = "NSGA"
    source = "Mouret 2011 (novelty-based multiobjectivisation), in the paper's §2.2; NSGA-II"

    def score(self, generation: Generation, rng: np.random.Generator) -> npt.NDArray[np.float64]:
        """Pareto scores of (fitness, novelty)."""
        novelty = self.novelty(generation, rng)
        objectives = np.stack([np.asarray(generation.fitness, np.float64), novelty], axis=1)
        return self.rank(objectives)
