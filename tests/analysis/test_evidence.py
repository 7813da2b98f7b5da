"""Effect sizes, intervals, the smallest reachable p and power (swarmtai.analysis.evidence), by
hand, and the four verdicts on constructed runs."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import mannwhitneyu

from swarmtai.analysis import load_runs
from swarmtai.analysis.checks import CONTRADICTED, HOLDS, INCONCLUSIVE
from swarmtai.analysis.claim_tests import check_claim
from swarmtai.analysis.evidence import (
    EffectModel,
    a12,
    a12_interval,
    binomial_power,
    critical_u,
    mann_whitney_power,
    share_interval,
    smallest_p,
)
from swarmtai.analysis.paper import load_paper
from tests.analysis.synthetic import make_run


def test_a12_by_hand() -> None:
    assert a12([5, 6, 7], [1, 2]) == 1.0  # complete separation
    assert a12([1, 2], [5, 6, 7]) == 0.0
    assert a12([3, 3, 3], [3, 3]) == 0.5  # identical samples
    # pairs of [3, 4] over [1, 2, 3]: 3 beats 1 and 2 and ties 3 (2.5), 4 beats all (3): 5.5 / 6
    assert a12([3, 4], [1, 2, 3]) == pytest.approx(5.5 / 6)


def test_a12_interval_brackets_the_estimate_and_is_seeded() -> None:
    x, y = [0.8, 0.9, 0.3, 0.85, 0.95, 0.2], [0.1, 0.5, 0.3, 0.4, 0.9, 0.2]
    lo, hi = a12_interval(x, y, np.random.default_rng(1))
    assert lo <= a12(x, y) <= hi
    assert (lo, hi) == a12_interval(x, y, np.random.default_rng(1))
    assert a12_interval([2, 3], [0, 1], np.random.default_rng(0)) == (1.0, 1.0)


def test_smallest_p_by_hand() -> None:
    assert smallest_p(5, 5) == pytest.approx(2 / 252)
    assert smallest_p(6, 6) == pytest.approx(2 / 924)
    assert smallest_p(3, 3) == pytest.approx(0.1)
    assert smallest_p(1, 1) == 1.0
    exact = mannwhitneyu([5, 6, 7, 8, 9], [0, 1, 2, 3, 4], method="exact").pvalue
    assert smallest_p(5, 5) == pytest.approx(exact)


def test_critical_u_matches_the_exact_test() -> None:
    """Every ordering of 4 runs among 9: U at or above the critical value is exactly the set of
    outcomes scipy's exact two-sided test puts below alpha, with the first sample above."""
    for alpha in (0.05, 0.1):
        u_crit = critical_u(4, 5, alpha)
        for first in itertools.combinations(range(9), 4):
            x = list(first)
            y = [v for v in range(9) if v not in first]
            u = a12(x, y) * 20
            p = mannwhitneyu(x, y, method="exact").pvalue
            assert (u >= u_crit) == (p < alpha and u > 10), (first, u, p)
    assert math.isinf(critical_u(3, 3, 0.05))  # 2 / 20 = 0.1: no outcome reaches 0.05
    assert critical_u(5, 5, 0.05) == 23  # the textbook table's lower value 2, mirrored


def test_power_by_simulation_against_hand_cases() -> None:
    rng = np.random.default_rng(3)
    separated = EffectModel(first=((1.0, 1.0, 0.0),), second=((1.0, 0.0, 0.0),))
    assert mann_whitney_power(separated, 5, 5, 0.05, rng) == 1.0  # always U = 25 >= 23
    assert mann_whitney_power(separated, 3, 3, 0.05, rng) == 0.0  # p >= 0.1 whatever happens
    # no effect: rejecting in the paper's direction is the one-sided size of the exact test,
    # P(U >= 77) for 10 against 10, about 0.0216
    none = mann_whitney_power(EffectModel(a12=0.5), 10, 10, 0.05, rng)
    assert 0.012 < none < 0.032
    # the paper's sharing contrast (its paper_model): about 15 % at 6 runs, 31 % at 10, 88 % at 30
    claim = next(c for c in load_paper().claims if c.id == "sharing-ns-simple-above-fit")
    from swarmtai.analysis.claim_tests import paper_effect

    model = paper_effect(claim)
    powers = [mann_whitney_power(model, n, n, 0.01, rng) for n in (6, 10, 30)]
    assert powers[0] == pytest.approx(0.14, abs=0.04)
    assert powers[1] == pytest.approx(0.31, abs=0.04)
    assert powers[2] == pytest.approx(0.88, abs=0.04)


