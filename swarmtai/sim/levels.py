"""The order in which the kernel evaluates a network's nodes: level by level.

A phenotype lists its nodes in the reverse post-order of NEAT4J's depth-first search
(:mod:`swarmtai.neat.phenotype`), which puts a chain of nodes, each feeding the next, one after
the other. Every node's activation is a long chain of dependent arithmetic, so a processor
evaluating such a list waits on each node in turn. :func:`by_levels` reorders each genome's
nodes by their *level* (1 + the highest level among the nodes feeding them through forward
links; inputs and recurrent links do not count), keeping the phenotype's order within a level.
Nodes of one level do not read each other, so the processor can overlap their activations.

Any order in which every forward link's source comes before its target gives the same floats:
a node adds the same terms in the same order whatever is evaluated between two nodes, and a
recurrent link reads the previous step. So the results are bit-identical to evaluating in the
phenotype's order (tests/sim/test_levels.py); only the kernel's batch is reordered, the NumPy
reference evaluates the phenotypes as they are.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from swarmtai.neat.phenotype import PhenotypeBatch


def node_levels(batch: PhenotypeBatch) -> list[int]:
    """(E,) each evaluated node's level (module docstring), 1 for a node fed only by inputs and
    recurrent links. Plain Python: a node's level needs its sources' first."""
    start = batch.conn_start.tolist()
    src = batch.conn_src.tolist()
    rec = batch.conn_recurrent.tolist()
    order = batch.order.tolist()
    eval_start = batch.eval_start.tolist()
    levels = [0] * len(order)
    for g in range(batch.n_genomes):
        level_of: dict[int, int] = {}  # local node index -> level; inputs are absent (0)
        for e in range(eval_start[g], eval_start[g + 1]):
            feeding = [level_of.get(src[q], 0) for q in range(start[e], start[e + 1]) if not rec[q]]
            levels[e] = 1 + max(feeding, default=0)
            level_of[order[e]] = levels[e]
    return levels


def by_levels(batch: PhenotypeBatch) -> PhenotypeBatch:
    """``batch`` with each genome's nodes in level order (stable: the phenotype's order within a
    level), each node keeping its links in their order."""
    levels = np.array(node_levels(batch), np.int64)
    n_evals = len(levels)
    genome = np.repeat(np.arange(batch.n_genomes), np.diff(batch.eval_start))
    perm = np.lexsort((np.arange(n_evals), levels, genome))  # new entry i is old perm[i]
    counts = np.diff(batch.conn_start)[perm]
    conn_start = np.concatenate([[0], np.cumsum(counts)]).astype(np.int32)
    # new link q is old link: the old start of its node plus its rank within the node
    first = np.repeat(batch.conn_start[:-1][perm], counts)
    rank = np.arange(int(conn_start[-1])) - np.repeat(conn_start[:-1], counts)
    links = (first + rank).astype(np.int64)
    n_links = len(batch.conn_src)
    if len(links) < n_links:  # the one-element stand-in of a batch without links
        links = np.concatenate([links, np.arange(len(links), n_links)])
    return dataclasses.replace(
        batch,
        order=batch.order[perm],
        bias=batch.bias[perm],
        steepness=batch.steepness[perm],
        activation=batch.activation[perm],
        conn_start=conn_start,
        conn_src=batch.conn_src[links],
        conn_weight=batch.conn_weight[links],
        conn_recurrent=batch.conn_recurrent[links],
    )
