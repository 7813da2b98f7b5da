"""Novelty, PMCNS and scalarization with hand-computed values (paper Eq. 1, 9-12), through the
strategies a run builds."""

from __future__ import annotations

import numpy as np
import pytest

from swarmtai.search.novelty import Archive, novelty
from swarmtai.search.strategies.pmcns import minimal_criterion, pmcns_scores
from swarmtai.search.strategies.scalarization import min_max, scalarization_scores
from tests.search.helpers import make, score

LINE = np.array([[0.0], [1.0], [2.0], [3.0], [4.0]])


@pytest.mark.parametrize("method", ["balltree", "brute"])
def test_novelty_of_points_on_a_line(method: str) -> None:
    """k = 2: the ends' nearest others are at 1 and 2 (mean 1.5), inner points' at 1 and 1."""
    assert novelty(LINE, np.zeros((0, 1)), 2, method) == pytest.approx([1.5, 1, 1, 1, 1.5])


def test_archive_points_count_as_neighbours() -> None:
    """An archived point at 4.5 is 0.5 from the last point: its neighbours become 0.5 and 1."""
    scores = novelty(LINE, np.array([[4.5]]), 2)
    assert scores == pytest.approx([1.5, 1, 1, 1, 0.75])


def test_self_is_excluded_once_and_duplicates_count() -> None:
    points = np.array([[0.0, 0.0], [0.0, 0.0], [3.0, 4.0]])
    assert novelty(points, np.zeros((0, 2)), 1) == pytest.approx([0.0, 0.0, 5.0])


def test_fewer_points_than_k_uses_all_of_them() -> None:
    assert novelty(LINE[:3], np.zeros((0, 1)), 15) == pytest.approx([1.5, 1.0, 1.5])
    assert novelty(LINE[:1], np.zeros((0, 1)), 15) == pytest.approx([0.0])


def test_tree_and_brute_force_agree_in_high_dimensions() -> None:
    rng = np.random.default_rng(0)
    pop, arch = rng.random((60, 50)), rng.random((300, 50))
    a = novelty(pop, arch, 15, "balltree")
    b = novelty(pop, arch, 15, "brute")
    assert np.allclose(a, b, rtol=1e-12)


def test_minimal_criterion_sequence() -> None:
    """mc_g = mc_{g-1} + max(0, (v_g - mc_{g-1}) S), P = 0.5, S = 0.25, mc_0 = 0 (Eq. 9):
    medians 3 -> 0.75; 2 -> 0.75 + 1.25/4 = 1.0625; 0.5 (below) -> unchanged."""
    scorer = make("pmcns", k=1, archive_probability=0.0)
    rng = np.random.default_rng(0)
    behaviours = np.zeros((5, 2))
    fits = [
        np.array([0.0, 1.0, 2.0, 3.0, 4.0]),
        np.array([1.0, 2.0, 3.0, 4.0, 5.0]),
        np.array([0.0, 1.0, 2.0, 3.0, 9.0]),
        np.array([0.0, 0.0, 0.5, 7.0, 7.0]),
    ]
    expected = [0.0, 0.75, 1.0625, 1.0625]
    for g, (fit, mc) in enumerate(zip(fits, expected, strict=True)):
        behaviours = np.arange(10.0).reshape(5, 2) * (g + 1)
        scores = score(scorer, fit, behaviours, g, rng)
        assert scorer.mc == pytest.approx(mc)
        assert np.all((scores == 0) == (fit < mc))
    assert minimal_criterion(0.0, np.array([1.0, 2.0, 3.0]), 0.5, 1.0) == 2.0


def test_pmcns_scores() -> None:
    nov, fit = np.array([3.0, 2.0, 1.0]), np.array([0.1, 0.5, 0.9])
    assert pmcns_scores(nov, fit, 0.5).tolist() == [0.0, 2.0, 1.0]


def test_scalarization() -> None:
    """(1 - rho) fit_n + rho nov_n with rho = 0.75 (Eq. 11-12)."""
    nov, fit = np.array([1.0, 3.0, 2.0]), np.array([10.0, 0.0, 5.0])
    assert scalarization_scores(nov, fit, 0.75) == pytest.approx([0.25, 0.75, 0.5])
    # max = min: that term is 0 for everyone
    assert scalarization_scores(nov, np.full(3, 0.4), 0.75) == pytest.approx([0.0, 0.75, 0.375])
    assert min_max(np.full(4, 2.0)).tolist() == [0.0, 0.0, 0.0, 0.0]