def test_share_interval_and_binomial_power_by_hand() -> None:
    lo, hi = share_interval(0, 5)
    assert lo == 0.0
    assert hi == pytest.approx(1 - 0.025 ** (1 / 5))  # Clopper-Pearson: 0.5218
    # H0: share 0.5 with 4 runs: no outcome has p < 0.05 (the smallest is 0.125)
    assert binomial_power(0.5, 1.0, 4, 0.05) == 0.0
    # with 6 runs only 0 or 6 successes reach p = 0.03125 < 0.05; true share 1: power 1
    assert binomial_power(0.5, 1.0, 6, 0.05) == pytest.approx(1.0)
    assert binomial_power(0.5, 0.9, 6, 0.05) == pytest.approx(0.9**6 + 0.1**6)


def _runs(root: Path, preset: str, highest: list[float]) -> None:
    for i, h in enumerate(highest):
        make_run(
            root / f"{preset}-s{i}",
            preset=preset,
            best_so_far=[h / 2, h],
            fitness=[[0.1, 0.2], [0.2, 0.1]],
            complexity=[[107, 110], [112, 108]],
        )


def _verdict(tmp_path: Path, ns: list[float], fit: list[float]):
    _runs(tmp_path, "sharing-ns", ns)
    _runs(tmp_path, "sharing-fit", fit)
    claim = next(c for c in load_paper().claims if c.id == "sharing-ns-simple-above-fit")
    return check_claim(claim, load_runs(tmp_path, task="sharing"), np.random.default_rng(0))


def test_a_six_against_six_reversal_of_medians_is_inconclusive(tmp_path: Path) -> None:
    """The committed quick study's shape: NS bimodal (2 of 6 climbed), Fit in between. The
    medians reverse (0.20 against 0.30), but p is large and 6 against 6 has about 15 % power:
    once 'fails', now inconclusive (underpowered)."""
    check = _verdict(tmp_path, [0.2, 0.2, 0.2, 0.2, 0.9, 0.9], [0.3] * 6)
    assert check.verdict == INCONCLUSIVE
    assert check.why.startswith("underpowered")
    assert check.a12 == pytest.approx(1 / 3)
    assert check.interval[0] < 0.5 < check.interval[1]


def test_a_clear_reversal_is_contradicted(tmp_path: Path) -> None:
    check = _verdict(
        tmp_path, [0.1, 0.11, 0.12, 0.13, 0.14, 0.15], [0.9, 0.91, 0.92, 0.93, 0.94, 0.95]
    )
    assert check.verdict == CONTRADICTED
    assert check.a12 == 0.0
    assert check.p_value == pytest.approx(2 / 924)


def test_a_clear_win_holds(tmp_path: Path) -> None:
    check = _verdict(
        tmp_path, [0.9, 0.91, 0.92, 0.93, 0.94, 0.95], [0.1, 0.11, 0.12, 0.13, 0.14, 0.15]
    )
    assert check.verdict == HOLDS
    assert check.a12 == 1.0
    assert check.why == ""


def test_no_difference_needs_a_study_that_could_see_one(tmp_path: Path) -> None:
    """PMCNS-simple like NS-simple: 4 runs each, alike, cannot rule out a large effect
    (inconclusive); 30 runs each, alike, can (holds)."""
    claim = next(c for c in load_paper().claims if c.id == "pmcns-simple-like-ns-simple")
    rng = np.random.default_rng(5)
    for n, expected in ((4, INCONCLUSIVE), (30, HOLDS)):
        root = tmp_path / str(n)
        values = rng.uniform(0.6, 0.9, (2, n))
        _runs(root, "sharing-ns", list(values[0]))
        _runs(root, "sharing-pmcns", list(values[1]))
        check = check_claim(claim, load_runs(root, task="sharing"), np.random.default_rng(0))
        assert check.verdict == expected, check.why
