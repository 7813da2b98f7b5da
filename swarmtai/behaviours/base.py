"""What a behaviour measure is (paper §2: a behaviour characterisation and its distance), as
the search, the evolution loop and the run files see it.

A measure is one module holding one :class:`Behaviour`, registered in
:data:`swarmtai.behaviours.BEHAVIOURS`. It declares its name and tasks, its options, which of the
simulator's state accumulators it needs, how a trial's records become a vector or a sparse count,
how trials merge, and its distance. Nothing else names it: the CLI, the configuration, the
search, the run files and the report all go through this interface (README, "Adding a
behaviour measure").
"""

from __future__ import annotations

import dataclasses
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import numpy.typing as npt

from swarmtai.behaviours.values import Values
from swarmtai.typed import section_from_dict
from swarmtai.world.params import SimParams
from swarmtai.world.result import SimResult
from swarmtai.world.states import StateSampling


@dataclass(frozen=True)
class NoOptions:
    """A measure without options."""


class Behaviour(ABC):
    """A behaviour measure (module docstring)."""

    name: ClassVar[str]
    """Its name in ``search.behaviour``."""
    tasks: ClassVar[tuple[str, ...] | None] = None
    """The tasks it is defined for (None: every task)."""
    sparse: ClassVar[bool] = False
    """True when its values are :class:`~swarmtai.behaviours.values.SparseCounts`."""
    stored: ClassVar[bool] = False
    """True when the task's own records hold it (the paper's measures, stored for every run);
    False: computed and stored only when it is the run's ``search.behaviour``."""
    packed_step: ClassVar[float | None] = None
    """The grid a packed run rounds its stored values to (``swarmtai pack``; docs/evolution.md,
    "Packed runs"): a power of two for a measure whose values are continuous and of known scale,
    None to keep them to float32 (the default)."""
    Options: ClassVar[type] = NoOptions
    """The dataclass of its ``search.behaviour_options``."""
    source: ClassVar[str] = ""
    """Where it comes from (the paper's equation, or the paper that defines it)."""

    def options(self, raw: Mapping[str, Any]) -> Any:
        """Its options from ``search.behaviour_options`` (unknown keys, wrong types and ranges
        are user errors naming the key)."""
        return section_from_dict(self.Options, raw, "search.behaviour_options")

    def sampling(self, options: Any) -> StateSampling | None:
        """The simulator's state accumulators it needs (None: the task's records suffice)."""
        return None

    def check(self, options: Any, params: SimParams) -> None:  # noqa: B027 (optional hook)
        """Raise a SwarmtaiError if it cannot be computed for trials of ``params`` (by
        default every trial will do)."""

    def check_task(self, options: Any, task: Any) -> None:  # noqa: B027 (optional hook)
        """Raise a SwarmtaiError if it cannot be computed for ``task``'s robots (by default any
        task will do)."""

    def dimension(self, options: Any, params: SimParams, task: Any) -> int | None:
        """Components of its vectors for ``task`` (None: sparse counts, no fixed size)."""
        return None

    @abstractmethod
    def trials(self, task: Any, result: SimResult, params: SimParams, options: Any) -> Any:
        """Per trial: what each trial's records become (a (G, T, D) array, or per-trial sparse
        data)."""

    @abstractmethod
    def merge(self, trials: Any, options: Any) -> Values:
        """The G genomes' behaviours from :meth:`trials`: trials merged."""

    def describe(self, task: Any, result: SimResult, params: SimParams, options: Any) -> Values:
        """The G genomes' behaviours from a batch's records."""
        return self.merge(self.trials(task, result, params, options), options)

    @abstractmethod
    def distances(self, queries: Values, points: Values, options: Any) -> npt.NDArray[np.float64]:
        """(Q, N) the distance of every query to every point."""

    def points(self, values: Values) -> npt.NDArray[np.float64] | None:
        """(G, D) vectors to draw a population with (None: none to draw)."""
        return None if self.sparse else np.asarray(values, np.float64)

    def describe_options(self, options: Any) -> str:
        """The options in one line (``key=value, ...``) for logs and reports."""
        return ", ".join(
            f"{f.name}={getattr(options, f.name)}" for f in dataclasses.fields(options)
        )
