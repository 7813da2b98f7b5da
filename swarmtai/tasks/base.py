"""What a task is: the structure of its swarm and how a batch's records become scores."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar, Protocol

import numpy as np
import numpy.typing as npt

from swarmtai.world.layout import WorldSpec
from swarmtai.world.params import SimParams
from swarmtai.world.result import SimResult

TRIAL_FITNESS_FLOOR = 1e-4
"""Trial fitness floor of the harmonic mean (docs/model.md)."""


class Task(Protocol):
    """A task holds the world the simulators run (its :class:`WorldSpec`) and turns simulation
    records into fitness and behaviours."""

    @property
    def spec(self) -> WorldSpec:
        """The world: input slots, outputs, energy, swarm size (the simulators' contract)."""

    @property
    def name(self) -> str:
        """Its name in the registry (``TASKS``) and in ``run.task``: the paper's
        ``aggregation`` and ``sharing``, or a task added beside them."""

    @property
    def n_robots(self) -> int:
        """Robots per arena (the paper's 7 and 5, §3.1, §4.1)."""

    @property
    def n_inputs(self) -> int:
        """Network inputs, the width of its world's input slots (the paper's: 17 for
        aggregation, 26 for sharing)."""

    @property
    def n_outputs(self) -> int:
        """Network outputs: left wheel, right wheel, stop (§3.1)."""

    @property
    def energy(self) -> bool:
        """True when robots have energy and the station exists: the energy model (the world's
        ``WorldSpec.energy``; it selects the kernel's variant)."""

    label: ClassVar[str]
    """The task's name in prose (``resource sharing``)."""
    fit_preset: ClassVar[str]
    """The preset of fitness-based evolution on the task (what ``bench random-population`` and
    the calibration measure)."""
    phase_preset: ClassVar[str]
    """The preset whose paper-size generation ``bench scaling`` times phase by phase."""
    som_behaviours: ClassVar[tuple[str, ...]]
    """The behaviours the report trains its Kohonen maps on (the paper's Fig. 3, 9, 12)."""
    run_levels: ClassVar[tuple[float, ...]]
    """The fitness levels of the report's per-run table (the paper's Tables 2 and 3)."""
    seconds_per_robot_step: ClassVar[float]
    """One robot's step on one CPU core, everything a generation does included, as measured on
    a 2-core machine (``swarmtai presets`` estimates a run's time from it)."""
    generic_baseline: ClassVar[str]
    """The task's own behaviour the generic measures are compared with (GECCO 2013: b_cmcl in
    aggregation, b_simple in sharing; ``bench behaviours`` and the extension study)."""
    exploration: ClassVar[tuple[str, str, str] | None]
    """The behaviour whose explored area the report maps over its first two components (the
    paper's Fig. 8 and 10), with their axis labels; None: no such map."""

    @property
    def behaviour_names(self) -> tuple[str, ...]:
        """The task's behaviour characterisations (§3.2, §4.2)."""

    def trial_fitness(self, result: SimResult, params: SimParams) -> npt.NDArray[np.float64]:
        """(G, T) fitness of every trial."""

    def behaviours(
        self, result: SimResult, params: SimParams
    ) -> dict[str, npt.NDArray[np.float64]]:
        """Every behaviour characterisation of the task: name -> (G, D), mean over trials."""


class SpecTask(ABC):
    """The task properties that follow from its :class:`WorldSpec` (``spec``, which each task
    defines)."""

    @property
    @abstractmethod
    def spec(self) -> WorldSpec:
        """The task's world."""

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def n_inputs(self) -> int:
        return self.spec.n_inputs

    @property
    def n_outputs(self) -> int:
        return self.spec.n_outputs

    @property
    def energy(self) -> bool:
        return self.spec.energy


TRIAL_MEANS = ("harmonic", "arithmetic")
"""How a genome's trial fitnesses are combined (``run.trial_mean``; docs/evolution.md)."""


def arithmetic_mean(trial_fitness: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Combine the trials of each genome by the arithmetic mean (unfloored): the original
    code's default combination of an individual's evaluations. (G, T) -> (G,)."""
    return np.mean(np.asarray(trial_fitness, np.float64), axis=-1)


def combine_trials(
    trial_fitness: npt.NDArray[np.float64], trial_mean: str = "harmonic"
) -> npt.NDArray[np.float64]:
    """(G, T) -> (G,) by ``trial_mean``: ``harmonic`` (the paper's, §3.2; :func:`harmonic_mean`)
    or ``arithmetic`` (:func:`arithmetic_mean`)."""
    if trial_mean == "harmonic":
        return harmonic_mean(trial_fitness)
    if trial_mean == "arithmetic":
        return arithmetic_mean(trial_fitness)
    raise ValueError(f"unknown trial mean {trial_mean!r} (known: {', '.join(TRIAL_MEANS)})")


def harmonic_mean(trial_fitness: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Combine the trials of each genome by the harmonic mean, each trial floored at 1e-4.

    The paper combines the 10 trial fitnesses by the harmonic mean (§3.2, after Şahin et al.);
    the floor keeps a zero-fitness trial from making the mean undefined. (G, T) -> (G,).
    """
    floored = np.maximum(np.asarray(trial_fitness, np.float64), TRIAL_FITNESS_FLOOR)
    return floored.shape[-1] / np.sum(1.0 / floored, axis=-1)
