"""Our runs against the paper's published numbers and claims (``paper.toml``).

Every entry of :mod:`swarmtai.analysis.paper` becomes one or more :class:`Check` rows: the
paper's value, ours, the test used and its p-value, and for two-sample and share claims the
effect size with its interval, the smallest p the design can reach and its power
(:mod:`swarmtai.analysis.evidence`). The verdict is one of

- ``holds``: the data agree with the paper (a significant effect in its direction; a number
  within tolerance; "no difference" or a share only where the study could have told);
- ``contradicted``: the data go against it (a significant effect in the wrong direction, an
  interval that excludes the paper's direction, a share the binomial test rejects, a number out
  of tolerance);
- ``inconclusive``: neither, because the study is underpowered or its interval covers both no
  effect and the paper's effect (``why`` says which);
- ``not testable``: a method is missing, too few runs, a level no run reached, or a study whose
  sizes differ from what the number depends on.

``comparison_markdown`` renders them.

Fitness conventions, as the paper's: "highest fitness" is each run's highest post-evaluated
fitness (its final best so far, §3.3's Fig. 2 and box plots); the complexity tables use the
fitness in evolution (the harmonic mean of the run's trials, Tables 2-3).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np
import numpy.typing as npt

from swarmtai.analysis.collection import RunSet
from swarmtai.analysis.complexity import complexity_table, least_complex_per_run
from swarmtai.analysis.evidence import (
    ADEQUATE_POWER,
    LARGE_A12,
    LARGE_SHARE_SHIFT,
    EffectModel,
    a12,
    a12_interval,
    critical_u,
    mann_whitney_power,
    share_interval,
    share_power,
    smallest_p,
)
from swarmtai.analysis.fitness import highest_fitness, mann_whitney, per_generation_tests
from swarmtai.analysis.paper import Paper, PaperClaim, PaperTable, PaperValue
from swarmtai.errors import SwarmtaiError
from swarmtai.runs.read import Run

HOLDS, CONTRADICTED, INCONCLUSIVE, UNTESTABLE = (
    "holds",
    "contradicted",
    "inconclusive",
    "not testable",
)
VERDICTS = (HOLDS, CONTRADICTED, INCONCLUSIVE, UNTESTABLE)
PAPER_RUNS = 30
"""Runs per configuration in the paper (§3.2, §4.2)."""
SURVIVOR = 0
"""Index of the survivor share |a_T|/N in b_simple (Eq. 7)."""


@dataclass(frozen=True)
class Check:
    """One checked number or claim."""

    id: str
    source: str
    text: str
    paper: str
    ours: str
    verdict: str
    test: str = ""
    p_value: float | None = None
    cell: tuple[str, str, str] | None = None
    """(table id, row key, column name) for a table cell."""
    value: float | None = None
    """Our number, when one was measured (also when it is not comparable)."""
    why: str = ""
    """Why the check is not testable or inconclusive."""
    a12: float | None = None
    """Vargha-Delaney A12 of the first method over the second (two-sample claims)."""
    interval: tuple[float, float] | None = None
    """The 95 % interval of A12 (bootstrap) or of the share (exact)."""
    smallest_p: float | None = None
    """The smallest p-value the design can reach."""
    power: float | None = None
    """The chance a study of this size reaches the paper's significance if its effect is true."""


def config_value(run: Run, key: str) -> Any:
    section, name = key.split(".", 1)
    return run.config.get(section, {}).get(name)


def unmet_requirements(runs: Sequence[Run], requires: Mapping[str, Any]) -> str:
    """Why ``runs`` cannot test an entry that needs ``requires`` ('' when they can)."""
    problems = []
    for key, wanted in requires.items():
        seen = sorted({str(config_value(r, key)) for r in runs})
        if seen != [str(wanted)]:
            problems.append(f"{key} = {'/'.join(seen)}, the paper's is {wanted}")
    return "; ".join(problems)


def _runs_of(runs: RunSet | None, method: str) -> list[Run]:
    if runs is None:
        return []
    if method == "any":
        return [r for members in runs.groups.values() for r in members]
    return list(runs.groups.get(method, []))


T = TypeVar("T")


def _given(value: T | None) -> T:
    """A field :func:`~swarmtai.analysis.paper.load_paper` has checked is present."""
    if value is None:
        raise SwarmtaiError("paper.toml: a claim lacks a field its kind needs")
    return value


