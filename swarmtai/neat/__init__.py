"""NEAT's genome model, genome files and phenotype compilation; task-agnostic.

- :mod:`~swarmtai.neat.genome` -- node and connection genes, validation, initial genomes;
- :mod:`~swarmtai.neat.genome_json` -- the ``swarmtai-genome/1`` file format;
- :mod:`~swarmtai.neat.phenotype` -- recurrent-link detection, topological order, flat batches.

Nothing here imports the simulator.
"""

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

__all__ = [
    "ConnectionGene",
    "Genome",
    "NodeGene",
    "Phenotype",
    "PhenotypeBatch",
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
