"""Phenotype compilation: recurrent links, evaluation order, CSR batches (docs/evolution.md,
"NEAT")."""

from __future__ import annotations

import math

import numpy as np

from swarmtai.neat.genome import ConnectionGene, NodeGene, io_nodes, make_genome
from swarmtai.neat.phenotype import activate, compile_genome, flatten, recurrent_links


def sig(x: float) -> float:
    return 1.0 / (1.0 + math.exp(-x))


def cyclic_genome():
    """Inputs 0, 1; output 2; hidden 3, 4.

    Links 0->3, 3->4, 4->3 (a cycle), 4->2, 2->2 (self-loop), 1->2. The DFS from input 0 visits
    0, 3, 4, finds 4->3 closing a cycle, then 4->2 and the self-loop 2->2.
    """
    nodes = [
        *io_nodes(2, 1, [0.5]),
        NodeGene(3, "hidden", 0.1, "tanh"),
        NodeGene(4, "hidden", -0.2, "tanh"),
    ]
    links = [(0, 3, 1.0), (3, 4, 2.0), (4, 3, -1.0), (4, 2, 1.5), (2, 2, 0.5), (1, 2, -0.7)]
    conns = [ConnectionGene(i, s, d, w) for i, (s, d, w) in enumerate(links)]
    return make_genome(2, 1, nodes, conns)


def test_back_edges_and_order() -> None:
    order, back = recurrent_links(cyclic_genome())
    assert back == {(4, 3), (2, 2)}
    assert order == [1, 0, 3, 4, 2]
    ph = compile_genome(cyclic_genome())
    assert ph.order.tolist() == [3, 4, 2]
    assert ph.conn_recurrent.sum() == 2


def test_activation_two_steps_by_hand() -> None:
    ph = compile_genome(cyclic_genome())
    x = [0.3, 0.8]
    v1 = activate(ph, x)
    h3 = math.tanh(0.1 + 1.0 * 0.3 - 1.0 * 0.0)  # 4->3 is recurrent: previous value 0
    h4 = math.tanh(-0.2 + 2.0 * h3)
    o = sig(0.5 + 1.5 * h4 + 0.5 * 0.0 - 0.7 * 0.8)  # self-loop reads previous output 0
    assert np.allclose(v1, [0.3, 0.8, o, h3, h4], rtol=0, atol=1e-15)
    v2 = activate(ph, x, v1)
    h3b = math.tanh(0.1 + 0.3 - h4)
    h4b = math.tanh(-0.2 + 2.0 * h3b)
    ob = sig(0.5 + 1.5 * h4b + 0.5 * o - 0.56)
    assert np.allclose(v2[2:], [ob, h3b, h4b], rtol=0, atol=1e-15)


def test_disabled_links_are_dropped() -> None:
    g = make_genome(
        1,
        1,
        io_nodes(1, 1, [0.0]),
        [ConnectionGene(0, 0, 1, 3.0, enabled=False)],
    )
    ph = compile_genome(g)
    assert ph.conn_src.size == 0
    assert activate(ph, [1.0])[1] == 0.5


def test_unreachable_hidden_node_is_still_evaluated() -> None:
    nodes = [*io_nodes(1, 1, [0.0]), NodeGene(5, "hidden", 0.3, "tanh")]
    g = make_genome(1, 1, nodes, [ConnectionGene(0, 5, 1, 1.0)])
    ph = compile_genome(g)
    assert ph.order.tolist() == [2, 1]  # hidden id 5 has local index 2, before the output
    assert np.isclose(activate(ph, [0.0])[1], sig(math.tanh(0.3)))


def test_flatten_offsets() -> None:
    a, b = compile_genome(cyclic_genome()), compile_genome(cyclic_genome())
    batch = flatten([a, b])
    assert batch.eval_start.tolist() == [0, 3, 6]
    assert batch.conn_start.tolist() == [0, 2, 3, 6, 8, 9, 12]
    assert batch.max_nodes == 5
    assert batch.conn_weight.dtype == np.float32