def _untestable(entry: Any, paper: str, why: str, value: float | None = None) -> Check:
    ours = why if value is None else f"{value:.4g} ({why})"
    return Check(entry.id, entry.source, entry.text, paper, ours, UNTESTABLE, value=value, why=why)


def _absent(method: str, task: str) -> str:
    return f"no runs of {task}" if method == "any" else f"no {method} runs of {task}"


# ---- numbers -------------------------------------------------------------------------------


def measure(
    runs: Sequence[Run],
    name: str,
    level: float | None = None,
    who: str = "",
    reading: str = "best",
) -> tuple[float, str]:
    """Our value of one of paper.MEASURES over ``runs`` (the runs of method ``who``), and how it
    was obtained; NaN with a reason when it cannot be measured. ``reading`` is the complexity
    tables' (:mod:`swarmtai.analysis.complexity`)."""
    if name == "initial_best_fitness":
        best = [float(r.population(0)["fitness"].max()) for r in runs]
        return float(np.mean(best)), (
            f"mean over {len(runs)} runs of generation 0's highest fitness in evolution"
        )
    if name == "initial_post_fitness":
        post = [float(r.records[0]["post_fitness"]) for r in runs]
        return float(np.mean(post)), (
            f"mean over {len(runs)} runs of generation 0's best, post-evaluated"
        )
    if name == "initial_survivor_share":
        first = [r.population(0)["behaviour_simple"][:, SURVIVOR] for r in runs]
        survived = np.concatenate(first) > 0
        return float(survived.mean()), f"{int(survived.sum())} of {survived.size} genomes"
    if name in ("least_complexity", "least_complexity_generation"):
        row = complexity_table(runs, [_given(level)], reading)[0]
        if not row.runs_reaching:
            return float(
                "nan"
            ), f"no {who + ' ' if who not in ('', 'any') else ''}run reached {level:g}"
        value = row.mean_complexity if name == "least_complexity" else row.mean_generation
        return value, f"{row.runs_reaching} of {len(runs)} runs reached {level:g}"
    return float("nan"), "our Kohonen map's regions are not the paper's"


def check_value(
    value: PaperValue, runs: RunSet | None, level: float | None = None, reading: str = "best"
) -> Check:
    """A number: ours measured on the runs of ``value.method``, agreeing when within the
    tolerance; not testable without those runs, with other sizes than ``value.requires``,
    or when no run reached ``level``."""
    members = _runs_of(runs, value.method)
    paper = f"{value.paper:g}"
    if value.measure == "paper_som_region":
        return _untestable(value, paper, "shown as published")
    if not members:
        return _untestable(value, paper, _absent(value.method, value.task))
    ours, how = measure(members, value.measure, level, value.method, reading)
    if np.isnan(ours):
        return _untestable(value, paper, how)
    why = unmet_requirements(members, value.requires)
    if why:  # measured, but on other sizes than the number depends on
        return _untestable(value, paper, f"{how}; not comparable: {why}", value=ours)
    agrees = abs(ours - value.paper) <= value.tolerance
    return Check(
        value.id,
        value.source,
        value.text,
        paper,
        f"{ours:.4g} ({how})",
        HOLDS if agrees else CONTRADICTED,
        f"|ours - paper| <= {value.tolerance:g}",
        value=ours,
    )


def check_table(table: PaperTable, runs: RunSet | None) -> list[Check]:
    """One check per cell of the table (each row's key is its fitness level or region)."""
    checks = []
    for row in table.rows:
        key, cells = row[0], row[1:]
        for column, paper_value in zip(table.columns, cells, strict=True):
            entry = PaperValue(
                id=f"{table.id} {key} {column.name}",
                task=table.task,
                source=table.source,
                text=f"{column.name} at {table.key} {key}",
                paper=float(paper_value),
                measure=column.measure,
                method=column.method,
                tolerance=column.tolerance if column.tolerance is not None else 0.0,
                requires=table.requires,
            )
            level = float(key) if isinstance(key, (int, float)) else None
            check = check_value(entry, runs, level, table.reading)
            checks.append(dataclasses.replace(check, cell=(table.id, str(key), column.name)))
    return checks


