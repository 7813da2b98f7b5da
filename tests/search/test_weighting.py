"""Weighted behaviour components and the archive-spread scaling (swarmtai.search.weighting)."""

from __future__ import annotations

import numpy as np
import pytest

from swarmtai.behaviours import BEHAVIOURS
from swarmtai.search.novelty import measure_novelty
from swarmtai.search.weighting import component_weights, spread_scale
from tests.search.helpers import make, score


def test_spread_scale_by_hand() -> None:
    points = np.array([[0.0, 0.0, 4.0], [2.0, 1.0, 4.0], [1.0, 3.0, 4.0]])
    # ranges 2, 3 and 0: 1/2, 1/3, and 1 for the component that never varies
    np.testing.assert_allclose(spread_scale(points), [0.5, 1 / 3, 1.0])


def test_weights_times_scaling_by_hand() -> None:
    population = np.array([[0.0, 0.0], [2.0, 1.0]])
    archive = np.array([[1.0, 3.0]])
    assert component_weights(population, archive, (), "none") is None
    np.testing.assert_allclose(component_weights(population, archive, (2.0, 1.0), "none"), [2, 1])
    np.testing.assert_allclose(
        component_weights(population, archive, (2.0, 1.0), "archive-spread"), [1.0, 1 / 3]
    )
    with pytest.raises(ValueError, match="3 behaviour weights"):
        component_weights(population, archive, (1.0, 1.0, 1.0), "none")


def test_weighted_novelty_by_hand() -> None:
    population = np.array([[0.0, 0.0], [3.0, 0.0], [0.0, 1.0]])
    measure = BEHAVIOURS["extra"]
    plain = measure_novelty(measure, None, population, np.zeros((0, 2)), k=1)
    assert plain.tolist() == pytest.approx([1.0, 3.0, 1.0])
    # weights (1, 4): the second component counts four times: distances 3, 4, 5
    weighted = measure_novelty(
        measure, None, population, np.zeros((0, 2)), k=1, factors=np.array([1.0, 4.0])
    )
    assert weighted.tolist() == pytest.approx([3.0, 3.0, 4.0])


def test_scaled_scorer_rescales_an_easy_component() -> None:
    """b_extra-like: component 1 varies 100 times more than component 0; unscaled, the novelty
    ranks only by it, scaled, both count alike."""
    population = np.array([[0.0, 0.0], [0.01, 0.0], [0.0, 1.0], [0.01, 1.0]])
    fitness = np.zeros(4)
    rng = np.random.default_rng(0)
    plain = make("novelty", k=1, archive_probability=0.0)
    scaled = make("novelty", k=1, archive_probability=0.0, behaviour_scaling="archive-spread")
    assert score(plain, fitness, population, 0, rng).tolist() == pytest.approx([0.01] * 4)
    assert score(scaled, fitness, population, 0, rng).tolist() == pytest.approx([1.0] * 4)
