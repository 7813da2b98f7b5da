"""The genome model shared by NEAT, the simulator and the file formats.

A genome is a list of node genes (inputs, outputs, hidden) and connection genes carrying NEAT's
historical markings (Stanley & Miikkulainen 2002, §2.2). Input nodes have ids ``0..n-1`` in input
order and outputs ``n..n+k-1`` in output order (README, "Genome files").

A non-input node computes ``act(k * (sum_j w_j x_j + b))`` with its bias ``b`` and steepness ``k``.
Outputs are sigmoids whose steepness evolves, as the per-node sigmoid factor of NEAT4J, the NEAT
the paper's authors used (paper §3.2; docs/original-code.md); hidden nodes are tanh with k = 1.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from swarmtai.errors import GenomeError
from swarmtai.neat.config import NeatConfig

NodeKind = Literal["input", "output", "hidden"]
Activation = Literal["sigmoid", "tanh"]

ACTIVATIONS: tuple[Activation, ...] = ("sigmoid", "tanh")
"""Activation names; their index is the code the kernels use."""


@dataclass(frozen=True)
class NodeGene:
    """A neuron: inputs carry no bias, activation or steepness; hidden nodes use tanh, outputs
    a sigmoid of ``steepness * net`` (NEAT4J's output neurons, with its evolvable factor)."""

    id: int
    kind: NodeKind
    bias: float = 0.0
    activation: Activation = "sigmoid"
    steepness: float = 1.0


@dataclass(frozen=True)
class ConnectionGene:
    """A weighted link ``src -> dst`` with its innovation number and enabled flag."""

    innovation: int
    src: int
    dst: int
    weight: float
    enabled: bool = True


@dataclass(frozen=True)
class Genome:
    """A NEAT genome. Construct with :func:`make_genome` to get it validated."""

    n_inputs: int
    n_outputs: int
    nodes: tuple[NodeGene, ...]
    connections: tuple[ConnectionGene, ...]
    _by_id: dict[int, NodeGene] = field(default=None, repr=False, compare=False, hash=False)  # type: ignore[arg-type]

    def __post_init__(self) -> None:
        object.__setattr__(self, "_by_id", {n.id: n for n in self.nodes})

    def node(self, node_id: int) -> NodeGene:
        """The node gene with this id."""
        return self._by_id[node_id]

    def __repr__(self) -> str:
        """One line with the counts (the genes themselves are in ``nodes`` and ``connections``)."""
        enabled = sum(1 for c in self.connections if c.enabled)
        return (
            f"Genome({self.n_inputs} inputs, {self.n_outputs} outputs, {len(self.nodes)} nodes, "
            f"{len(self.connections)} connections ({enabled} enabled), complexity "
            f"{self.complexity})"
        )

    @property
    def complexity(self) -> int:
        """Neurons (inputs included) + enabled connections, as in the paper's §3.5 tables.

        The initial fully connected networks have 17+3+51 = 71 (aggregation) and
        26+3+78 = 107 (sharing).
        """
        return len(self.nodes) + sum(1 for c in self.connections if c.enabled)


def validate(genome: Genome) -> None:
    """Raise :class:`GenomeError` naming the first problem found in ``genome``."""
    n_in, n_out = genome.n_inputs, genome.n_outputs
    if n_in < 1 or n_out < 1:
        raise GenomeError(f"genome needs at least one input and one output, got {n_in}/{n_out}")
    seen: set[int] = set()
    for node in genome.nodes:
        if node.id in seen:
            raise GenomeError(f"duplicate node id {node.id}")
        seen.add(node.id)
        expected: NodeKind = (
            "input" if node.id < n_in else "output" if node.id < n_in + n_out else "hidden"
        )
        if node.id < 0 or node.kind != expected:
            raise GenomeError(
                f"node {node.id} is '{node.kind}' but ids 0..{n_in - 1} are inputs, "
                f"{n_in}..{n_in + n_out - 1} outputs and larger ids hidden"
            )
        if node.kind != "input":
            if node.activation not in ACTIVATIONS:
                raise GenomeError(f"node {node.id} has unknown activation '{node.activation}'")
            if not math.isfinite(node.bias):
                raise GenomeError(f"node {node.id} has a non-finite bias {node.bias}")
            if not math.isfinite(node.steepness):
                raise GenomeError(f"node {node.id} has a non-finite steepness {node.steepness}")
    n_inputs_found = sum(1 for n in genome.nodes if n.kind == "input")
    n_outputs_found = sum(1 for n in genome.nodes if n.kind == "output")
    if n_inputs_found != n_in:
        raise GenomeError(f"genome declares {n_in} inputs but has {n_inputs_found} input nodes")
    if n_outputs_found != n_out:
        raise GenomeError(f"genome declares {n_out} outputs but has {n_outputs_found} output nodes")
    innovations: set[int] = set()
    pairs: set[tuple[int, int]] = set()
    for conn in genome.connections:
        if conn.innovation in innovations:
            raise GenomeError(f"duplicate innovation number {conn.innovation}")
        innovations.add(conn.innovation)
        for end in (conn.src, conn.dst):
            if end not in seen:
                raise GenomeError(f"connection {conn.innovation} refers to unknown node {end}")
        if conn.dst < n_in:
            raise GenomeError(f"connection {conn.innovation} points into input node {conn.dst}")
        if (conn.src, conn.dst) in pairs:
            raise GenomeError(f"two connections join node {conn.src} to node {conn.dst}")
        pairs.add((conn.src, conn.dst))
        if not math.isfinite(conn.weight):
            raise GenomeError(f"connection {conn.innovation} has a non-finite weight {conn.weight}")


def make_genome(
    n_inputs: int,
    n_outputs: int,
    nodes: Iterable[NodeGene],
    connections: Iterable[ConnectionGene],
) -> Genome:
    """Build a genome with nodes sorted by id and connections by innovation, and validate it."""
    genome = Genome(
        n_inputs,
        n_outputs,
        tuple(sorted(nodes, key=lambda n: n.id)),
        tuple(sorted(connections, key=lambda c: c.innovation)),
    )
    validate(genome)
    return genome


def io_nodes(
    n_inputs: int,
    n_outputs: int,
    biases: Iterable[float],
    steepness: Iterable[float] | None = None,
) -> list[NodeGene]:
    """Input nodes ``0..n-1`` and sigmoid output nodes ``n..n+k-1`` with the given biases and
    steepness (1 for every output when not given)."""
    factors = [1.0] * n_outputs if steepness is None else [float(k) for k in steepness]
    nodes = [NodeGene(i, "input") for i in range(n_inputs)]
    nodes += [
        NodeGene(n_inputs + o, "output", float(b), "sigmoid", k)
        for o, b, k in zip(range(n_outputs), biases, factors, strict=True)
    ]
    return nodes


def fully_connected(
    n_inputs: int, n_outputs: int, rng: np.random.Generator, cfg: NeatConfig | None = None
) -> Genome:
    """The initial NEAT genome: every input to every output, no hidden node (paper §3.2).

    With the defaults of :class:`~swarmtai.neat.config.NeatConfig` the distributions are
    NEAT4J's (``NEATPopulation.individualFromTemplate``): output biases from U(-1, 0) (NEAT4J
    draws U(0, 1) and subtracts it), link weights from U(-1, 1) and output steepness from
    U(-1, 1), drawn in that order. Connection ``i -> n_inputs + o`` has innovation
    ``i * n_outputs + o``, so every initial genome shares the same markings.
    """
    cfg = NeatConfig() if cfg is None else cfg
    biases = rng.uniform(cfg.output_bias_low, cfg.output_bias_high, n_outputs)
    r = cfg.initial_range
    weights = rng.uniform(-r, r, (n_inputs, n_outputs))
    steepness = None
    if cfg.evolve_steepness:
        k = cfg.initial_steepness_range
        steepness = rng.uniform(-k, k, n_outputs)
    connections = [
        ConnectionGene(i * n_outputs + o, i, n_inputs + o, float(weights[i, o]))
        for i in range(n_inputs)
        for o in range(n_outputs)
    ]
    nodes = io_nodes(n_inputs, n_outputs, biases, steepness)
    return make_genome(n_inputs, n_outputs, nodes, connections)