# ---- claims --------------------------------------------------------------------------------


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
    groups = [_runs_of(runs, m) for m in claim.methods]
    paper = _paper_side(claim)
    missing = [m for m, g in zip(claim.methods, groups, strict=True) if not g]
    if missing:
        return _untestable(claim, paper, f"no {', '.join(missing)} runs of {claim.task}")
    needed = 1 if claim.kind in ("below", "share_of_runs") else MIN_RUNS
    few = [m for m, g in zip(claim.methods, groups, strict=True) if len(g) < needed]
    if few:
        return _untestable(claim, paper, f"fewer than {needed} runs of {', '.join(few)}")
    why = unmet_requirements([r for g in groups for r in g], claim.requires)
    if why:
        return _untestable(claim, paper, why)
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
        return f"every {a} run < {_given(claim.threshold):g}"
    if claim.kind == "share_of_runs":
        side = "below" if claim.below else "at or above"
        return f"{_given(claim.paper_share):.0%} of {a} runs {side} {_given(claim.threshold):g}"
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
        "power": mann_whitney_power(model, len(x), len(y), _given(claim.alpha), rng),
    }


def _two_sample(
    claim: PaperClaim,
    x: npt.NDArray[np.float64],
    y: npt.NDArray[np.float64],
    rng: np.random.Generator,
) -> dict[str, Any]:
    """The evidence of a claim that the first sample lies above the second, with the verdict
    and its reason."""
    alpha = _given(claim.alpha)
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
    alpha = _given(claim.alpha)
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


def fisher_power(share_a: float, share_b: float, n_a: int, n_b: int, alpha: float) -> float:
    """The chance that the one-sided Fisher exact test (A's share above B's) rejects at
    ``alpha`` when the true shares are ``share_a`` and ``share_b`` (summed exactly over the
    (n_a + 1)(n_b + 1) outcomes)."""
    from scipy.stats import binom, fisher_exact

    total = 0.0
    for ka in range(n_a + 1):
        for kb in range(n_b + 1):
            test = fisher_exact([[ka, n_a - ka], [kb, n_b - kb]], alternative="greater")
            if test.pvalue < alpha:
                total += binom.pmf(ka, n_a, share_a) * binom.pmf(kb, n_b, share_b)
    return float(total)


def _more_often(
    claim: PaperClaim, groups: list[list[Run]], paper: str, rng: np.random.Generator
) -> Check:
    """A claim that the first method reaches ``threshold`` in a larger share of its runs than
    the second (its highest post-evaluated fitness): one-sided Fisher exact tests each way; the
    power is to find a share LARGE_SHARE_SHIFT above the second method's."""
    from scipy.stats import fisher_exact

    threshold, alpha = _given(claim.threshold), _given(claim.alpha)
    (a, b), (ra, rb) = claim.methods[:2], groups[:2]
    ka = int((highest_fitness(ra) >= threshold).sum())
    kb = int((highest_fitness(rb) >= threshold).sum())
    na, nb = len(ra), len(rb)
    table = [[ka, na - ka], [kb, nb - kb]]
    p_more = float(fisher_exact(table, alternative="greater").pvalue)
    p_less = float(fisher_exact(table, alternative="less").pvalue)
    least = float(fisher_exact([[na, 0], [0, nb]], alternative="greater").pvalue)
    base = kb / nb
    power = fisher_power(min(1.0, base + LARGE_SHARE_SHIFT), base, na, nb, alpha)
    if p_more < alpha:
        verdict, why = HOLDS, ""
    elif p_less < alpha:
        verdict, why = CONTRADICTED, f"{b} reaches it in more runs"
    else:
        verdict = INCONCLUSIVE
        why = (
            f"underpowered: no outcome of this design reaches p < {alpha:g} (smallest {least:.3g})"
            if least >= alpha
            else f"underpowered: {power:.0%} power to find a share {LARGE_SHARE_SHIFT:.0%} "
            f"above {b}'s {base:.0%}"
            if power < ADEQUATE_POWER
            else "the shares do not differ at this level"
        )
    return Check(
        claim.id,
        claim.source,
        claim.text,
        paper,
        f"{a}: {ka} of {na} runs at >= {threshold:g}; {b}: {kb} of {nb}",
        verdict,
        "one-sided Fisher exact test",
        p_more,
        why=why,
        smallest_p=least,
        power=power,
    )


def _greater_during(
    claim: PaperClaim, groups: list[list[Run]], paper: str, rng: np.random.Generator
) -> Check:
    first, last, alpha = _given(claim.first), _given(claim.last), _given(claim.alpha)
    p_values, sign = per_generation_tests(groups[0], groups[1])
    if len(p_values) <= last:
        return _untestable(claim, paper, f"runs end at generation {len(p_values) - 1}")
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
    threshold = _given(claim.threshold)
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


