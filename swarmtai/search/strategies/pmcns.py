"""Progressive minimal criteria novelty search, PMCNS (paper §5.1, Eq. 9-10): novelty search
in which an individual whose fitness falls below a criterion that rises with the population's
fitness scores 0.

- mc_0 = 0, so every controller of the initial population meets it;
- from generation 1, mc_g = mc_{g-1} + max(0, (v_g - mc_{g-1}) S), v_g the P-th percentile of
  the generation's fitness (Eq. 9; P = ``search.pmcns_percentile`` = 0.5, S =
  ``search.pmcns_smoothing`` = 0.25, §5.1): the criterion only ever rises;
- an individual with fitness >= mc_g scores its novelty, any other 0 (Eq. 10).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from swarmtai.search.novelty import Archive
from swarmtai.search.strategies.base import Generation, unit_interval
from swarmtai.search.strategies.novelty_search import NoveltyBased


def minimal_criterion(
    previous: float, fitness: npt.NDArray[np.float64], percentile: float, smoothing: float
) -> float:
    """mc_g = mc_{g-1} + max(0, (v_g - mc_{g-1}) S), v_g the P-th percentile of the population's
    fitness (paper Eq. 9); the criterion only ever rises."""
    v = float(np.percentile(fitness, 100.0 * percentile))
    return previous + max(0.0, (v - previous) * smoothing)


def pmcns_scores(
    novelty_scores: npt.NDArray[np.float64], fitness: npt.NDArray[np.float64], mc: float
) -> npt.NDArray[np.float64]:
    """Novelty for individuals whose fitness meets the criterion, 0 otherwise (paper Eq. 10)."""
    return np.where(fitness >= mc, novelty_scores, 0.0)


@dataclass(frozen=True)
class PmcnsOptions:
    """PMCNS's keys of ``[search]`` (§5.1)."""

    pmcns_percentile: float = 0.5
    """P: the percentile of the population's fitness the criterion moves towards."""
    pmcns_smoothing: float = 0.25
    """S: the share of the distance to it covered each generation."""

    def __post_init__(self) -> None:
        unit_interval(self, "pmcns_percentile", "pmcns_smoothing")


class Pmcns(NoveltyBased):
    """Novelty above a progressive minimal criterion on fitness (module docstring)."""

    name = "pmcns"
    label = "PMCNS"
    source = "paper §5.1, Eq. 9-10"
    Options = PmcnsOptions
    format_1 = True
    exclusive = ()

    mc: float = 0.0
    """The criterion of the generation scored last."""

    def score(self, generation: Generation, rng: np.random.Generator) -> npt.NDArray[np.float64]:
        """The novelty of those who meet the criterion, 0 for the others (Eq. 10)."""
        novelty = self.novelty(generation, rng)
        if generation.number > 0:  # mc_0 = 0 for the initial population (§5.1)
            o = self.options
            self.mc = minimal_criterion(
                self.mc, generation.fitness, o.pmcns_percentile, o.pmcns_smoothing
            )
        return pmcns_scores(novelty, generation.fitness, self.mc)

    def record(self) -> dict[str, Any]:
        return {**super().record(), "mc": self.mc}

    def state(self) -> dict[str, Any]:
        """The criterion."""
        return {"mc": self.mc}

    def restore(self, state: Mapping[str, Any], archive: Archive | None) -> None:
        super().restore(state, archive)
        self.mc = float(state["mc"])

    @classmethod
    def check_state(cls, state: Mapping[str, Any], options: Any) -> str | None:
        mc = state.get("mc")
        if isinstance(mc, bool) or not isinstance(mc, (int, float)) or not np.isfinite(mc):
            return f"mc {mc!r} is not a number"
        return None

    @classmethod
    def state_from_format_1(cls, stored: Mapping[str, Any]) -> dict[str, Any]:
        return {"mc": stored["mc"]}
