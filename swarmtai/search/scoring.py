"""Scoring modes: what NEAT selects on (docs/evolution.md). Task fitness is always computed too.

| mode          | score |
|---------------|-------|
| fitness       | the combined task fitness |
| random        | U(0, 1) per individual (the paper's random-evolution baseline, §3.2) |
| novelty       | novelty against population and archive (Eq. 1) |
| pmcns         | novelty if fitness >= mc_g, else 0 (Eq. 9-10, §5.1) |
| scalarization | (1 - rho) fit_n + rho nov_n, min-max normalised per population (Eq. 11-12) |

Novelty is computed on the run's behaviour measure (:mod:`swarmtai.behaviours`) with its own
distance, its vector components weighted (:mod:`~swarmtai.search.weighting`); scalarization's
rho follows ``search.rho_schedule`` (:mod:`~swarmtai.search.schedule`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from swarmtai.behaviours import BEHAVIOURS, Behaviour
from swarmtai.behaviours.values import Values
from swarmtai.search.novelty import Archive, measure_novelty
from swarmtai.search.schedule import RhoSchedule
from swarmtai.search.weighting import component_weights

if TYPE_CHECKING:
    from swarmtai.config import SearchSection

MODES = ("fitness", "random", "novelty", "pmcns", "scalarization")
NOVELTY_MODES = ("novelty", "pmcns", "scalarization")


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


@dataclass
class Scorer:
    """Turns one generation's fitness and behaviours into selection scores, keeping the state
    the modes need across generations (the archive and the PMCNS criterion)."""

    mode: str
    k: int = 15
    archive_probability: float = 0.02
    percentile: float = 0.5
    smoothing: float = 0.25
    rho: float = 0.75
    knn: str = "auto"
    archive: Archive | None = None
    mc: float = 0.0
    measure: Behaviour = field(default_factory=lambda: BEHAVIOURS["simple"])
    options: Any = None
    weights: tuple[float, ...] = ()
    scaling: str = "none"
    schedule: RhoSchedule | None = None
    """The rho of each generation (None: the constant ``rho``)."""

    @classmethod
    def from_config(cls, search: SearchSection, generations: int = 1) -> Scorer:
        """The scorer of a run's ``[search]`` section (a fresh archive, mc = 0) for a run of
        ``generations`` generations (the linear schedule's length)."""
        measure = BEHAVIOURS[search.behaviour]
        return cls(
            mode=search.mode,
            k=search.k,
            archive_probability=search.archive_probability,
            percentile=search.pmcns_percentile,
            smoothing=search.pmcns_smoothing,
            rho=search.rho,
            knn=search.knn,
            measure=measure,
            options=measure.options(search.behaviour_options),
            weights=search.behaviour_weights,
            scaling=search.behaviour_scaling,
            schedule=RhoSchedule(
                kind=search.rho_schedule,
                rho=search.rho,
                rho_start=search.rho_start,
                rho_end=search.rho_end,
                step=search.rho_step,
                patience=search.rho_patience,
                generations=generations,
            ),
        )

    def state(self) -> dict[str, Any]:
        """What a checkpoint keeps of the scorer: the PMCNS criterion, how many archive rows
        count (the rows themselves are the run's ``archive.npz``) and the adaptive rho
        schedule's state (None for the others)."""
        return {
            "mc": self.mc,
            "archive_size": len(self.archive) if self.archive else 0,
            "schedule": self.schedule.state() if self.schedule else None,
        }

    def rho_of(self, generation: int) -> float:
        """Scalarization's novelty weight in ``generation``."""
        return self.schedule.value(generation) if self.schedule else self.rho

    def restore(self, state: dict[str, Any], archive: Archive | None) -> None:
        """Take up a checkpoint's :meth:`state`: its criterion, and the first ``archive_size``
        rows of ``archive`` (the stored archive may hold rows of later, discarded generations;
        None or ``archive_size`` 0: no archive yet)."""
        self.mc = float(state["mc"])
        if self.schedule is not None:
            self.schedule.restore(state.get("schedule"))
        size = int(state["archive_size"])
        self.archive = None
        if archive is not None and size > 0 and self.mode in NOVELTY_MODES:
            archive.truncate(size)
            self.archive = archive

    def score(
        self,
        fitness: npt.NDArray[np.float64],
        behaviours: Values,
        generation: int,
        rng: np.random.Generator,
    ) -> npt.NDArray[np.float64]:
        """Selection scores of the generation; updates the archive and the criterion."""
        if self.mode == "fitness":
            return np.asarray(fitness, np.float64).copy()
        if self.mode == "random":
            return np.asarray(rng.random(fitness.shape[0]), np.float64)
        if self.mode not in NOVELTY_MODES:
            raise ValueError(f"unknown scoring mode {self.mode!r}")
        if self.archive is None:
            self.archive = Archive.like(behaviours)
        factors = None
        if self.weights or self.scaling != "none":
            factors = component_weights(
                np.asarray(behaviours),
                np.asarray(self.archive.behaviours),
                self.weights,
                self.scaling,
            )
        nov = measure_novelty(
            self.measure,
            self.options,
            behaviours,
            self.archive.behaviours,
            self.k,
            self.knn,
            factors,
        )
        self.archive.add(behaviours, generation, self.archive_probability, rng)
        if self.mode == "novelty":
            return nov
        if self.mode == "pmcns":
            # mc_0 = 0 for the initial population: every controller meets it (§5.1)
            if generation > 0:
                self.mc = minimal_criterion(self.mc, fitness, self.percentile, self.smoothing)
            return pmcns_scores(nov, fitness, self.mc)
        rho = self.rho_of(generation)
        if self.schedule is not None:
            self.schedule.observe(float(np.max(fitness)))
        return scalarization_scores(nov, fitness, rho)
