"""The ask/tell population: elitism, serialisation, robustness, and a small XOR run."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import numpy.typing as npt
import pytest

from swarmtai.errors import SwarmtaiError
from swarmtai.neat.config import NeatConfig
from swarmtai.neat.genome import Genome
from swarmtai.neat.genome_json import genome_to_dict
from swarmtai.neat.population import Population
from swarmtai.xor import XOR_CONFIG, run_xor, xor_fitness

SMALL = NeatConfig(population=30)


def scored(pop: Population) -> list[float]:
    return [xor_fitness(g)[0] for g in pop.ask()]


def snapshot(pop: Population) -> str:
    return json.dumps([genome_to_dict(g) for g in pop.ask()])


def test_ask_returns_the_initial_population() -> None:
    pop = Population(26, 3, SMALL, np.random.default_rng(0))
    genomes = pop.ask()
    assert len(genomes) == 30
    assert all(g.complexity == 107 for g in genomes)


def test_offspring_count_and_elitism_keep_the_champion() -> None:
    pop = Population(2, 1, SMALL, np.random.default_rng(1))
    for _ in range(5):
        before = pop.ask()
        scores = scored(pop)
        report = pop.tell(scores)
        assert len(pop.ask()) == 30
        assert report.best_genome == before[int(np.argmax(scores))]
        assert report.best_genome in pop.ask()  # copied unmutated
        assert sum(report.species_sizes) == 30


def test_save_load_continue_is_bit_identical() -> None:
    a = Population(2, 1, dataclasses.replace(XOR_CONFIG, population=40), np.random.default_rng(7))
    for _ in range(6):
        a.tell(scored(a))
    saved = json.dumps(a.to_dict())
    b = Population.from_dict(json.loads(saved))
    assert json.dumps(b.to_dict()) == saved
    for _ in range(8):
        a.tell(scored(a))
        b.tell(scored(b))
        assert snapshot(a) == snapshot(b)
    assert a.generation == b.generation == 14
    assert a.rng.random() == b.rng.random()


@pytest.mark.parametrize(
    "make_scores",
    [
        lambda n, rng: np.zeros(n),
        lambda n, rng: np.full(n, 3.5),
        lambda n, rng: -rng.uniform(1, 100, n),
        lambda n, rng: rng.uniform(-1e6, 1e6, n),
        lambda n, rng: np.where(np.arange(n) == 0, 1.0, 0.0),
    ],
    ids=["all-zero", "all-equal", "negative", "huge", "one-winner"],
)
def test_any_finite_scores_work(make_scores) -> None:
    rng = np.random.default_rng(2)
    pop = Population(3, 2, SMALL, np.random.default_rng(3))
    for _ in range(20):
        pop.tell(make_scores(30, rng))
        assert len(pop.ask()) == 30


def test_nan_and_wrong_length_are_clear_errors() -> None:
    pop = Population(2, 1, SMALL, np.random.default_rng(0))
    scores = np.ones(30)
    scores[4] = np.nan
    with pytest.raises(SwarmtaiError, match="score of genome 4 is not finite"):
        pop.tell(scores)
    with pytest.raises(SwarmtaiError, match="needs 30 scores"):
        pop.tell(np.ones(29))


def test_collapse_to_one_species_and_tiny_species() -> None:
    """A huge threshold puts everyone in one species; a tiny one makes many one-member
    species (offspring may then be only mutated copies)."""
    one = Population(
        2, 1, dataclasses.replace(SMALL, threshold=1e9, target_species=1), np.random.default_rng(4)
    )
    many = Population(
        2,
        1,
        dataclasses.replace(SMALL, threshold=1e-9, threshold_min=1e-9, threshold_step=0.0),
        np.random.default_rng(5),
    )
    for _ in range(10):
        assert one.tell(scored(one)).species == 1
        report = many.tell(scored(many))
        assert report.species > 10
        assert len(many.ask()) == 30


def test_stagnant_species_are_removed_but_not_the_best() -> None:
    """Equal scores never improve a species, so every species is removed 3 generations after
    it was founded - except the one holding the best individual (index 0 on ties)."""
    cfg = dataclasses.replace(SMALL, stagnation=3)
    pop = Population(2, 1, cfg, np.random.default_rng(6))
    removed = 0
    for _ in range(15):
        gen = pop.generation
        report = pop.tell(np.ones(30))
        removed += report.species - len(pop.species)
        for sp in pop.species:
            assert gen - sp.last_improved < 3 or 0 in sp.members
        assert len(pop.ask()) == 30
    assert removed > 0


def test_corrupt_state_is_a_clear_error() -> None:
    pop = Population(2, 1, SMALL, np.random.default_rng(0))
    state = pop.to_dict()
    del state["tracker"]
    with pytest.raises(SwarmtaiError, match="corrupt NEAT state"):
        Population.from_dict(state)
    with pytest.raises(SwarmtaiError, match="format"):
        Population.from_dict({**pop.to_dict(), "format": "other/1"})


def test_xor_is_solved() -> None:
    """A fast XOR check of the whole loop: seeds 0-2 all solve within 150 generations."""
    generations = [run_xor(seed) for seed in range(3)]
    assert all(g is not None and g < 150 for g in generations), generations


def _two_species_population(cfg: NeatConfig, ages: tuple[int, int]) -> Population:
    """20 genomes: 10 with the single link 0 -> 2 (species A), 10 with 1 -> 2 (species B), far
    apart (delta = 2 > threshold 1); structural mutations off so children stay in their
    parents' species. The species are pre-made with the given ages at generation 0."""
    from swarmtai.neat.genome import ConnectionGene, io_nodes, make_genome
    from swarmtai.neat.species import Species

    def one_link(src: int, weight: float) -> Genome:
        return make_genome(2, 1, io_nodes(2, 1, [0.0]), [ConnectionGene(src, src, 2, weight)])

    genomes = [one_link(0, 0.1 * k) for k in range(10)] + [one_link(1, 0.1 * k) for k in range(10)]
    pop = Population(2, 1, cfg, np.random.default_rng(21), initial=genomes)
    pop.species = [Species(0, genomes[0], -ages[0]), Species(1, genomes[10], -ages[1])]
    pop.next_species_id = 2
    return pop


