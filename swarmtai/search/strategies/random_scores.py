"""Random evolution, the paper's baseline: every individual's score is drawn from U(0, 1), so
selection ignores what the controller does (paper §3.2, "Random")."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from swarmtai.search.strategies.base import Generation, Strategy


class RandomScores(Strategy):
    """Scores drawn uniformly from [0, 1)."""

    name = "random"
    label = "Random"
    source = "paper §3.2"
    format_1 = True

    def score(self, generation: Generation, rng: np.random.Generator) -> npt.NDArray[np.float64]:
        """One U(0, 1) draw per individual, in order, from the scoring generator."""
        return np.asarray(rng.random(generation.fitness.shape[0]), np.float64)
