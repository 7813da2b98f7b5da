"""What of a network changes between two sensor updates (docs/model.md, step 2).

Sensors update every ``sensor_period``-th step and every input holds its reading in between, so
on those held steps a node whose value depends only on inputs, through forward links from nodes
like it, takes exactly the value it had in the previous step. Only the other nodes, *moving*
ones, need computing: those with a recurrent link (it reads the previous step, which changes) or
a link from a moving node. Of a moving node's links, those from held nodes (forward links from
nodes that do not move) add the same sum on every held step.

:func:`held_links` sorts each node's incoming links so that those held ones come first, in
their own order, then the others, in theirs. A sensor step computes ``bias + held links`` into
the node's *partial* sum and goes on with the rest; a held step copies every held node and
starts a moving node from its partial sum. Both add the same terms in the same order, so a held
step gives the same floats as computing the whole network again with the same code
(``TaichiSimulator(held_steps=False)``; tests/sim/test_held.py). On the committed evolved
sharing population (docs/performance.md) a held step computes 7 of 113 links and 5 of 16 nodes
on average (aggregation's: 17 of 90 and 9 of 15); a network without recurrent links computes
none.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from swarmtai.neat.phenotype import PhenotypeBatch


@dataclass(frozen=True)
class HeldLinks:
    """The kernel's view of which links and nodes change on held steps."""

    link_order: npt.NDArray[np.int64]
    """(C,) the batch's links in their new order: ``new[q] = old[link_order[q]]``."""
    conn_split: npt.NDArray[np.int32]
    """(E,) node e's links ``conn_start[e]:conn_split[e]`` (new order) read held values; the
    rest, up to ``conn_start[e + 1]``, change on held steps."""
    moving: npt.NDArray[np.int32]
    """(E,) 1 for a node that must be computed on held steps, 0 for one that is copied."""


def held_links(batch: PhenotypeBatch) -> HeldLinks:
    """The :class:`HeldLinks` of every genome of ``batch`` (module docstring). Plain Python
    over lists: a node's status needs its sources' first, one node after the other, and a
    paper-size batch has some 3000 nodes, too few for NumPy to pay per node."""
    start = batch.conn_start.tolist()
    src = batch.conn_src.tolist()
    rec = batch.conn_recurrent.tolist()
    order = batch.order.tolist()
    eval_start = batch.eval_start.tolist()
    link_order = list(range(max(start[-1], len(src))))
    split = start[1:]  # a node that does not move: every link held
    moving = [0] * len(order)
    for g in range(batch.n_genomes):
        moves: set[int] = set()  # local indices of this genome's moving nodes
        for e in range(eval_start[g], eval_start[g + 1]):
            a, b = start[e], start[e + 1]
            kept = [q for q in range(a, b) if not rec[q] and src[q] not in moves]
            if len(kept) < b - a:
                kept_set = set(kept)
                link_order[a:b] = kept + [q for q in range(a, b) if q not in kept_set]
                split[e] = a + len(kept)
                moving[e] = 1
                moves.add(order[e])
    return HeldLinks(
        np.array(link_order, np.int64), np.array(split, np.int32), np.array(moving, np.int32)
    )
