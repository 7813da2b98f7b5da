"""The tests of the paper's claims (``paper.toml``'s ``[[claim]]`` kinds): each gives one
:class:`~swarmtai.analysis.checks.Check` with the test, its p-value and, for two-sample and
share claims, the effect size with its interval, the smallest p the design can reach and its
power (:mod:`swarmtai.analysis.evidence`). :func:`check_claim` picks the test of a claim's
kind.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from swarmtai.analysis.checks import (
    CONTRADICTED,
    HOLDS,
    INCONCLUSIVE,
    PAPER_RUNS,
    UNTESTABLE,
    Check,
    given,
    runs_of,
    unmet_requirements,
    untestable,
)
from swarmtai.analysis.collection import RunSet
from swarmtai.analysis.complexity import least_complex_per_run
from swarmtai.analysis.evidence import (
    ADEQUATE_POWER,
    LARGE_A12,
    EffectModel,
    a12,
    a12_interval,
    critical_u,
    mann_whitney_power,
    smallest_p,
)
from swarmtai.analysis.fitness import highest_fitness, mann_whitney, per_generation_tests
from swarmtai.analysis.paper import PaperClaim
from swarmtai.analysis.share_claims import more_often, share_of_runs
from swarmtai.errors import SwarmtaiError
from swarmtai.runs.read import Run


def _summary(method: str, values: np.ndarray) -> str:
    return f"{method} median {np.median(values):.3f} ({len(values)} runs)"


MIN_RUNS = 3
"""Runs per method a two-sample claim needs to be tested at all: below 3 a bootstrap interval
of A12 is too coarse to say anything (2 runs against 1 reach p = 0.67 at best)."""


def check_claim(
    claim: PaperClaim, runs: RunSet | None, rng: np.random.Generator | None = None
) -> Check:
    """Test one claim on the runs of its task (see paper.toml's header for the kinds); ``rng``
    drives the bootstrap intervals and power simulations (seeded 0 when not given)."""
    rng = np.random.default_rng(0) if rng is None else rng
    groups = [runs_of(runs, m) for m in claim.methods]
    paper = _paper_side(claim)
    missing = [m for m, g in zip(claim.methods, groups, strict=True) if not g]
    if missing:
        return untestable(claim, paper, f"no {', '.join(missing)} runs of {claim.task}")
    needed = 1 if claim.kind in ("below", "share_of_runs") else MIN_RUNS
    few = [m for m, g in zip(claim.methods, groups, strict=True) if len(g) < needed]
    if few:
        return untestable(claim, paper, f"fewer than {needed} runs of {', '.join(few)}")
    why = unmet_requirements([r for g in groups for r in g], claim.requires)
    if why:
        return untestable(claim, paper, why)
    return _TESTS[claim.kind](claim, groups, paper, rng)


def _paper_side(claim: PaperClaim) -> str:
    """The paper's side of a claim, in words."""
    a = claim.methods[0]
    b = claim.methods[1] if len(claim.methods) > 1 else ""
    alpha = f"p < {claim.alpha:g}" if claim.alpha is not None else ""
    if claim.kind == "greater":
        return f"{a} > {b}, {alpha}"
    if claim.kind == "no_difference":
        return f"{a} ~ {b} (no significant difference)"
    if claim.kind == "greater_during":
        return f"{a} > {b} at generations {claim.first}-{claim.last}, {alpha}"
    if claim.kind == "below":
        return f"every {a} run < {given(claim.threshold):g}"
    if claim.kind == "share_of_runs":
        side = "below" if claim.below else "at or above"
        return f"{given(claim.paper_share):.0%} of {a} runs {side} {given(claim.threshold):g}"
    if claim.kind == "more_often":
        a, b = claim.methods
        return f"{a} reaches {claim.threshold:g} in more runs than {b}"
    if claim.kind == "simpler":
        levels = ", ".join(f"{x:g}" for x in claim.levels)
        return f"{a} less complex than {b} at levels {levels}" + (f", {alpha}" if alpha else "")
    return f"{a} concentrated where {b} is not, {alpha}"


def paper_effect(claim: PaperClaim) -> EffectModel:
    """The paper's effect for a two-sample claim: its ``paper_model`` (the spreads its figures
    show), else the smallest A12 its own design, 30 runs against 30, calls significant at its
    alpha: the paper's effect was at least that large."""
    if claim.paper_model:
        first, second = (tuple(tuple(c) for c in claim.paper_model[m]) for m in claim.methods)
        return EffectModel(first=first, second=second)
    alpha = claim.alpha if claim.alpha is not None else 0.05
    return EffectModel(a12=critical_u(PAPER_RUNS, PAPER_RUNS, alpha) / PAPER_RUNS**2)


def _evidence(
    claim: PaperClaim,
    x: npt.NDArray[np.float64],
    y: npt.NDArray[np.float64],
    model: EffectModel,
    rng: np.random.Generator,
) -> dict[str, Any]:
    """What two samples can say: the Mann-Whitney test (U of the first), A12 and its interval,
    the smallest reachable p and the power to find ``model``'s effect at the claim's alpha."""
    test = mann_whitney(x, y)
    return {
        "test": f"Mann-Whitney U = {test.statistic:g} (U of {claim.methods[0]})",
        "p_value": test.p_value,
        "a12": a12(x, y),
        "interval": a12_interval(x, y, rng),
        "smallest_p": smallest_p(len(x), len(y)),
        "power": mann_whitney_power(model, len(x), len(y), given(claim.alpha), rng),
    }


def _two_sample(
    claim: PaperClaim,
    x: npt.NDArray[np.float64],
    y: npt.NDArray[np.float64],
    rng: np.random.Generator,
) -> dict[str, Any]:
    """The evidence of a claim that the first sample lies above the second, with the verdict
    and its reason."""
    alpha = given(claim.alpha)
    ev = _evidence(claim, x, y, paper_effect(claim), rng)
    p, effect, interval = ev["p_value"], ev["a12"], ev["interval"]
    if p < alpha and effect > 0.5:
        verdict, why = HOLDS, ""
    elif (p < alpha and effect < 0.5) or (interval[1] < 0.5 and ev["smallest_p"] < alpha):
        # an interval wholly below 0.5 contradicts only where the design could have shown
        # the paper's effect at its level; from fewer runs it is inconclusive
        verdict, why = CONTRADICTED, "the effect goes the other way"
    else:
        verdict = INCONCLUSIVE
        why = _inconclusive(ev["smallest_p"], ev["power"], interval, alpha)
    return {"verdict": verdict, "why": why, **ev}


def _no_difference(
    claim: PaperClaim,
    x: npt.NDArray[np.float64],
    y: npt.NDArray[np.float64],
    rng: np.random.Generator,
) -> dict[str, Any]:
    """The evidence of a claim that two samples do not differ: it holds only where the study
    could have found a large effect (A12 LARGE_A12) and did not."""
    alpha = given(claim.alpha)
    ev = _evidence(claim, x, y, EffectModel(a12=LARGE_A12), rng)
    interval, power = ev["interval"], ev["power"]
    small = interval[0] > 1.0 - LARGE_A12 and interval[1] < LARGE_A12
    if ev["p_value"] < alpha:
        verdict, why = CONTRADICTED, "a significant difference where the paper saw none"
    elif power >= ADEQUATE_POWER or small:
        verdict, why = HOLDS, ""
    else:
        verdict = INCONCLUSIVE
        why = (
            f"underpowered: {power:.0%} power to find even a large effect (A12 {LARGE_A12:g}), "
            f"and the A12 interval [{interval[0]:.2f}, {interval[1]:.2f}] admits one"
        )
    return {"verdict": verdict, "why": why, **ev}


def _inconclusive(least: float, power: float, interval: tuple[float, float], alpha: float) -> str:
    if least >= alpha:
        return (
            f"underpowered: no outcome of this design reaches p < {alpha:g} (smallest {least:.3g})"
        )
    if power < ADEQUATE_POWER:
        return (
            f"underpowered: {power:.0%} power to reach p < {alpha:g} if the paper's effect is true"
        )
    return (
        f"the A12 interval [{interval[0]:.2f}, {interval[1]:.2f}] covers both no effect and the "
        "paper's effect"
    )


def per_run(claim: PaperClaim, runs: Sequence[Run]) -> npt.NDArray[np.float64]:
    """Each run's value of the claim's ``quantity``: its highest post-evaluated fitness, or its
    QD-score or coverage over the task's quality-diversity grid (swarmtai.analysis.quality)."""
    if claim.quantity == "highest":
        return highest_fitness(runs)
    from swarmtai.analysis.quality import method_measures
    from swarmtai.tasks import TASKS

    explored = TASKS[claim.task].exploration if claim.task in TASKS else None
    if explored is None:
        raise SwarmtaiError(f"{claim.id}: the {claim.task} task has no quality-diversity grid")
    measures, _ = method_measures(runs, explored[0])
    return np.array([getattr(m, claim.quantity) for m in measures])


def _greater(
    claim: PaperClaim, groups: list[list[Run]], paper: str, rng: np.random.Generator
) -> Check:
    (a, b), (ra, rb) = claim.methods[:2], groups[:2]
    ha, hb = per_run(claim, ra), per_run(claim, rb)
    judge = _two_sample if claim.kind == "greater" else _no_difference
    ours = f"{_summary(a, ha)} vs {_summary(b, hb)}"
    if claim.quantity != "highest":
        ours = f"{claim.quantity.replace('_', '-')}: {ours}"
    return Check(claim.id, claim.source, claim.text, paper, ours, **judge(claim, ha, hb, rng))


def _greater_during(
    claim: PaperClaim, groups: list[list[Run]], paper: str, rng: np.random.Generator
) -> Check:
    first, last, alpha = given(claim.first), given(claim.last), given(claim.alpha)
    p_values, sign = per_generation_tests(groups[0], groups[1])
    if len(p_values) <= last:
        return untestable(claim, paper, f"runs end at generation {len(p_values) - 1}")
    window = slice(first, last + 1)
    significant = (p_values[window] < alpha) & (sign[window] > 0)
    reversed_ = (p_values[window] < alpha) & (sign[window] < 0)
    worst = float(p_values[window].max())
    n1, n2 = len(groups[0]), len(groups[1])
    least = smallest_p(n1, n2)
    power = mann_whitney_power(paper_effect(claim), n1, n2, alpha, rng)
    if significant.all():
        verdict, why = HOLDS, ""
    elif reversed_.any():
        verdict, why = CONTRADICTED, "significantly below at some generations"
    else:
        verdict = INCONCLUSIVE
        why = _inconclusive(least, power, (0.0, 1.0), alpha)
        if least < alpha and power >= ADEQUATE_POWER:
            why = f"not significant at {int((~significant).sum())} generations of the window"
    return Check(
        claim.id,
        claim.source,
        claim.text,
        paper,
        f"{claim.methods[0]} significantly above at {int(significant.sum())} of "
        f"{significant.size} generations",
        verdict,
        "Mann-Whitney U per generation (largest p shown)",
        worst,
        why=why,
        smallest_p=least,
        power=power,
    )


def _below(
    claim: PaperClaim, groups: list[list[Run]], paper: str, rng: np.random.Generator
) -> Check:
    threshold = given(claim.threshold)
    highest = highest_fitness(groups[0])
    return Check(
        claim.id,
        claim.source,
        claim.text,
        paper,
        f"highest of {len(highest)} {claim.methods[0]} runs: {highest.max():.3f}",
        HOLDS if (highest < threshold).all() else CONTRADICTED,
        "every run",
    )


def _simpler(
    claim: PaperClaim, groups: list[list[Run]], paper: str, rng: np.random.Generator
) -> Check:
    (a, b), (ra, rb) = claim.methods[:2], groups[:2]
    found_a = least_complex_per_run(ra, claim.levels, claim.reading)
    found_b = least_complex_per_run(rb, claim.levels, claim.reading)
    parts: list[str] = []
    outcomes: list[str | None] = []
    above: list[str] = []  # levels where A's mean is not below B's
    worst = 0.0
    for level in claim.levels:
        ca = [c for c, _ in found_a[float(level)]]
        cb = [c for c, _ in found_b[float(level)]]
        if not ca or not cb:
            parts.append(f"{level:g}: not reached")
            outcomes.append(None)
            continue
        below = float(np.mean(ca)) < float(np.mean(cb))
        if not below:
            above.append(f"{level:g}")
        text = f"{level:g}: {np.mean(ca):.1f} vs {np.mean(cb):.1f}"
        outcome = HOLDS if below else CONTRADICTED
        if claim.alpha is not None:
            p = mann_whitney(ca, cb).p_value if len(ca) > 1 and len(cb) > 1 else 1.0
            worst = max(worst, p)
            text += f" (p {p:.3g})"
            if p >= claim.alpha:
                outcome = INCONCLUSIVE
        parts.append(text)
        outcomes.append(outcome)
    if CONTRADICTED in outcomes:
        verdict, why = CONTRADICTED, "more complex at some level"
    elif all(x == HOLDS for x in outcomes):
        verdict, why = HOLDS, ""
    elif all(x is None for x in outcomes) or INCONCLUSIVE not in outcomes:
        verdict, why = UNTESTABLE, "not every level was reached"
    else:
        reasons = []
        if above:
            reasons.append(f"{a} more complex, not significantly, at {', '.join(above)}")
        if len(above) < sum(x == INCONCLUSIVE for x in outcomes):
            reasons.append("less complex, but not significantly, at some level")
        unreached = [f"{x:g}" for x, o in zip(claim.levels, outcomes, strict=True) if o is None]
        if unreached:
            reasons.append(f"{', '.join(unreached)} not reached")
        verdict, why = INCONCLUSIVE, "; ".join(reasons)
    return Check(
        claim.id,
        claim.source,
        claim.text,
        paper,
        f"mean least complexity {a} vs {b} at " + "; ".join(parts),
        verdict,
        "Mann-Whitney U per level (largest p shown)" if claim.alpha is not None else "means",
        worst if claim.alpha is not None and any(x is not None for x in outcomes) else None,
        why=why,
    )


def _concentrated(
    claim: PaperClaim, groups: list[list[Run]], paper: str, rng: np.random.Generator
) -> Check:
    from swarmtai.analysis.som import pooled_behaviours, train_map

    behaviour = given(claim.behaviour)
    (a, b), (ra, rb) = claim.methods[:2], groups[:2]
    samples = {a: pooled_behaviours(ra, behaviour), b: pooled_behaviours(rb, behaviour)}
    som = train_map(samples)
    top = np.argsort(som.shares(samples[a]))[::-1][:2]

    def share(run: Run) -> float:
        return float(som.shares(pooled_behaviours([run], behaviour))[top].sum())

    sa, sb = np.array([share(r) for r in ra]), np.array([share(r) for r in rb])
    evidence = _two_sample(claim, sa, sb, rng)
    evidence["test"] += " on per-run shares"
    return Check(
        claim.id,
        claim.source,
        claim.text,
        paper,
        f"share in {a}'s two main regions: {sa.mean():.1f} % vs {sb.mean():.1f} %",
        **evidence,
    )


_TESTS = {
    "greater": _greater,
    "no_difference": _greater,
    "greater_during": _greater_during,
    "below": _below,
    "share_of_runs": share_of_runs,
    "simpler": _simpler,
    "concentrated": _concentrated,
    "more_often": more_often,
}
