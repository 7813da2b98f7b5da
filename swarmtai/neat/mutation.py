"""NEAT's mutation operators (Stanley & Miikkulainen 2002, §3.1) with the paper's rates (§3.2)
and NEAT4J's rules where the paper defers to it (``NEATMutator``; docs/original-code.md).

Each takes a genome and returns a new one; randomness comes only from the generator passed in.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from swarmtai.neat.config import NeatConfig
from swarmtai.neat.genome import ConnectionGene, Genome, NodeGene, make_genome
from swarmtai.neat.innovation import InnovationTracker


def perturb_weights(genome: Genome, rng: np.random.Generator, cfg: NeatConfig) -> Genome:
    """Each connection, with probability 0.10: w += U(-0.5, 0.5); no cap (§3.2; NEAT4J
    ``mutateLink``)."""
    n = len(genome.connections)
    hit = rng.random(n) < cfg.weight_mutation_rate
    delta = rng.uniform(-cfg.weight_mutation_power, cfg.weight_mutation_power, n)
    connections = tuple(
        dataclasses.replace(c, weight=c.weight + float(d)) if h else c
        for c, h, d in zip(genome.connections, hit, delta, strict=True)
    )
    return dataclasses.replace(genome, connections=connections)


def perturb_biases(genome: Genome, rng: np.random.Generator, cfg: NeatConfig) -> Genome:
    """Each non-input node, with probability 0.3: b += U(-0.1, 0.1) (NEAT4J ``mutateNode``)."""
    nodes = [n for n in genome.nodes if n.kind != "input"]
    hit = rng.random(len(nodes)) < cfg.bias_mutation_rate
    delta = rng.uniform(-cfg.bias_mutation_power, cfg.bias_mutation_power, len(nodes))
    changed = {
        n.id: dataclasses.replace(n, bias=n.bias + float(d))
        for n, h, d in zip(nodes, hit, delta, strict=True)
        if h
    }
    return dataclasses.replace(genome, nodes=tuple(changed.get(n.id, n) for n in genome.nodes))


def perturb_steepness(genome: Genome, rng: np.random.Generator, cfg: NeatConfig) -> Genome:
    """Each output node, with probability 0.10: k += U(-0.5, 0.5), no cap (NEAT4J
    ``mutateNode`` perturbs every node's sigmoid factor with the per-gene mutation probability;
    only outputs are sigmoids). Nothing changes when ``evolve_steepness`` is off."""
    if not cfg.evolve_steepness:
        return genome
    outputs = [n for n in genome.nodes if n.kind == "output"]
    hit = rng.random(len(outputs)) < cfg.steepness_mutation_rate
    power = cfg.steepness_mutation_power
    delta = rng.uniform(-power, power, len(outputs))
    changed = {
        n.id: dataclasses.replace(n, steepness=n.steepness + float(d))
        for n, h, d in zip(outputs, hit, delta, strict=True)
        if h
    }
    return dataclasses.replace(genome, nodes=tuple(changed.get(n.id, n) for n in genome.nodes))


def _reaches(genome: Genome, start: int, target: int) -> bool:
    """True if a path of enabled links leads from ``start`` to ``target``."""
    children: dict[int, list[int]] = {}
    for c in genome.connections:
        if c.enabled:
            children.setdefault(c.src, []).append(c.dst)
    stack, seen = [start], {start}
    while stack:
        node = stack.pop()
        if node == target:
            return True
        for child in children.get(node, ()):
            if child not in seen:
                seen.add(child)
                stack.append(child)
    return False


def add_connection(
    genome: Genome, rng: np.random.Generator, cfg: NeatConfig, tracker: InnovationTracker
) -> Genome:
    """Add a link between two unconnected nodes with a weight from U(-1, 1).

    Sources are any node, targets any non-input node. Without recurrence, a link that would
    close a cycle (including a self-loop) is not allowed. Up to ``add_connection_attempts``
    random pairs are tried; if none is free the genome is returned unchanged.
    """
    sources = [n.id for n in genome.nodes]
    targets = [n.id for n in genome.nodes if n.kind != "input"]
    existing = {(c.src, c.dst) for c in genome.connections}
    for _ in range(cfg.add_connection_attempts):
        src = sources[int(rng.integers(len(sources)))]
        dst = targets[int(rng.integers(len(targets)))]
        if (src, dst) in existing:
            continue
        if not cfg.allow_recurrent and (src == dst or _reaches(genome, dst, src)):
            continue
        weight = float(rng.uniform(-cfg.initial_range, cfg.initial_range))
        link = ConnectionGene(tracker.link(src, dst), src, dst, weight)
        return make_genome(
            genome.n_inputs, genome.n_outputs, genome.nodes, (*genome.connections, link)
        )
    return genome


def add_node(
    genome: Genome, rng: np.random.Generator, cfg: NeatConfig, tracker: InnovationTracker
) -> Genome:
    """Split a random enabled connection ``a -> b`` with a new tanh node ``h``: the old link is
    disabled, ``a -> h`` gets weight 1 and ``h -> b`` the old weight (NEAT §3.1); ``h``'s bias is
    drawn from U(-r, r) with r = ``hidden_bias_range`` (NEAT4J ``mutateAddNode``: U(-1, 1); with
    r = 0 it is 0). A genome without enabled connections is returned unchanged."""
    enabled = [c for c in genome.connections if c.enabled]
    if not enabled:
        return genome
    old = enabled[int(rng.integers(len(enabled)))]
    r = cfg.hidden_bias_range
    bias = float(rng.uniform(-r, r)) if r > 0 else 0.0
    node_id, in_innovation, out_innovation = tracker.split(old.innovation)
    if any(n.id == node_id for n in genome.nodes):
        return genome
    connections = [
        dataclasses.replace(c, enabled=False) if c is old else c for c in genome.connections
    ]
    connections.append(ConnectionGene(in_innovation, old.src, node_id, 1.0))
    connections.append(ConnectionGene(out_innovation, node_id, old.dst, old.weight))
    nodes = (*genome.nodes, NodeGene(node_id, "hidden", bias, "tanh"))
    return make_genome(genome.n_inputs, genome.n_outputs, nodes, connections)


def mutate(
    genome: Genome, rng: np.random.Generator, cfg: NeatConfig, tracker: InnovationTracker
) -> Genome:
    """A mutated copy: weights, biases, output steepness, then add-node (p = 0.03) and
    add-connection (p = 0.05)."""
    child = perturb_weights(genome, rng, cfg)
    child = perturb_biases(child, rng, cfg)
    child = perturb_steepness(child, rng, cfg)
    if rng.random() < cfg.add_node_rate:
        child = add_node(child, rng, cfg, tracker)
    if rng.random() < cfg.add_connection_rate:
        child = add_connection(child, rng, cfg, tracker)
    return child