def _share_of_runs(
    claim: PaperClaim, groups: list[list[Run]], paper: str, rng: np.random.Generator
) -> Check:
    from scipy.stats import binomtest

    threshold, share = _given(claim.threshold), _given(claim.paper_share)
    alpha = _given(claim.alpha)
    highest = highest_fitness(groups[0])
    hits = highest < threshold if claim.below else highest >= threshold
    k, n = int(hits.sum()), len(highest)
    p = float(binomtest(k, n, share).pvalue)
    interval = share_interval(k, n)
    power = share_power(share, n, alpha)
    if p < alpha:
        verdict, why = CONTRADICTED, f"the share's interval excludes the paper's {share:.0%}"
    elif power >= ADEQUATE_POWER:
        verdict, why = HOLDS, ""
    else:
        verdict = INCONCLUSIVE
        why = (
            f"underpowered: {power:.0%} power to tell {share:.0%} from a share "
            f"{LARGE_SHARE_SHIFT:.0%} away; the interval [{interval[0]:.2f}, {interval[1]:.2f}] "
            "admits both"
        )
    return Check(
        claim.id,
        claim.source,
        claim.text,
        paper,
        f"{k} of {n} runs ({k / n:.0%})",
        verdict,
        f"binomial test against {share:.0%}",
        p,
        why=why,
        interval=interval,
        smallest_p=min(float(binomtest(j, n, share).pvalue) for j in (0, n)),
        power=power,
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

    behaviour = _given(claim.behaviour)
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
    "share_of_runs": _share_of_runs,
    "simpler": _simpler,
    "concentrated": _concentrated,
    "more_often": _more_often,
}


def compare(
    paper: Paper, runs_by_task: Mapping[str, RunSet], seed: int = 0
) -> dict[str, list[Check]]:
    """Every entry of ``paper`` checked against the runs of its task: ``values``, ``tables``
    (one check per cell) and ``claims``; ``seed`` seeds the bootstrap and power simulations,
    so a comparison is the same every time."""
    rng = np.random.default_rng(seed)
    return {
        "values": [check_value(v, runs_by_task.get(v.task)) for v in paper.values],
        "tables": [c for t in paper.tables for c in check_table(t, runs_by_task.get(t.task))],
        "claims": [check_claim(c, runs_by_task.get(c.task), rng) for c in paper.claims],
    }


def table_notes(paper: Paper) -> dict[str, str]:
    """Each table's description and note, to head it in the comparison."""
    return {t.id: f"{t.text}. {t.note}".strip() for t in paper.tables}


def verdict_counts(checks: Sequence[Check]) -> dict[str, int]:
    return {v: sum(c.verdict == v for c in checks) for v in VERDICTS}


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def _p(value: float | None) -> str:
    return "" if value is None else f"{value:.3g}"


def _effect(c: Check) -> str:
    """A12 and its interval, or a share's interval."""
    if c.interval is None:
        return ""
    span = f"[{c.interval[0]:.2f}, {c.interval[1]:.2f}]"
    return span if c.a12 is None else f"{c.a12:.2f} {span}"


VERDICT_TEXT = (
    "How to read the verdicts. A number agrees (holds) when it is within the stated tolerance "
    "of the paper's, and is contradicted otherwise. A claim that one method reaches higher "
    "fitness is tested as the paper did, with a two-sided Mann-Whitney U test on each run's "
    "highest post-evaluated fitness (per generation on the best-so-far fitness, per fitness "
    "level on the least complexity), and reported with the Vargha-Delaney A12 (the chance that "
    "a run of the first method beats one of the second: 0.5 is no effect, 1 complete "
    "separation) and its 95 % bootstrap interval. It holds when the test is significant at the "
    "paper's level in the paper's direction, and is contradicted only when the data point the "
    "other way: significant in the wrong direction, or an A12 interval entirely below 0.5. "
    "Anything else is inconclusive, and the row says why: the design is underpowered (the "
    "'power' column is the chance that a study of this size would reach the paper's "
    "significance if the paper's own effect is true, simulated from the spreads its figures "
    "show; 'smallest p' is the best p-value the run counts allow), or the interval admits both "
    "no effect and the paper's. A 'no difference' claim holds only when the study could have "
    "found a large effect (A12 0.71) and did not. Shares of runs get the exact interval of the "
    "share and a binomial test: contradicted when the test rejects the paper's share, holds "
    "when it could have told the paper's share from one 25 points away. 'not testable' says "
    "why a row could not be checked at all."
)


