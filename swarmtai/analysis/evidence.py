"""How much a study's runs can say: effect sizes, confidence intervals, the smallest reachable
p-value and power, for the verdicts of :mod:`swarmtai.analysis.comparison`.

A test that is not significant says nothing by itself: with 6 runs per method even a large
effect is missed most of the time. Each two-sample claim is therefore reported with

- the Vargha-Delaney A12 = P(X > Y) + P(X = Y) / 2 (Vargha & Delaney 2000, the effect size of
  evolutionary computation: 0.5 no effect, 1 complete separation) and a bootstrap percentile
  interval;
- the smallest two-sided Mann-Whitney p-value the design can reach, 2 / C(n1 + n2, n1): below
  the paper's alpha or not at all;
- the power: the chance that a study of this size reaches p < alpha in the paper's direction if
  the paper's effect is true, by simulation from a model of the paper's results
  (:class:`EffectModel`).

Share claims get the exact (Clopper-Pearson) interval of the share and the power of the
binomial test at the design's n. docs/reproduction.md explains the verdicts built on these.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import numpy.typing as npt

POWER_SIMULATIONS = 4000
"""Simulated studies per power estimate (its standard error is at most 0.8 %)."""
BOOTSTRAP = 4000
"""Bootstrap resamples per A12 interval."""
ADEQUATE_POWER = 0.8
"""A design with less power than this to find the paper's effect is underpowered."""
LARGE_A12 = 0.71
"""Vargha and Delaney's threshold of a large effect; a "no difference" claim can only hold in
a study able to find one."""
LARGE_SHARE_SHIFT = 0.25
"""A share claim holds only in a study able to tell the paper's share from one this far off."""


def a12(x: npt.ArrayLike, y: npt.ArrayLike) -> float:
    """Vargha-Delaney A12 of ``x`` over ``y``: P(X > Y) + P(X = Y) / 2 over all pairs."""
    a, b = np.asarray(x, float)[:, None], np.asarray(y, float)[None, :]
    return float(((a > b) + 0.5 * (a == b)).mean())


def a12_interval(
    x: npt.ArrayLike, y: npt.ArrayLike, rng: np.random.Generator, level: float = 0.95
) -> tuple[float, float]:
    """Bootstrap percentile interval of A12: both samples resampled with replacement."""
    a, b = np.asarray(x, float), np.asarray(y, float)
    ia = rng.integers(0, a.size, (BOOTSTRAP, a.size))
    ib = rng.integers(0, b.size, (BOOTSTRAP, b.size))
    values = _a12_rows(a[ia], b[ib])
    tail = (1.0 - level) / 2.0
    return float(np.quantile(values, tail)), float(np.quantile(values, 1.0 - tail))


