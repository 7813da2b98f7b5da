"""What a search strategy is: how one generation's evaluations become the scores NEAT selects
on (paper §2.2-2.3, §3.2, §5), as the configuration, the evolution loop and the run files see
it.

A strategy is one module holding one :class:`Strategy` subclass, registered in
:data:`swarmtai.search.strategies.STRATEGIES`. It declares:

- its name (``search.mode``), the paper's label for it and where its rule comes from;
- its options, a frozen dataclass whose fields are keys of ``[search]`` (validated when the
  configuration is read, each error one line naming the key);
- :meth:`Strategy.score`: a generation's fitness and behaviours -> NEAT's scores;
- :meth:`Strategy.state` / :meth:`Strategy.restore`: what the checkpoint keeps of it, as its one
  ``strategy`` entry (:meth:`Strategy.check_state` checks a stored one before a resume);
- :meth:`Strategy.record`: its fields of the generation's record (``generations.jsonl``).

A strategy that keeps a novelty archive exposes it as :attr:`Strategy.archive`; the run writes
it to ``archive.npz`` and the checkpoint keeps how many of its rows count. Nothing outside the
registry names a strategy (README, "Adding a search strategy").
"""

from __future__ import annotations

import dataclasses
from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
import numpy.typing as npt

from swarmtai.behaviours.base import Behaviour
from swarmtai.behaviours.values import Values
from swarmtai.errors import SwarmtaiError
from swarmtai.search.novelty import Archive

if TYPE_CHECKING:
    from swarmtai.neat.genome import Genome
    from swarmtai.neat.population import Population

RECORD_KEYS = ("mc", "rho")
"""The strategy fields every generation record has held since the first run format: the
minimal criterion (PMCNS) and scalarization's novelty weight, null where a strategy has none.
Every strategy's :meth:`Strategy.record` starts from them, so that records keep one layout."""


@dataclass(frozen=True)
class NoOptions:
    """A strategy without options."""


@dataclass(frozen=True)
class SearchContext:
    """What a strategy may read of the run besides its own options: the behaviour measure and
    how novelty is computed on it (``[search]``'s common keys), and the run's length."""

    measure: Behaviour
    behaviour_options: Any
    weights: tuple[float, ...] = ()
    scaling: str = "none"
    k: int = 15
    archive_probability: float = 0.02
    knn: str = "auto"
    generations: int = 1


@dataclass(frozen=True)
class Generation:
    """One generation's evaluations as a strategy sees them."""

    number: int
    fitness: npt.NDArray[np.float64]
    """(P,) the combined task fitness of each individual."""
    behaviours: Values
    """The P behaviours of the run's measure (vectors, or sparse counts)."""
    genomes: Sequence[Genome] = ()
    """The P genomes evaluated (for a strategy that keeps genomes of its own, MAP-Elites)."""


class Strategy(ABC):
    """A search strategy (module docstring)."""

    name: ClassVar[str]
    """Its name in ``search.mode``."""
    label: ClassVar[str]
    """The paper's name for the method (Fit, NS, PMCNS, ...), the start of a run's label."""
    source: ClassVar[str] = ""
    """Where its rule comes from (the paper's section or equation, or the paper defining it)."""
    Options: ClassVar[type] = NoOptions
    """The dataclass of its options; its fields are keys of ``[search]``."""
    uses_behaviour: ClassVar[bool] = False
    """True when it works on the run's behaviour, novelty or a grid over it (its label then
    names the behaviour)."""
    keeps_fitness: ClassVar[bool] = False
    """True when its archive keeps each entry's fitness (``archive.npz``'s ``fitness``)."""
    format_1: ClassVar[bool] = False
    """True for the strategies of the first run format, whose options every ``config.toml``
    lists whatever the mode; a later strategy's options are written only when it is the run's."""
    exclusive: ClassVar[tuple[str, ...] | None] = None
    """Its options that may differ from their defaults only when it is the run's strategy
    (None: all of them)."""

    def __init__(self, context: SearchContext, options: Any) -> None:
        self.context = context
        self.options = options

    @classmethod
    def option_keys(cls) -> tuple[str, ...]:
        """Its keys of ``[search]``, in the order the file lists them."""
        return tuple(f.name for f in dataclasses.fields(cls.Options))

    @classmethod
    def exclusive_keys(cls) -> tuple[str, ...]:
        """The keys of :attr:`exclusive`."""
        return cls.option_keys() if cls.exclusive is None else cls.exclusive

    @classmethod
    def check(cls, options: Any, dimension: int | None) -> None:
        """Raise a SwarmtaiError if it cannot run on the run's behaviour, of ``dimension``
        components (None: sparse counts). By default any behaviour will do."""
        return None

    def ask(self, population: Population) -> list[Genome]:
        """The generation's genomes, in the order they are scored: NEAT's population."""
        return population.ask()

    def tell(self, population: Population, scores: npt.NDArray[np.float64]) -> int | None:
        """Breed the next generation from the scores; the species of the told generation for
        the record (None: no species). By default NEAT's selection, speciation and breeding."""
        return population.tell(scores).species

    @classmethod
    def label_suffix(cls, search: Mapping[str, Any]) -> str:
        """What its options add to a run's method label, from the run's ``[search]`` table as
        stored (by default nothing)."""
        return ""

    @property
    def archive(self) -> Archive | None:
        """Its novelty archive (None: it keeps none, or none yet)."""
        return None

    @abstractmethod
    def score(self, generation: Generation, rng: np.random.Generator) -> npt.NDArray[np.float64]:
        """(P,) the scores NEAT selects on; updates the strategy's state. ``rng`` is the run's
        scoring generator (its draws are part of the run's determinism)."""

    def record(self) -> dict[str, Any]:
        """Its fields of the record of the generation it scored last (:data:`RECORD_KEYS`)."""
        return dict.fromkeys(RECORD_KEYS)

    def state(self) -> dict[str, Any]:
        """What the checkpoint keeps of it (JSON values; the archive's rows are the run's
        ``archive.npz``)."""
        return {}

    def restore(self, state: Mapping[str, Any], archive: Archive | None) -> None:  # noqa: B027
        """Take up a checkpoint's :meth:`state` and the archive's rows that count (None: no
        archive yet). By default there is nothing to take up."""

    @classmethod
    def check_state(cls, state: Mapping[str, Any], options: Any) -> str | None:
        """What is wrong with a stored :meth:`state` for a run of ``options`` (None: nothing)."""
        return None

    @classmethod
    def state_from_format_1(cls, stored: Mapping[str, Any]) -> dict[str, Any]:
        """Its :meth:`state` from a first-format checkpoint's strategy fields (``mc``, and
        ``schedule`` where the run had one). Only :attr:`format_1` strategies have such runs."""
        return {}


def unit_interval(options: Any, *keys: str) -> None:
    """A user error naming the first of ``keys`` whose value in ``options`` is outside [0, 1]."""
    for key in keys:
        value = getattr(options, key)
        if not 0.0 <= value <= 1.0:
            raise SwarmtaiError(f"search.{key} must lie in [0, 1], got {value}")