def test_archive_additions() -> None:
    rng = np.random.default_rng(1)
    archive = Archive(2)
    assert archive.add(np.ones((4, 2)), 3, 1.0, rng) == 4
    assert archive.add(np.ones((4, 2)), 4, 0.0, rng) == 0
    added = archive.add(np.zeros((2000, 2)), 5, 0.02, rng)
    assert 20 < added < 60
    assert len(archive) == 4 + added
    assert archive.generations[:4].tolist() == [3, 3, 3, 3]
    archive.truncate(2)
    assert len(archive) == 2


def test_novelty_mode_uses_the_archive_of_earlier_generations() -> None:
    scorer = make("novelty", k=1, archive_probability=1.0)
    rng = np.random.default_rng(0)
    first = score(scorer, np.zeros(2), np.array([[0.0], [10.0]]), 0, rng)
    assert first.tolist() == [10.0, 10.0]
    second = score(scorer, np.zeros(2), np.array([[1.0], [9.0]]), 1, rng)
    assert second.tolist() == [1.0, 1.0]  # nearest are the archived 0 and 10
    assert len(scorer.archive) == 4


def test_fitness_and_random_modes() -> None:
    fit = np.array([0.3, 0.1])
    assert score(make("fitness"), fit, np.zeros((2, 1)), 0, np.random.default_rng(0)).tolist() == [
        0.3,
        0.1,
    ]
    rand = score(make("random"), fit, np.zeros((2, 1)), 0, np.random.default_rng(0))
    assert rand.tolist() == np.random.default_rng(0).random(2).tolist()


def test_a_strategy_from_config_takes_every_search_value() -> None:
    from swarmtai.config import build_config

    search = build_config("sharing-pmcns", ["search.k=7", "search.rho=0.3"]).search
    strategy = search.strategy(400)
    assert strategy.name == "pmcns"
    assert (strategy.context.k, search.rho) == (7, 0.3)
    assert (strategy.options.pmcns_percentile, strategy.options.pmcns_smoothing) == (
        search.pmcns_percentile,
        search.pmcns_smoothing,
    )
    c = strategy.context
    assert (c.archive_probability, c.knn) == (search.archive_probability, "auto")
    assert c.generations == 400
    assert (strategy.archive, strategy.mc) == (None, 0.0)
    assert strategy.record() == {"mc": 0.0, "rho": None}


def test_a_restored_strategy_scores_as_the_one_it_was_saved_from() -> None:
    """A checkpoint keeps the criterion (the archive's length is the run's); the stored archive
    may hold rows of a later, discarded generation, which the run drops before the restore."""
    rng = np.random.default_rng(4)
    scorer = make("pmcns", k=2, archive_probability=0.5)
    for g in range(3):
        score(scorer, rng.random(6), rng.random((6, 2)), g, rng)
    state = scorer.state()
    assert state == {"mc": scorer.mc}
    assert state["mc"] > 0.0
    assert len(scorer.archive) > 0
    saved = Archive(2, scorer.archive.behaviours.copy(), scorer.archive.generations.copy())
    stale = Archive(2, saved.behaviours.copy(), saved.generations.copy())
    stale.add(np.full((4, 2), 9.0), 3, 1.0, rng)  # a discarded generation's rows
    stale.truncate(len(saved))
    restored = make("pmcns", k=2, archive_probability=0.5)
    restored.restore(state, stale)
    assert np.array_equal(restored.archive.behaviours, saved.behaviours)
    fitness, behaviours = rng.random(6), rng.random((6, 2))
    a = score(scorer, fitness, behaviours, 3, np.random.default_rng(9))
    b = score(restored, fitness, behaviours, 3, np.random.default_rng(9))
    assert np.array_equal(a, b)
    assert restored.mc == scorer.mc


def test_strategies_without_state_keep_nothing() -> None:
    for mode in ("fitness", "random", "novelty"):
        strategy = make(mode)
        strategy.restore({}, None)
        assert (strategy.state(), strategy.archive) == ({}, None)
        assert strategy.record() == {"mc": None, "rho": None}
