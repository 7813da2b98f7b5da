"""The rho schedules of dynamic scalarization (swarmtai.search.schedule) by hand."""

from __future__ import annotations

import numpy as np
import pytest

from swarmtai.search.schedule import RhoSchedule
from tests.search.helpers import make, score


def test_constant_and_linear_by_hand() -> None:
    assert [RhoSchedule("constant", rho=0.75).value(g) for g in (0, 99)] == [0.75, 0.75]
    linear = RhoSchedule("linear", rho_start=1.0, rho_end=0.5, generations=5)
    assert [linear.value(g) for g in range(5)] == pytest.approx([1.0, 0.875, 0.75, 0.625, 0.5])
    assert linear.state() is None


def test_adaptive_by_hand() -> None:
    s = RhoSchedule("adaptive", rho=0.75, rho_start=1.0, rho_end=0.5, step=0.1, patience=2)
    seen = []
    for best in (0.1, 0.2, 0.2, 0.1, 0.3, 0.4, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5):
        s.observe(best)
        seen.append(round(s.value(0), 10))
    # first: nothing to compare with; a new best lowers by 0.1; 2 without one raise by 0.1;
    # 0.5 and 1.0 bound it
    assert seen == [
        0.75, 0.65, 0.65, 0.75, 0.65, 0.55, 0.5, 0.5, 0.6, 0.6, 0.7, 0.7, 0.8, 0.8, 0.9,
    ]  # fmt: skip
    for _ in range(10):
        s.observe(0.0)
    assert s.value(0) == pytest.approx(1.0)


def test_adaptive_state_restores_exactly() -> None:
    s = RhoSchedule("adaptive", rho=0.75, step=0.1, patience=3, rho_start=1.0, rho_end=0.5)
    for best in (0.1, 0.3, 0.3):
        s.observe(best)
    again = RhoSchedule("adaptive", rho=0.75, step=0.1, patience=3, rho_start=1.0, rho_end=0.5)
    again.restore(s.state())
    for best in (0.3, 0.3, 0.2):
        s.observe(best)
        again.observe(best)
        assert again.value(0) == s.value(0)
    assert again.state() == s.state()


def test_the_scorer_uses_rho_before_it_sees_the_generation() -> None:
    scorer = make(
        "scalarization",
        k=1,
        archive_probability=0.0,
        rho_schedule="adaptive",
        rho=0.75,
        rho_start=1.0,
        rho_end=0.5,
        rho_step=0.25,
    )
    behaviours = np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]])
    rng = np.random.default_rng(0)
    # generation 0: rho 0.75; fitness min-max (0, 0.5, 1), novelty (1, 1, 2) -> (0, 0, 1)
    first = score(scorer, np.array([0.0, 0.5, 1.0]), behaviours, 0, rng)
    assert first.tolist() == pytest.approx([0.0, 0.125, 1.0])
    # generation 1 improves on 1.0: its own rho is still 0.75, the next one's 0.5
    second = score(scorer, np.array([0.0, 0.5, 2.0]), behaviours, 1, rng)
    assert second.tolist() == pytest.approx([0.0, 0.0625, 1.0])
    assert scorer.rho_of(2) == pytest.approx(0.5)
    assert scorer.state() == {"rho": 0.5, "best": 2.0, "stalled": 0}
    assert scorer.record() == {"mc": None, "rho": 0.75}
