"""NEAT operators with exact expectations (Stanley & Miikkulainen 2002; NEAT4J's rules)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from swarmtai.errors import SwarmtaiError
from swarmtai.neat.config import NeatConfig
from swarmtai.neat.crossover import crossover
from swarmtai.neat.genome import ConnectionGene, NodeGene, io_nodes, make_genome
from swarmtai.neat.innovation import InnovationTracker
from swarmtai.neat.mutation import (
    add_connection,
    add_node,
    perturb_biases,
    perturb_steepness,
    perturb_weights,
)
from swarmtai.neat.reproduction import (
    age_factor,
    allocate_offspring,
    breed_species,
    shared_scores,
    shifted_scores,
)
from swarmtai.neat.species import Species, adjust_threshold, compatibility

CFG = NeatConfig()
ZERO_HIDDEN_BIAS = NeatConfig(hidden_bias_range=0.0)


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
    child = add_node(g, rng, ZERO_HIDDEN_BIAS, tracker)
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
    twin = add_node(g, np.random.default_rng(0), ZERO_HIDDEN_BIAS, tracker)
    assert twin == child
    tracker.new_generation()
    later = add_node(g, np.random.default_rng(0), ZERO_HIDDEN_BIAS, tracker)
    assert {c.innovation for c in later.connections} == {0, 1, 4, 5}
    assert later.node(4).kind == "hidden"


def test_new_hidden_biases_spread_over_minus_one_one() -> None:
    """NEAT4J gives a new hidden node a bias from U(-1, 1): 500 splits with a fixed seed cover
    both signs and come near both ends, never beyond them."""
    g = genome([(0, 0, 2, 0.7)])
    rng = np.random.default_rng(11)
    biases = np.array(
        [add_node(g, rng, CFG, InnovationTracker(1, 3)).node(3).bias for _ in range(500)]
    )
    assert biases.min() >= -1.0
    assert biases.max() <= 1.0
    assert biases.min() < -0.95
    assert biases.max() > 0.95
    assert np.mean(biases > 0) == pytest.approx(0.5, abs=0.07)
    assert np.histogram(biases, bins=4, range=(-1, 1))[0].min() > 90  # about 125 per quarter


def test_steepness_is_perturbed_in_about_ten_percent_of_output_nodes() -> None:
    """Per output node, p = 0.10: k += U(-0.5, 0.5); hidden nodes and inputs never change."""
    g = make_genome(
        2,
        3,
        [*io_nodes(2, 3, [0.0] * 3, [0.3, -0.2, 0.9]), NodeGene(5, "hidden", 0.0, "tanh")],
        [ConnectionGene(0, 0, 2, 1.0)],
    )
    rng = np.random.default_rng(12)
    changed, deltas = 0, []
    for _ in range(1000):
        child = perturb_steepness(g, rng, CFG)
        assert child.node(5) == g.node(5)
        for o in (2, 3, 4):
            d = child.node(o).steepness - g.node(o).steepness
            if d != 0.0:
                changed += 1
                deltas.append(d)
    assert changed / 3000 == pytest.approx(0.10, abs=0.015)
    assert max(abs(d) for d in deltas) <= 0.5
    assert max(deltas) > 0.45
    assert min(deltas) < -0.45
    fixed = dataclasses.replace(CFG, evolve_steepness=False, steepness_mutation_rate=1.0)
    assert perturb_steepness(g, rng, fixed) == g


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


def test_scores_are_shifted_only_when_one_is_negative() -> None:
    """NEAT4J allocates on raw scores; a negative score shifts them all so the worst is 0."""
    rep = genome([(0, 0, 2, 1.0)])
    species = [Species(0, rep, 0, members=[0, 1, 2]), Species(1, rep, 0, members=[3])]
    negative = shifted_scores(np.array([-3.0, -1.0, -2.0, 5.0]), CFG)
    assert shared_scores(negative, species) == pytest.approx([(0 + 2 + 1) / 3, 8.0])
    raw = shifted_scores(np.array([1.0, 3.0, 2.0, 0.5]), CFG)
    assert shared_scores(raw, species) == pytest.approx([2.0, 0.5])
    always = shifted_scores(np.array([1.0, 3.0, 2.0, 0.5]), NeatConfig(score_shift="always"))
    assert shared_scores(always, species) == pytest.approx([1.5, 0.0])


def test_age_factor_by_hand() -> None:
    """NEAT4J adjustFitness: age > 80 -> x0.7, age < 10 -> x1.2, otherwise x1."""
    assert [age_factor(a, CFG) for a in (0, 9, 10, 80, 81, 300)] == [1.2, 1.2, 1.0, 1.0, 0.7, 0.7]
    off = NeatConfig(old_penalty=1.0, youth_boost=1.0)
    assert {age_factor(a, off) for a in (0, 50, 100)} == {1.0}


def test_crossover_children_are_mutated() -> None:
    """Every non-elite child of a 2-member pool with crossover_fraction = 1 is a crossover; with
    mutate_crossover_children they also carry mutations (weights perturbed with p = 1 here), so
    none equals a plain crossover of the two parents, which it does with the key off."""
    a = genome([(0, 0, 2, 1.0), (1, 1, 2, 2.0)], biases=(0.1,))
    b = genome([(0, 0, 2, -1.0), (1, 1, 2, -2.0)], biases=(0.9,))
    cfg = NeatConfig(
        crossover_fraction=1.0, survival_threshold=1.0, weight_mutation_rate=1.0, elitism=0
    )
    scores = np.array([2.0, 1.0])
    plain = {
        tuple(c.weight for c in crossover(x, y, np.random.default_rng(s), cfg).connections)
        for s in range(50)
        for x, y in ((a, b), (b, a))
    }
    assert plain == {(1.0, 2.0), (1.0, -2.0), (-1.0, 2.0), (-1.0, -2.0)}
    for flag, expect_plain in ((True, False), (False, True)):
        kids = breed_species(
            [0, 1],
            40,
            [a, b],
            scores,
            np.random.default_rng(13),
            dataclasses.replace(cfg, mutate_crossover_children=flag),
            InnovationTracker(2, 4),
        )
        weights = {tuple(c.weight for c in k.connections) for k in kids}
        assert (weights <= plain) is expect_plain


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
