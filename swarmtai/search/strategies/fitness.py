"""Fitness-based NEAT: the score is the task's combined fitness (paper §3.2, §4.2, "Fit")."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from swarmtai.search.strategies.base import Generation, Strategy


class Fitness(Strategy):
    """Selection on the combined task fitness."""

    name = "fitness"
    label = "Fit"
    source = "paper §3.2 (F_a, Eq. 2) and §4.2 (F_s, Eq. 6)"
    format_1 = True

    def score(self, generation: Generation, rng: np.random.Generator) -> npt.NDArray[np.float64]:
        """The fitness itself (a copy)."""
        return np.asarray(generation.fitness, np.float64).copy()
