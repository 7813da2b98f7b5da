"""Crossover aligned by innovation number (Stanley & Miikkulainen 2002, §3.2)."""

from __future__ import annotations

import dataclasses

import numpy as np

from swarmtai.neat.config import NeatConfig
from swarmtai.neat.genome import Genome, make_genome


def crossover(fitter: Genome, other: Genome, rng: np.random.Generator, cfg: NeatConfig) -> Genome:
    """The child of two parents; ``fitter`` is the parent with the higher score.

    Matching genes (same innovation) are inherited from either parent at random; disjoint and
    excess genes from the fitter parent. A gene disabled in either parent is disabled in the
    child with probability 0.75. Nodes are the fitter parent's; a node both parents have is
    taken whole (bias and steepness) from either at random, as NEAT4J takes matching genes.
    """
    theirs = {c.innovation: c for c in other.connections}
    connections = []
    for gene in fitter.connections:
        match = theirs.get(gene.innovation)
        if match is None:
            connections.append(gene)
            continue
        chosen = gene if rng.random() < 0.5 else match
        if not (gene.enabled and match.enabled):
            disabled = rng.random() < cfg.disable_inherited
            chosen = dataclasses.replace(chosen, enabled=not disabled)
        connections.append(chosen)
    their_nodes = {n.id: n for n in other.nodes}
    nodes = []
    for node in fitter.nodes:
        match_node = their_nodes.get(node.id)
        if node.kind != "input" and match_node is not None and rng.random() < 0.5:
            node = match_node
        nodes.append(node)
    return make_genome(fitter.n_inputs, fitter.n_outputs, nodes, connections)