def _a12_rows(a: npt.NDArray[np.float64], b: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """A12 of every row of ``a`` (S, n1) over the same row of ``b`` (S, n2)."""
    x, y = a[:, :, None], b[:, None, :]
    result: npt.NDArray[np.float64] = ((x > y) + 0.5 * (x == y)).mean(axis=(1, 2))
    return result


def smallest_p(n1: int, n2: int) -> float:
    """The smallest two-sided p-value an exact Mann-Whitney test of n1 against n2 runs can give:
    complete separation, 2 / C(n1 + n2, n1) (2/252 for 5 against 5)."""
    return min(1.0, 2.0 / math.comb(n1 + n2, n1))


def critical_u(n1: int, n2: int, alpha: float) -> float:
    """The smallest U (of the first sample, ties counted 1/2) whose two-sided p-value is below
    ``alpha``: exactly from the null distribution below 50 runs per side, from its normal
    approximation above. ``inf`` when no U can reach ``alpha``."""
    top = n1 * n2
    if n1 < 50 and n2 < 50:
        counts = _distribution(n1, n2)
        total = float(sum(counts))
        upper = np.cumsum(np.array(counts[::-1], float))[::-1] / total  # P(U >= u)
        p = np.minimum(1.0, 2.0 * upper)
        below = np.flatnonzero(p < alpha)
        return float(below[0]) if below.size else math.inf
    from scipy.stats import norm

    mean = top / 2.0
    sd = math.sqrt(n1 * n2 * (n1 + n2 + 1) / 12.0)
    return float(mean + norm.ppf(1.0 - alpha / 2.0) * sd + 0.5)


@lru_cache(maxsize=256)
def _distribution(n1: int, n2: int) -> tuple[int, ...]:
    """Counts of U = 0 .. n1 n2 over all C(n1 + n2, n1) orderings without ties (U counts the
    pairs with the first sample's value above), by the recursion f(m, n, u) = f(m - 1, n,
    u - n) + f(m, n - 1, u): the largest value is either a first-sample value (above all n
    second-sample values) or not."""
    rows: dict[tuple[int, int], list[int]] = {}

    def f(m: int, n: int) -> list[int]:
        if (m, n) in rows:
            return rows[(m, n)]
        if m == 0 or n == 0:
            out = [1] + [0] * (m * n)
        else:
            out = [0] * (m * n + 1)
            for u, c in enumerate(f(m - 1, n)):
                out[u + n] += c
            for u, c in enumerate(f(m, n - 1)):
                out[u] += c
        rows[(m, n)] = out
        return out

    for m in range(n1 + 1):  # fill bottom-up, so the recursion stays shallow
        for n in range(n2 + 1):
            f(m, n)
    return tuple(f(n1, n2))


@dataclass(frozen=True)
class EffectModel:
    """What the paper's results look like for two methods: each a mixture of normal
    components (weight, mean, sd) of its runs' highest fitness, clipped to [0, 1]
    (``paper.toml``'s ``paper_model``); or, when the paper shows no spread, a shift of two
    unit normals giving a stated A12 (``a12``)."""

    first: tuple[tuple[float, float, float], ...] = ()
    second: tuple[tuple[float, float, float], ...] = ()
    a12: float | None = None

    def sample(self, rng: np.random.Generator, shape: tuple[int, int], first: bool) -> npt.NDArray:
        if self.a12 is not None:
            from scipy.stats import norm

            shift = math.sqrt(2.0) * float(norm.ppf(self.a12)) if first else 0.0
            return rng.standard_normal(shape) + shift
        parts = self.first if first else self.second
        weights = np.array([w for w, _, _ in parts], float)
        pick = rng.choice(len(parts), size=shape, p=weights / weights.sum())
        means = np.array([m for _, m, _ in parts])[pick]
        sds = np.array([s for _, _, s in parts])[pick]
        return np.clip(means + sds * rng.standard_normal(shape), 0.0, 1.0)


def mann_whitney_power(
    model: EffectModel, n1: int, n2: int, alpha: float, rng: np.random.Generator
) -> float:
    """The chance that n1 runs against n2, drawn from ``model``, give a two-sided Mann-Whitney
    p < ``alpha`` with the first method above (by simulation, POWER_SIMULATIONS studies)."""
    u_crit = critical_u(n1, n2, alpha)
    if math.isinf(u_crit):
        return 0.0
    x = model.sample(rng, (POWER_SIMULATIONS, n1), True)
    y = model.sample(rng, (POWER_SIMULATIONS, n2), False)
    u = _a12_rows(x, y) * (n1 * n2)
    return float((u >= u_crit).mean())


def share_interval(k: int, n: int, level: float = 0.95) -> tuple[float, float]:
    """The exact (Clopper-Pearson) interval of a share of k in n."""
    from scipy.stats import binomtest

    ci = binomtest(k, n, 0.5).proportion_ci(confidence_level=level, method="exact")
    return float(ci.low), float(ci.high)


def binomial_power(share: float, true_share: float, n: int, alpha: float) -> float:
    """The chance that a two-sided exact binomial test of H0: share, at ``alpha``, rejects when
    the true share is ``true_share`` (summed exactly over the n + 1 outcomes)."""
    from scipy.stats import binom, binomtest

    rejects = [k for k in range(n + 1) if binomtest(k, n, share).pvalue < alpha]
    return float(sum(binom.pmf(k, n, true_share) for k in rejects))


def share_power(share: float, n: int, alpha: float) -> float:
    """Power to tell the paper's share from one LARGE_SHARE_SHIFT away (the worse side)."""
    sides = [s for s in (share - LARGE_SHARE_SHIFT, share + LARGE_SHARE_SHIFT) if 0 <= s <= 1]
    return min(binomial_power(share, s, n, alpha) for s in sides)
