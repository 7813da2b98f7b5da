"""NEAT operators with exact expectations (Stanley & Miikkulainen 2002; DESIGN.md §5)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from swarmtai.errors import SwarmtaiError
from swarmtai.neat.config import NeatConfig
from swarmtai.neat.crossover import crossover
from swarmtai.neat.genome import ConnectionGene, NodeGene, io_nodes, make_genome
from swarmtai.neat.innovation import InnovationTracker
from swarmtai.neat.mutation import add_connection, add_node, perturb_biases, perturb_weights
from swarmtai.neat.reproduction import allocate_offspring, shared_scores
from swarmtai.neat.species import Species, adjust_threshold, compatibility

CFG = NeatConfig()


def genome(links, hidden=(), biases=(0.0,)):
    """Inputs 0, 1; output 2; optional hidden nodes; links as (innovation, src, dst, weight)."""
    nodes = io_nodes(2, 1, biases) + [NodeGene(h, "hidden", 0.0, "tanh") for h in hidden]
    conns = [ConnectionGene(i, s, d, w) for i, s, d, w in links]
    return make_genome(2, 1, nodes, conns)


def test_compatibility_by_hand() -> None:
    """a: innovations 0, 1, 3; b: 0, 1, 2, 4, 5. Matching 0, 1 (|dw| = 0.5, 1.0: mean 0.75);
    disjoint 2, 3 (both <= min(max) = 3); excess 4, 5. N = 5.
    delta = 1*2/5 + 1*2/5 + 0.4*0.75 = 1.1."""
    a = genome([(0, 0, 2, 1.0), (1, 1, 2, 0.0), (3, 3, 2, 0.3)], hidden=[3])
    b = genome(
        [(0, 0, 2, 0.5), (1, 1, 2, 1.0), (2, 0, 3, 1.0), (4, 3, 2, 0.2), (5, 1, 3, 0.0)],
        hidden=[3],
    )
    assert compatibility(a, b, CFG) == pytest.approx(1.1)
    assert compatibility(b, a, CFG) == pytest.approx(1.1)
    assert compatibility(a, a, CFG) == 0.0


def test_add_node_bookkeeping() -> None:
    g = genome([(0, 0, 2, 0.7), (1, 1, 2, -0.4)])
    tracker = InnovationTracker(next_innovation=2, next_node=3)
    rng = np.random.default_rng(0)
    child = add_node(g, rng, tracker)
    split = next(c for c in child.connections if not c.enabled)
    new = [c for c in child.connections if c.innovation >= 2]
    assert [n.id for n in child.nodes] == [0, 1, 2, 3]
    assert child.node(3).kind == "hidden"
    assert child.node(3).activation == "tanh"
    assert child.node(3).bias == 0.0
    assert [(c.innovation, c.src, c.dst, c.weight) for c in new] == [
        (2, split.src, 3, 1.0),
        (3, 3, split.dst, split.weight),
    ]
    assert child.complexity == g.complexity + 1 + 2 - 1
    # the same split in the same generation reuses the numbers; a new generation does not
    twin = add_node(g, np.random.default_rng(0), tracker)
    assert twin == child
    tracker.new_generation()
    later = add_node(g, np.random.default_rng(0), tracker)
    assert {c.innovation for c in later.connections} == {0, 1, 4, 5}
    assert later.node(4).kind == "hidden"


def test_add_connection_shares_innovations_within_a_generation() -> None:
    g = genome([(0, 0, 2, 0.5)])
    tracker = InnovationTracker(next_innovation=1, next_node=3)
    a = add_connection(g, np.random.default_rng(3), CFG, tracker)
    b = add_connection(g, np.random.default_rng(3), CFG, tracker)
    added = set(a.connections) - set(g.connections)
    assert len(added) == 1
    (link,) = added
    assert link.innovation == 1
    assert -1.0 <= link.weight <= 1.0
    assert {(c.src, c.dst, c.innovation) for c in b.connections} == {
        (c.src, c.dst, c.innovation) for c in a.connections
    }
    assert tracker.next_innovation == 2


def test_add_connection_without_recurrence_never_closes_a_cycle() -> None:
    """0 -> 3 -> 2 and 1 -> 2 exist; the only free feed-forward links are 0 -> 2 and 1 -> 3.
    Without recurrence no self-loop and no 2 -> 3 can appear."""
    g = genome([(0, 0, 3, 1.0), (1, 3, 2, 1.0), (2, 1, 2, 1.0)], hidden=[3])
    cfg = dataclasses.replace(CFG, allow_recurrent=False)
    seen = set()
    for seed in range(40):
        child = add_connection(g, np.random.default_rng(seed), cfg, InnovationTracker(3, 4))
        seen |= {(c.src, c.dst) for c in child.connections} - {(0, 3), (3, 2), (1, 2)}
    assert seen == {(0, 2), (1, 3)}
    full = genome([(0, 0, 2, 1.0), (1, 1, 2, 1.0)])
    assert add_connection(full, np.random.default_rng(0), cfg, InnovationTracker(2, 3)) == full


def test_add_connection_with_recurrence_can_add_self_loops() -> None:
    g = genome([(0, 0, 2, 1.0), (1, 1, 2, 1.0)])
    loops = [
        add_connection(g, np.random.default_rng(s), CFG, InnovationTracker(2, 3)) for s in range(30)
    ]
    assert any((2, 2) in {(c.src, c.dst) for c in child.connections} for child in loops)


def test_weight_and_bias_perturbation_ranges() -> None:
    g = genome([(0, 0, 2, 0.5), (1, 1, 2, -0.5)], biases=(0.2,))
    rng = np.random.default_rng(1)
    every = dataclasses.replace(CFG, weight_mutation_rate=1.0, bias_mutation_rate=1.0)
    w = perturb_weights(g, rng, every)
    assert all(
        0 < abs(a.weight - b.weight) <= 0.5
        for a, b in zip(w.connections, g.connections, strict=True)
    )
    b = perturb_biases(g, rng, every)
    assert 0 < abs(b.node(2).bias - 0.2) <= 0.1
    none = dataclasses.replace(CFG, weight_mutation_rate=0.0, bias_mutation_rate=0.0)
    assert perturb_biases(perturb_weights(g, rng, none), rng, none) == g


def test_crossover_inheritance() -> None:
    """Fitter: 0, 1, 3 (+node 3); other: 0, 1, 2, 4. The child has exactly the fitter's
    innovations; matching genes' weights come from either parent, both seen over many seeds."""
    fitter = genome([(0, 0, 2, 1.0), (1, 1, 2, 2.0), (3, 3, 2, 3.0)], hidden=[3], biases=(0.1,))
    other = genome(
        [(0, 0, 2, -1.0), (1, 1, 2, -2.0), (2, 0, 3, 9.0), (4, 1, 3, 9.0)],
        hidden=[3],
        biases=(0.9,),
    )
    weights0, biases = set(), set()
    for seed in range(30):
        child = crossover(fitter, other, np.random.default_rng(seed), CFG)
        assert [c.innovation for c in child.connections] == [0, 1, 3]
        assert child.connections[2].weight == 3.0
        assert [n.id for n in child.nodes] == [0, 1, 2, 3]
        weights0.add(child.connections[0].weight)
        biases.add(child.node(2).bias)
    assert weights0 == {1.0, -1.0}
    assert biases == {0.1, 0.9}


