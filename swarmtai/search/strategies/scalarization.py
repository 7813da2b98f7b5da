"""Linear scalarization of fitness and novelty (paper §5.2, Eq. 11-12), with the novelty weight
rho constant (the paper's 0.75) or changing over the run (§6.1, :mod:`swarmtai.search.schedule`).

score = (1 - rho) fit_n + rho nov_n, fitness and novelty each min-max normalised within the
population (Eq. 11; 0 for everyone where max = min). The rho of generation g is fixed before g
is scored; the adaptive schedule then sees g's best fitness.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from swarmtai.errors import SwarmtaiError
from swarmtai.search.novelty import Archive
from swarmtai.search.schedule import RHO_SCHEDULES, RhoSchedule
from swarmtai.search.strategies.base import Generation, SearchContext, unit_interval
from swarmtai.search.strategies.novelty_search import NoveltyBased


def min_max(values: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """(v - min) / (max - min) within the population; 0 everywhere when max = min (Eq. 11)."""
    low, high = float(values.min()), float(values.max())
    if high == low:
        return np.zeros_like(values, np.float64)
    return (values - low) / (high - low)


def scalarization_scores(
    novelty_scores: npt.NDArray[np.float64], fitness: npt.NDArray[np.float64], rho: float
) -> npt.NDArray[np.float64]:
    """(1 - rho) * normalised fitness + rho * normalised novelty (paper Eq. 12)."""
    return (1.0 - rho) * min_max(fitness) + rho * min_max(novelty_scores)


@dataclass(frozen=True)
class ScalarizationOptions:
    """Scalarization's keys of ``[search]`` (§5.2, §6.1)."""

    rho: float = 0.75
    """The constant novelty weight (§5.2), and the adaptive schedule's first."""
    rho_schedule: str = "constant"
    """How rho changes: constant (rho), linear (rho_start to rho_end) or adaptive (from rho,
    within [rho_start, rho_end]; swarmtai.search.schedule)."""
    rho_start: float = 1.0
    rho_end: float = 0.5
    rho_step: float = 0.05
    rho_patience: int = 5

    def __post_init__(self) -> None:
        if self.rho_schedule not in RHO_SCHEDULES:
            raise SwarmtaiError(
                f"search.rho_schedule must be one of {', '.join(RHO_SCHEDULES)}, "
                f"got {self.rho_schedule!r}"
            )
        if not 1 <= self.rho_patience <= 100_000:
            raise SwarmtaiError(
                f"search.rho_patience must be in 1..100000, got {self.rho_patience}"
            )
        unit_interval(self, "rho", "rho_start", "rho_end", "rho_step")
        low, high = self.bounds
        if self.rho_schedule == "adaptive" and not low <= self.rho <= high:
            raise SwarmtaiError(  # refused, not clamped: the run would start where asked
                f"search.rho = {self.rho:g} lies outside the adaptive schedule's range "
                f"[{low:g}, {high:g}] (search.rho_start, search.rho_end); the schedule starts at "
                "rho and keeps it within that range"
            )

    @property
    def bounds(self) -> tuple[float, float]:
        """The adaptive schedule's range of rho."""
        return min(self.rho_start, self.rho_end), max(self.rho_start, self.rho_end)


class Scalarization(NoveltyBased):
    """A weighted sum of normalised fitness and novelty (module docstring)."""

    name = "scalarization"
    label = "Scal"
    source = "paper §5.2, Eq. 11-12; dynamic weights §6.1"
    Options = ScalarizationOptions
    format_1 = True
    exclusive = ("rho_schedule",)

    def __init__(self, context: SearchContext, options: ScalarizationOptions) -> None:
        super().__init__(context, options)
        self.schedule = RhoSchedule(
            kind=options.rho_schedule,
            rho=options.rho,
            rho_start=options.rho_start,
            rho_end=options.rho_end,
            step=options.rho_step,
            patience=options.rho_patience,
            generations=context.generations,
        )
        self.rho: float | None = None
        """The rho of the generation scored last."""

    @classmethod
    def label_suffix(cls, search: Mapping[str, Any]) -> str:
        """A schedule other than the constant one: ``-linear``, ``-adaptive``."""
        schedule = search.get("rho_schedule", "constant")
        return "" if schedule == "constant" else f"-{schedule}"

    def rho_of(self, generation: int) -> float:
        """The novelty weight of ``generation``."""
        return self.schedule.value(generation)

    def score(self, generation: Generation, rng: np.random.Generator) -> npt.NDArray[np.float64]:
        """Eq. 12 with this generation's rho; then the schedule sees its best fitness."""
        novelty = self.novelty(generation, rng)
        self.rho = self.rho_of(generation.number)
        self.schedule.observe(float(np.max(generation.fitness)))
        return scalarization_scores(novelty, generation.fitness, self.rho)

    def record(self) -> dict[str, Any]:
        return {**super().record(), "rho": self.rho}

    def state(self) -> dict[str, Any]:
        """The adaptive schedule's state (rho, best fitness, generations without a new best);
        nothing for the others, which are functions of the generation."""
        return self.schedule.state() or {}

    def restore(self, state: Mapping[str, Any], archive: Archive | None) -> None:
        super().restore(state, archive)
        self.schedule.restore(dict(state) if state else None)

    @classmethod
    def check_state(cls, state: Mapping[str, Any], options: Any) -> str | None:
        if options.rho_schedule != "adaptive":
            return None
        low, high = options.bounds
        rho, best, stalled = state.get("rho"), state.get("best"), state.get("stalled")
        if (
            not _number(rho)
            or not low <= rho <= high
            or not (best is None or (_number(best) and 0.0 <= best <= 1.0))
            or isinstance(stalled, bool)
            or not isinstance(stalled, int)
            or not 0 <= stalled < options.rho_patience
        ):
            return (
                f"bad rho schedule state {dict(state)!r} (rho in [{low:g}, {high:g}], "
                f"stalled in 0..{options.rho_patience - 1})"
            )
        return None

    @classmethod
    def state_from_format_1(cls, stored: Mapping[str, Any]) -> dict[str, Any]:
        return dict(stored.get("schedule") or {})


def _number(value: Any) -> bool:
    return (
        not isinstance(value, bool) and isinstance(value, (int, float)) and bool(np.isfinite(value))
    )
