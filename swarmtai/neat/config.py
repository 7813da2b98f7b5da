"""NEAT parameters: the paper's values (§3.2) and, where the paper defers to it, the defaults of
NEAT4J as the authors' code ran it (docs/original-code.md lists each rule and its key)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from swarmtai.errors import SwarmtaiError
from swarmtai.typed import section_from_dict, section_to_dict

STAGNATION_RULES = ("neat4j", "best")
SCORE_SHIFTS = ("negative", "always")
FINITE_FLOATS = (
    "weight_mutation_power",
    "bias_mutation_power",
    "initial_range",
    "hidden_bias_range",
    "initial_steepness_range",
    "steepness_mutation_power",
    "c1",
    "c2",
    "c3",
    "threshold",
    "threshold_step",
    "threshold_min",
    "old_penalty",
    "youth_boost",
)


@dataclass(frozen=True)
class NeatConfig:
    """Every tunable number of NEAT; the defaults are the paper's and NEAT4J's."""

    population: int = 200
    allow_recurrent: bool = True
    """Recurrent links and self-loops may be added (§3.2: "recurrent links are allowed")."""
    crossover_fraction: float = 0.25
    """Each non-elite offspring is, with this probability, the crossover of two parents of its
    species; otherwise a mutated copy of one parent (§3.2: crossover rate 25%)."""
    mutate_crossover_children: bool = True
    """Crossover children are mutated too, as in NEAT4J (``NEATGeneticAlgorithm.spawn``) and
    Stanley's NEAT; false leaves them unmutated."""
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
    """Initial weights and new links' weights are drawn from U(-r, r)."""
    output_bias_low: float = -1.0
    output_bias_high: float = 0.0
    """Initial output biases are drawn from U(low, high). NEAT4J draws U(0, 1) and subtracts
    it from the net input, which is an added bias from U(-1, 0)."""
    hidden_bias_range: float = 1.0
    """A new hidden node's bias is drawn from U(-r, r) (NEAT4J ``mutateAddNode``; 0: bias 0)."""
    evolve_steepness: bool = True
    """Output nodes compute sigmoid(k * net) with an evolvable steepness k per node, NEAT4J's
    sigmoid factor. False fixes k = 1 and never mutates it."""
    initial_steepness_range: float = 1.0
    """Initial output steepness is drawn from U(-r, r) (NEAT4J: U(-1, 1), no cap)."""
    steepness_mutation_rate: float = 0.10
    """Per output node: k += U(-power, power) with this probability (NEAT4J perturbs the factor
    with the same per-gene probability as the weights, the paper's 10%)."""
    steepness_mutation_power: float = 0.5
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
    stagnation_rule: str = "neat4j"
    """``neat4j``: a generation improves a species when its adjusted average score or its best
    score ever rises (NEAT4J ``Specie.ageFitness``); ``best``: only when its best score rises."""
    old_age: int = 80
    old_penalty: float = 0.7
    """Members of a species older than ``old_age`` generations have their scores multiplied by
    ``old_penalty`` for offspring allocation (NEAT4J ``NEATSpecie.adjustFitness``)."""
    youth_age: int = 10
    youth_boost: float = 1.2
    """Members of a species younger than ``youth_age`` generations: scores x ``youth_boost``."""
    score_shift: str = "negative"
    """Offspring are allocated on raw scores, as NEAT4J does; ``negative`` shifts the scores so
    the worst is 0 only when some score is negative, ``always`` shifts every generation."""
    disable_inherited: float = 0.75
    """A gene disabled in either parent is disabled in the child with this probability
    (Stanley & Miikkulainen 2002, §3.2)."""

    def __post_init__(self) -> None:
        checks = {
            "population": 2 <= self.population <= 100_000,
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
            "output_bias_high": self.output_bias_low <= self.output_bias_high,
            "hidden_bias_range": self.hidden_bias_range >= 0.0,
            "initial_steepness_range": self.initial_steepness_range >= 0.0,
            "steepness_mutation_rate": 0.0 <= self.steepness_mutation_rate <= 1.0,
            "steepness_mutation_power": self.steepness_mutation_power >= 0.0,
            "stagnation_rule": self.stagnation_rule in STAGNATION_RULES,
            "old_age": self.old_age >= 0,
            "old_penalty": self.old_penalty > 0.0,
            "youth_age": self.youth_age >= 0,
            "youth_boost": self.youth_boost > 0.0,
            "score_shift": self.score_shift in SCORE_SHIFTS,
        }
        for name in ("output_bias_low", "output_bias_high", *FINITE_FLOATS):
            if not math.isfinite(getattr(self, name)):
                raise SwarmtaiError(f"neat.{name} must be finite, got {getattr(self, name)!r}")
        for name, ok in checks.items():
            if not ok:
                raise SwarmtaiError(f"neat.{name} is out of range: {getattr(self, name)!r}")

    def to_dict(self) -> dict[str, Any]:
        return section_to_dict(self)

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> NeatConfig:
        """Build from a mapping; unknown keys and wrong types are errors naming the key."""
        return section_from_dict(cls, values, "neat")
