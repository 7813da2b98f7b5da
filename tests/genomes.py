"""Hand-made genomes for the tests."""

from __future__ import annotations

import numpy as np

from swarmtai.neat.genome import ConnectionGene, Genome, NodeGene, io_nodes, make_genome

BIG = 50.0
"""sigmoid(50) rounds to exactly 1 in float32 and float64; sigmoid(-50) to ~2e-22."""


def constant(n_inputs: int, left: float, right: float, stop: float) -> Genome:
    """A network with no connections whose outputs are sigmoid(bias): fixed wheel commands."""
    return make_genome(n_inputs, 3, io_nodes(n_inputs, 3, [left, right, stop]), [])


def always_stop(n_inputs: int) -> Genome:
    return constant(n_inputs, 0.0, 0.0, BIG)


def full_speed(n_inputs: int) -> Genome:
    return constant(n_inputs, BIG, BIG, -BIG)


def random_complex(
    n_inputs: int, rng: np.random.Generator, hidden: int = 4, drive: float | None = None
) -> Genome:
    """A random genome with hidden tanh nodes, recurrent links and self-loops.

    Outputs get random links from inputs; each hidden node reads a few inputs and feeds an
    output; hidden-to-hidden links in both directions create cycles; outputs loop on themselves.
    The stop output's bias is kept low so the robots mostly move; ``drive`` sets the wheel
    outputs' biases and minus twice it the stop output's (a large one makes robots fast, so they
    die early in the sharing task).
    """
    n_out = 3
    nodes = io_nodes(n_inputs, n_out, rng.uniform(-1, 1, n_out))
    nodes[n_inputs + 2] = NodeGene(n_inputs + 2, "output", -2.0, "sigmoid")
    if drive is not None:
        for k in (0, 1):
            nodes[n_inputs + k] = NodeGene(n_inputs + k, "output", drive, "sigmoid")
        nodes[n_inputs + 2] = NodeGene(n_inputs + 2, "output", -2.0 * drive, "sigmoid")
    hidden_ids = [n_inputs + n_out + k for k in range(hidden)]
    nodes += [NodeGene(h, "hidden", float(rng.uniform(-1, 1)), "tanh") for h in hidden_ids]
    pairs: set[tuple[int, int]] = set()
    for o in range(n_inputs, n_inputs + n_out):
        for i in rng.choice(n_inputs, size=min(8, n_inputs), replace=False):
            pairs.add((int(i), o))
        pairs.add((o, o))
    for k, h in enumerate(hidden_ids):
        for i in rng.choice(n_inputs, size=3, replace=False):
            pairs.add((int(i), h))
        pairs.add((h, n_inputs + k % n_out))
        pairs.add((hidden_ids[(k + 1) % hidden], h))
    pairs.add((n_inputs + 1, hidden_ids[0]))
    connections = [
        ConnectionGene(i, s, d, float(rng.uniform(-2, 2)), enabled=bool(rng.random() > 0.05))
        for i, (s, d) in enumerate(sorted(pairs))
    ]
    return make_genome(n_inputs, n_out, nodes, connections)
