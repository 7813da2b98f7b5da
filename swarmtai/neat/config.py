"""NEAT parameters: the paper's values and the original code's defaults (DESIGN.md §5)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from swarmtai.errors import SwarmtaiError
from swarmtai.typed import section_from_dict, section_to_dict


@dataclass(frozen=True)
class NeatConfig:
    """Every tunable number of NEAT; the defaults are DESIGN.md §5's."""

    population: int = 200
    allow_recurrent: bool = True
    """Recurrent links and self-loops may be added (§3.2: "recurrent links are allowed")."""
    crossover_fraction: float = 0.25
    """Each non-elite offspring is, with this probability, the crossover of two parents of its
    species (unmutated); otherwise a mutated copy of one parent (§3.2: crossover rate 25%)."""
    weight_mutation_rate: float = 0.10
    """Per connection: w += U(-power, power) (§3.2: mutation rate 10%); weights are not capped."""
    weight_mutation_power: float = 0.5
    bias_mutation_rate: float = 0.3
    bias_mutation_power: float = 0.1
    add_connection_rate: float = 0.05
    add_node_rate: float = 0.03
    add_connection_attempts: int = 20
    """Random (src, dst) pairs tried before an add-connection mutation gives up."""
    initial_range: float = 1.0
    """Initial weights and biases, and new links' weights, are drawn from U(-r, r)."""
    c1: float = 1.0
    """Compatibility: weight of excess genes."""
    c2: float = 1.0
    """Compatibility: weight of disjoint genes."""
    c3: float = 0.4
    """Compatibility: weight of the mean weight difference of matching genes."""
    threshold: float = 0.5
    """Initial compatibility threshold."""
    threshold_step: float = 0.1
    threshold_min: float = 0.1
    target_species: int = 10
    survival_threshold: float = 0.2
    """Parents come from the top 20% of their species."""
    tournament_size: int = 2
    elitism: int = 1
    """Best members of each species copied unmutated into the next generation."""
    stagnation: int = 15
    """Generations without improvement after which a species is removed (unless it holds the
    population's best individual)."""
    disable_inherited: float = 0.75
    """A gene disabled in either parent is disabled in the child with this probability
    (Stanley & Miikkulainen 2002, §3.2)."""

    def __post_init__(self) -> None:
        checks = {
            "population": self.population >= 2,
            "crossover_fraction": 0.0 <= self.crossover_fraction <= 1.0,
            "weight_mutation_rate": 0.0 <= self.weight_mutation_rate <= 1.0,
            "weight_mutation_power": self.weight_mutation_power >= 0.0,
            "bias_mutation_rate": 0.0 <= self.bias_mutation_rate <= 1.0,
            "bias_mutation_power": self.bias_mutation_power >= 0.0,
            "add_connection_rate": 0.0 <= self.add_connection_rate <= 1.0,
            "add_node_rate": 0.0 <= self.add_node_rate <= 1.0,
            "add_connection_attempts": self.add_connection_attempts >= 1,
            "initial_range": self.initial_range >= 0.0,
            "c1": self.c1 >= 0.0,
            "c2": self.c2 >= 0.0,
            "c3": self.c3 >= 0.0,
            "threshold": self.threshold > 0.0,
            "threshold_step": self.threshold_step >= 0.0,
            "threshold_min": self.threshold_min > 0.0,
            "target_species": self.target_species >= 1,
            "survival_threshold": 0.0 < self.survival_threshold <= 1.0,
            "tournament_size": self.tournament_size >= 1,
            "elitism": self.elitism >= 0,
            "stagnation": self.stagnation >= 1,
            "disable_inherited": 0.0 <= self.disable_inherited <= 1.0,
        }
        for name, ok in checks.items():
            if not ok:
                raise SwarmtaiError(f"neat.{name} is out of range: {getattr(self, name)!r}")

    def to_dict(self) -> dict[str, Any]:
        return section_to_dict(self)

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> NeatConfig:
        """Build from a mapping; unknown keys and wrong types are errors naming the key."""
        return section_from_dict(cls, values, "neat")