MARK = {HOLDS: "agrees", CONTRADICTED: "differs", INCONCLUSIVE: "?", UNTESTABLE: "n/t"}


def _tables_markdown(cells: Sequence[Check], notes: Mapping[str, str]) -> list[str]:
    """Each paper table as a table: per row and column the paper's value, ours and the verdict;
    the reasons a cell is not testable listed once below it."""
    lines = ["", "## Tables 1-3"]
    for table_id in dict.fromkeys(c.cell[0] for c in cells if c.cell):
        mine = [c for c in cells if c.cell and c.cell[0] == table_id]
        columns = list(dict.fromkeys(c.cell[2] for c in mine if c.cell))
        rows = list(dict.fromkeys(c.cell[1] for c in mine if c.cell))
        by_cell = {(c.cell[1], c.cell[2]): c for c in mine if c.cell}
        lines += ["", f"### {mine[0].source}: {_cell(notes.get(table_id, ''))}", ""]
        lines.append("| | " + " | ".join(f"{name}: paper / ours" for name in columns) + " |")
        lines.append("|---" * (len(columns) + 1) + "|")
        reasons: dict[str, None] = {}
        for row in rows:
            parts = []
            for name in columns:
                c = by_cell[(row, name)]
                if c.verdict == UNTESTABLE:
                    reasons[c.why.rsplit("not comparable: ", 1)[-1]] = None
                number = "-" if c.value is None else f"{c.value:.4g}"
                parts.append(f"{c.paper} / {number} ({MARK[c.verdict]})")
            lines.append(f"| {row} | " + " | ".join(parts) + " |")
        if reasons:
            lines += ["", "Not testable (n/t): " + "; ".join(reasons) + "."]
    return lines


def comparison_markdown(
    checks: Mapping[str, Sequence[Check]],
    what_was_run: Sequence[str],
    notes: Mapping[str, str] | None = None,
    title: str = "Our study beside the paper",
) -> str:
    """``paper-comparison.md`` (``title`` heads it): what was run, a summary of the verdicts,
    then every claim and
    number with the paper's value, ours, the test, its p-value and the verdict, and the tables
    cell by cell. ``notes`` (table id -> text) heads each table."""
    everything = [c for group in checks.values() for c in group]
    counts = {name: verdict_counts(group) for name, group in checks.items()}
    lines = [f"# {title}", "", *what_was_run, "", "## Summary", ""]
    lines += ["| | " + " | ".join(VERDICTS) + " |", "|---" * (len(VERDICTS) + 1) + "|"]
    titles = {"values": "numbers", "tables": "table cells (Tables 1-3)", "claims": "claims"}
    for name, count in counts.items():
        if checks[name]:  # a group the claims file has
            lines.append(
                f"| {titles[name]} | " + " | ".join(str(count[v]) for v in VERDICTS) + " |"
            )
    total = verdict_counts(everything)
    lines.append("| **all** | " + " | ".join(str(total[v]) for v in VERDICTS) + " |")
    lines += ["", VERDICT_TEXT, "", "## Claims", ""]
    lines += [
        "| claim | source | the paper | ours | test | p | A12 [95 % CI] | smallest p | power "
        "| verdict |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c in checks.get("claims", []):
        verdict = c.verdict + (f": {c.why}" if c.why else "")
        lines.append(
            f"| {_cell(c.text)} | {c.source} | {_cell(c.paper)} | {_cell(c.ours)} | "
            f"{_cell(c.test)} | {_p(c.p_value)} | {_effect(c)} | {_p(c.smallest_p)} | "
            f"{'' if c.power is None else f'{c.power:.0%}'} | {_cell(verdict)} |"
        )
    if checks.get("values"):  # a claims file of claims only (the extensions') has none
        lines += ["", "## Numbers", "", "| entry | source | the paper | ours | verdict |"]
        lines.append("|---|---|---|---|---|")
        for c in checks["values"]:
            lines.append(
                f"| {_cell(c.text)} | {c.source} | {c.paper} | {_cell(c.ours)} | {c.verdict} |"
            )
    if checks.get("tables"):
        lines += _tables_markdown(checks["tables"], notes or {})
    return "\n".join(lines) + "\n"
