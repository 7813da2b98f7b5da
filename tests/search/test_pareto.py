"""The Pareto strategies on constructed generations: a front and its crowding distances by hand,
the scores that keep NSGA-II's order, a local-competition score, and both strategies through a
run's configuration (swarmtai/search/strategies/pareto.py, multiobjective.py, nslc.py)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from swarmtai.search.novelty import neighbour_distances, novelty
from swarmtai.search.strategies.nslc import local_competition
from swarmtai.search.strategies.pareto import crowding_distances, pareto_fronts, pareto_scores
from tests.search.helpers import make, score

POINTS = np.array([[1, 5], [2, 4], [3, 3], [4, 1], [1, 1], [2, 2], [0, 0]], float)
"""Both objectives maximised. Front 0: (1,5), (2,4), (3,3), (4,1); then (2,2); then (1,1)
(dominated by (2,2)); then (0,0)."""


def test_the_fronts_of_a_constructed_population() -> None:
    fronts = pareto_fronts(POINTS)
    assert [f.tolist() for f in fronts] == [[0, 1, 2, 3], [5], [4], [6]]


def test_crowding_distances_by_hand() -> None:
    """Front 0 sorted on objective 1 is 1, 2, 3, 4 (range 3), on objective 2 is 1, 3, 4, 5
    (range 4); the extremes are infinite. (2, 4): (3 - 1)/3 + (5 - 3)/4 = 1.1667; (3, 3):
    (4 - 2)/3 + (4 - 1)/4 = 1.4167; pymoo divides by the 2 objectives."""
    crowding = crowding_distances(POINTS[[0, 1, 2, 3]])
    assert crowding[[0, 3]].tolist() == [np.inf, np.inf]
    assert crowding[1] == pytest.approx((2 / 3 + 2 / 4) / 2)
    assert crowding[2] == pytest.approx((2 / 3 + 3 / 4) / 2)


def test_scores_keep_the_crowded_comparison_order() -> None:
    """R = 4 fronts: front 0 scores 4 + (members with smaller crowding) / 4: the extremes 2/4,
    (3, 3) 1/4, (2, 4) 0; the single-member fronts 3, 2, 1."""
    scores, _ = pareto_scores(POINTS)
    assert scores.tolist() == [4.5, 4.0, 4.25, 4.5, 2.0, 3.0, 1.0]


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 5), st.integers(0, 5)), min_size=1, max_size=25))
def test_a_dominating_individual_always_scores_higher(points) -> None:
    values = np.asarray(points, float)
    scores, fronts = pareto_scores(values)
    assert sorted(np.concatenate(fronts).tolist()) == list(range(len(points)))
    assert np.all(scores >= 1.0)
    assert np.all(scores < len(fronts) + 1)
    for i in range(len(points)):
        for j in range(len(points)):
            if np.all(values[i] >= values[j]) and np.any(values[i] > values[j]):
                assert scores[i] > scores[j]


def test_local_competition_by_hand() -> None:
    """Four individuals on a line at 0, 1, 3, 7 with fitness 0.2, 0.5, 0.1, 0.9, and one
    archived point at 8 with fitness 0.95; k = 2.
    - 0: nearest 1 (d 1, fit 0.5), 3 (d 3, 0.1): beats one of two -> 0.5; novelty 2
    - 1: nearest 0 (1), 3 (2): fit 0.5 beats both -> 1.0; novelty 1.5
    - 3: nearest 1 (2), 0 (3): fit 0.1 beats none -> 0.0; novelty 2.5
    - 7: nearest 8 (1, archive), 3 (4): 0.9 beats 0.1 only -> 0.5; novelty 2.5"""
    population, archive = np.array([[0.0], [1.0], [3.0], [7.0]]), np.array([[8.0]])
    fitness = np.array([0.2, 0.5, 0.1, 0.9])
    from swarmtai.behaviours import BEHAVIOURS

    d = neighbour_distances(BEHAVIOURS["simple"], None, population, archive)
    nov, lc = local_competition(d, fitness, np.append(fitness, 0.95), 2)
    assert lc.tolist() == [0.5, 1.0, 0.0, 0.5]
    assert nov.tolist() == [2.0, 1.5, 2.5, 2.5]
    assert nov == pytest.approx(novelty(population, archive, 2))  # Eq. 1, as novelty search


def test_local_competition_alone_and_with_ties() -> None:
    alone = local_competition(np.full((1, 1), np.inf), np.array([0.5]), np.array([0.5]), 15)
    assert [a.tolist() for a in alone] == [[0.0], [0.0]]
    # equal distances: the lower column (the population before the archive) comes first
    d = np.array([[np.inf, 1.0, 1.0]])
    _, lc = local_competition(d, np.array([0.5]), np.array([0.5, 0.1, 0.9]), 1)
    assert lc.tolist() == [1.0]  # its neighbour is column 1 (0.1), not the archived 0.9


def test_nslc_keeps_the_fitness_of_its_archive_and_scores_by_pareto_rank() -> None:
    """k = 2, the archive empty in generation 0: (novelty, local competition) of 0, 1, 3, 7
    with fitness 0.2, 0.5, 0.1, 0.9 are (2, 0.5), (1.5, 1), (2.5, 0), (5, 1). The last
    dominates all; the other three are one front, its extremes 1 and 3 crowded infinitely:
    scores 1, 1 + 1/3, 1 + 1/3, 2."""
    nslc = make("nslc", k=2, archive_probability=1.0)
    population = np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0], [7.0, 0.0]])
    fitness = np.array([0.2, 0.5, 0.1, 0.9])
    scores = score(nslc, fitness, population, 0, np.random.default_rng(0))
    assert scores.tolist() == pytest.approx([1.0, 1 + 1 / 3, 1 + 1 / 3, 2.0])
    assert nslc.record() == {"mc": None, "rho": None, "fronts": 2, "front_size": 1}
    assert nslc.archive.fitness.tolist() == fitness.tolist()
    assert nslc.archive.to_arrays()["fitness"].tolist() == fitness.tolist()
    # generation 1 at 0.5, 1.5, 3.5, 7.5 with fitness 0: nobody beats anyone, archived or not;
    # novelty against the archived 0, 1, 3, 7 is 0.5, 0.75, 1.25, 2.25: four fronts of one
    again = score(nslc, np.zeros(4), population + 0.5, 1, np.random.default_rng(1))
    assert again.tolist() == [1.0, 2.0, 3.0, 4.0]
    assert nslc.record()["fronts"] == 4
    assert len(nslc.archive) == 8


def test_multiobjectivisation_ranks_fitness_against_novelty() -> None:
    """k = 1, no archive: novelty of 0, 1, 3, 7 is 1, 1, 2, 4. Fitness 0.9, 0.1, 0.5, 0.0:
    non-dominated are 0 (0.9, 1), 2 (0.5, 2) and 3 (0.0, 4); 1 (0.1, 1) is dominated by 0."""
    mo = make("nsga-novelty", k=1, archive_probability=0.0)
    population = np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0], [7.0, 0.0]])
    scores = score(mo, np.array([0.9, 0.1, 0.5, 0.0]), population, 0, np.random.default_rng(0))
    # front 0 {0, 2, 3}: crowding inf, finite, inf -> 2 + 1/3, 2 + 0, 2 + 1/3; front 1: 1
    assert scores.tolist() == pytest.approx([2 + 1 / 3, 1.0, 2.0, 2 + 1 / 3])
    assert mo.record() == {"mc": None, "rho": None, "fronts": 2, "front_size": 3}
