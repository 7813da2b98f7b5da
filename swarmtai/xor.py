"""XOR: NEAT's classic sanity check, driven through the public ask/tell API with no simulator.

Fitness is (4 - sum |output - target|)^2 over the four cases, as in the NEAT paper (§4.1); a
network solves XOR when every output is on the right side of 0.5. Networks are feed-forward
(``allow_recurrent=False``) and evaluated with :func:`swarmtai.neat.phenotype.activate`.
"""

from __future__ import annotations

import dataclasses
import statistics
from typing import Any

import numpy as np
import numpy.typing as npt

from swarmtai.neat.config import NeatConfig
from swarmtai.neat.genome import Genome
from swarmtai.neat.phenotype import activate, compile_genome
from swarmtai.neat.population import Population

CASES = np.array([[0.0, 0.0], [0.0, 1.0], [1.0, 0.0], [1.0, 1.0]])
TARGETS = np.array([0.0, 1.0, 1.0, 0.0])

XOR_CONFIG = NeatConfig(
    population=150, allow_recurrent=False, weight_mutation_rate=0.8, weight_mutation_power=1.0
)
"""The NEAT paper's XOR setup where it differs from the swarm defaults (Stanley & Miikkulainen
2002, §4.1): population 150 and weights mutated in 80% of cases, here per connection with a
perturbation of U(-1, 1). The swarm paper's 10% x U(-0.5, 0.5) (§3.2), tuned for large
input layers is much slower on a 2-input problem (``swarm_defaults=True`` to measure it)."""

SWARM_XOR_CONFIG = NeatConfig(population=150, allow_recurrent=False)
"""The swarm paper's rates (§3.2) unchanged, feed-forward, population 150."""


def xor_outputs(genome: Genome) -> npt.NDArray[np.float64]:
    """(4,) outputs of the network on the four XOR cases."""
    return activate(compile_genome(genome), CASES)[:, genome.n_inputs]


def xor_fitness(genome: Genome) -> tuple[float, bool]:
    """(fitness, solved) of one genome."""
    out = xor_outputs(genome)
    error = np.abs(out - TARGETS)
    return float((4.0 - error.sum()) ** 2), bool(np.all(error < 0.5))


def run_xor(seed: int, config: NeatConfig = XOR_CONFIG, max_generations: int = 150) -> int | None:
    """Generations (counting the initial one as 0) until a genome solves XOR, or None."""
    population = Population(2, 1, config, np.random.default_rng(seed))
    for generation in range(max_generations):
        results = [xor_fitness(g) for g in population.ask()]
        if any(solved for _, solved in results):
            return generation
        population.tell([f for f, _ in results])
    return None


def bench_xor(
    runs: int = 20,
    max_generations: int = 150,
    seed: int = 0,
    *,
    swarm_defaults: bool = False,
    **overrides: Any,
) -> dict[str, Any]:
    """Success rate and generations to solve over ``runs`` seeded runs.

    Run ``r`` uses seed ``seed + r``; ``generations`` lists each run's result (None: unsolved).
    """
    config = dataclasses.replace(SWARM_XOR_CONFIG if swarm_defaults else XOR_CONFIG, **overrides)
    found = [run_xor(seed + r, config, max_generations) for r in range(runs)]
    solved = [g for g in found if g is not None]
    return {
        "runs": runs,
        "max_generations": max_generations,
        "population": config.population,
        "config": "swarm-defaults" if swarm_defaults else "neat-paper-xor",
        "success_rate": len(solved) / runs,
        "median_generations": statistics.median(solved) if solved else None,
        "mean_generations": statistics.fmean(solved) if solved else None,
        "generations": found,
    }