STRUCTURE_OFF = NeatConfig(
    population=20, add_node_rate=0.0, add_connection_rate=0.0, threshold=1.0, threshold_step=0.0
)


def _species_a(pop: Population) -> int:
    return sum(1 for g in pop.ask() if g.connections[0].src == 0)


def test_age_scaling_allocates_offspring() -> None:
    """Equal raw scores 1.0; A is 100 generations old (x0.7), B is new (x1.2): A gets
    20 * 0.7 / 1.9 = 7.37 -> 7 offspring and B 12.63 -> 13. Without the scaling: 10 and 10."""
    pop = _two_species_population(STRUCTURE_OFF, ages=(100, 0))
    pop.tell(np.ones(20))
    assert _species_a(pop) == 7
    flat = dataclasses.replace(STRUCTURE_OFF, old_penalty=1.0, youth_boost=1.0)
    pop = _two_species_population(flat, ages=(100, 0))
    pop.tell(np.ones(20))
    assert _species_a(pop) == 10


def test_neat4j_stagnation_counts_a_rising_average_as_improvement() -> None:
    """Species B once had a member scoring 5 (its best score ever), and its members now score
    0.1 + 0.08 g in generation g: its best never rises, its average does. NEAT4J's rule
    (average or best) keeps B alive; the best-score rule removes it after ``stagnation`` = 3
    generations. A holds the champion (score 2) and is never removed."""

    def scores(pop: Population) -> npt.NDArray[np.float64]:
        rising = 0.1 + 0.08 * pop.generation
        return np.array([2.0 if g.connections[0].src == 0 else rising for g in pop.ask()])

    results = {}
    for rule in ("neat4j", "best"):
        cfg = dataclasses.replace(
            STRUCTURE_OFF, stagnation=3, youth_boost=1.0, stagnation_rule=rule
        )
        pop = _two_species_population(cfg, ages=(20, 20))
        pop.species[1].best_score = 5.0
        for _ in range(8):
            pop.tell(scores(pop))
        results[rule] = sorted(s.id for s in pop.species)
    assert results == {"neat4j": [0, 1], "best": [0]}
