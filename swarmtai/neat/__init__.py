"""NEAT (Stanley & Miikkulainen 2002), task-agnostic: it never imports the simulator.

- :mod:`~swarmtai.neat.genome` -- node and connection genes, validation, initial genomes;
- :mod:`~swarmtai.neat.genome_json` -- the ``swarmtai-genome/1`` file format;
- :mod:`~swarmtai.neat.phenotype` -- recurrent links, topological order, flat batches;
- :mod:`~swarmtai.neat.config` -- the parameters (docs/evolution.md);
- :mod:`~swarmtai.neat.innovation` -- historical markings;
- :mod:`~swarmtai.neat.mutation`, :mod:`~swarmtai.neat.crossover` -- the operators;
- :mod:`~swarmtai.neat.species` -- compatibility distance, speciation, dynamic threshold;
- :mod:`~swarmtai.neat.reproduction` -- offspring allocation, tournaments, elitism;
- :mod:`~swarmtai.neat.population` -- the ask/tell population and its JSON state.
"""

from swarmtai.neat.config import NeatConfig
from swarmtai.neat.genome import (
    ConnectionGene,
    Genome,
    NodeGene,
    fully_connected,
    make_genome,
    validate,
)
from swarmtai.neat.genome_json import genome_from_dict, genome_to_dict, load_genome, save_genome
from swarmtai.neat.phenotype import Phenotype, PhenotypeBatch, activate, compile_genome, flatten
from swarmtai.neat.population import GenerationReport, Population

__all__ = [
    "ConnectionGene",
    "GenerationReport",
    "Genome",
    "NeatConfig",
    "NodeGene",
    "Phenotype",
    "PhenotypeBatch",
    "Population",
    "activate",
    "compile_genome",
    "flatten",
    "fully_connected",
    "genome_from_dict",
    "genome_to_dict",
    "load_genome",
    "make_genome",
    "save_genome",
    "validate",
]