def test_crossover_disables_with_probability() -> None:
    a = genome([(0, 0, 2, 1.0), (1, 1, 2, 1.0)])
    b = make_genome(
        2, 1, a.nodes, [a.connections[0], dataclasses.replace(a.connections[1], enabled=False)]
    )
    disabled = [
        not crossover(a, b, np.random.default_rng(s), CFG).connections[1].enabled
        for s in range(400)
    ]
    assert np.mean(disabled) == pytest.approx(0.75, abs=0.06)


@pytest.mark.parametrize(
    ("shared", "sizes", "total", "expected"),
    [
        ([1.0, 1.0, 2.0], [5, 5, 5], 10, [3, 2, 5]),  # quotas 2.5, 2.5, 5: remainder to the first
        ([0.0, 0.0], [3, 1], 8, [6, 2]),  # all shares 0: in proportion to sizes
        ([0.3, 0.0, 0.6], [1, 1, 1], 200, [67, 0, 133]),
        ([1.0], [7], 200, [200]),
    ],
)
def test_offspring_allocation(shared, sizes, total, expected) -> None:
    counts = allocate_offspring(shared, sizes, total)
    assert counts == expected
    assert sum(counts) == total


def test_shared_scores_shift_negative_scores() -> None:
    scores = np.array([-3.0, -1.0, -2.0, 5.0])
    rep = genome([(0, 0, 2, 1.0)])
    species = [Species(0, rep, 0, members=[0, 1, 2]), Species(1, rep, 0, members=[3])]
    assert shared_scores(scores, species) == pytest.approx([(0 + 2 + 1) / 3, 8.0])


def test_threshold_steers_towards_target() -> None:
    assert adjust_threshold(0.5, 3, CFG) == pytest.approx(0.4)
    assert adjust_threshold(0.5, 12, CFG) == pytest.approx(0.6)
    assert adjust_threshold(0.5, 10, CFG) == 0.5
    assert adjust_threshold(0.1, 1, CFG) == 0.1  # never below the minimum


def test_config_rejects_bad_values() -> None:
    with pytest.raises(SwarmtaiError, match=r"neat\.add_node_rate"):
        NeatConfig(add_node_rate=1.5)
    with pytest.raises(SwarmtaiError, match=r"unknown key neat\.add_nod_rate"):
        NeatConfig.from_dict({"add_nod_rate": 0.1})
    with pytest.raises(SwarmtaiError, match=r"neat\.population must be int"):
        NeatConfig.from_dict({"population": 2.5})
    assert NeatConfig.from_dict({"c3": 1}).c3 == 1.0
