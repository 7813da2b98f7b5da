"""Dynamic scalarization: how the novelty weight rho of linear scalarization (paper Eq. 12)
changes over a run -- the paper's §6.1 "dynamic weights in linear scalarization".

- ``constant``: rho_g = ``rho`` (the paper's 0.75, §5.2);
- ``linear``: rho_g = ``rho_start + (rho_end - rho_start) g / (G - 1)``, a straight ramp over
  the run's G generations;
- ``adaptive``: rho_0 = ``rho``; after each generation, rho is lowered by ``rho_step`` if its
  best fitness beat every earlier generation's (fitness improves: exploit), and raised by
  ``rho_step`` once the best has not improved for ``rho_patience`` generations in a row (it
  stagnates: explore; the count then starts again), always within
  [min(rho_start, rho_end), max(rho_start, rho_end)].

The adaptive rule sees only the fitness of generations before g, so rho_g is fixed before
generation g is scored, and its state (rho, the best fitness, the generations without
improvement) is part of the run's checkpoint (docs/extensions.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

RHO_SCHEDULES = ("constant", "linear", "adaptive")


@dataclass
class RhoSchedule:
    """The novelty weight of each generation under one of :data:`RHO_SCHEDULES`."""

    kind: str = "constant"
    rho: float = 0.75
    """The constant weight, and the adaptive rule's first."""
    rho_start: float = 0.75
    rho_end: float = 0.75
    step: float = 0.05
    patience: int = 5
    generations: int = 1
    current: float | None = None
    """The adaptive rule's present weight (None: not started, ``rho``)."""
    best: float | None = None
    """The best generation fitness the adaptive rule has seen."""
    stalled: int = 0
    """Generations in a row without a new best (adaptive)."""

    def __post_init__(self) -> None:
        if self.kind not in RHO_SCHEDULES:
            raise ValueError(f"unknown rho schedule {self.kind!r}")

    @property
    def bounds(self) -> tuple[float, float]:
        """The adaptive rule's range of rho."""
        return min(self.rho_start, self.rho_end), max(self.rho_start, self.rho_end)

    def value(self, generation: int) -> float:
        """rho of ``generation`` (the table in the module docstring)."""
        if self.kind == "constant":
            return self.rho
        if self.kind == "linear":
            span = max(self.generations - 1, 1)
            return self.rho_start + (self.rho_end - self.rho_start) * min(generation, span) / span
        return self.rho if self.current is None else self.current

    def observe(self, best_fitness: float) -> None:
        """Take in a scored generation's best fitness (the adaptive rule; the others ignore
        it): a new best lowers rho by ``step``, ``patience`` generations without one raise it."""
        if self.kind != "adaptive":
            return
        low, high = self.bounds
        rho = self.value(0)
        if self.best is None or best_fitness > self.best:
            if self.best is not None:
                rho = max(low, rho - self.step)
            self.best = best_fitness
            self.stalled = 0
        else:
            self.stalled += 1
            if self.stalled >= self.patience:
                rho = min(high, rho + self.step)
                self.stalled = 0
        self.current = rho

    def state(self) -> dict[str, Any] | None:
        """What a checkpoint keeps (None: nothing, the schedule is a function of g)."""
        if self.kind != "adaptive":
            return None
        return {"rho": self.value(0), "best": self.best, "stalled": self.stalled}

    def restore(self, state: dict[str, Any] | None) -> None:
        """Take up a checkpoint's :meth:`state`."""
        if self.kind != "adaptive" or state is None:
            return
        self.current = float(state["rho"])
        self.best = None if state["best"] is None else float(state["best"])
        self.stalled = int(state["stalled"])
