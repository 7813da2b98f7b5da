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
    """The :class:`HeldLinks` of every genome of ``batch`` (module docstring)."""
    start, src, rec = batch.conn_start, batch.conn_src, batch.conn_recurrent.astype(bool)
    n_eval = len(batch.order)
    link_order = np.arange(max(int(start[-1]), len(src)), dtype=np.int64)
    split = np.array(start[1:], np.int32)  # a node that does not move: every link held
    moving = np.zeros(n_eval, np.int32)
    for g in range(batch.n_genomes):
        moves = np.zeros(batch.max_nodes, bool)  # by local node index
        for e in range(int(batch.eval_start[g]), int(batch.eval_start[g + 1])):
            a, b = int(start[e]), int(start[e + 1])
            changing = rec[a:b] | moves[src[a:b]]
            if changing.any():
                links = np.arange(a, b)
                kept = links[~changing]
                link_order[a:b] = np.concatenate([kept, links[changing]])
                split[e] = a + len(kept)
                moving[e] = 1
                moves[batch.order[e]] = True
    return HeldLinks(link_order, split, moving)
