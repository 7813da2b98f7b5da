"""Our runs against the paper's published numbers and claims (``paper.toml``).

Every entry of :mod:`swarmtai.analysis.paper` becomes one or more :class:`Check` rows: the
paper's value, ours, the test used and its p-value, and a verdict -- ``holds``, ``fails`` or
``not testable`` (a method is missing, too few runs, a level no run reached, or a study whose
sizes differ from what the number depends on). ``paper_comparison_markdown`` renders them.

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

from swarmtai.analysis.collection import RunSet
from swarmtai.analysis.complexity import complexity_table, least_complex_per_run
from swarmtai.analysis.fitness import highest_fitness, mann_whitney, per_generation_tests
from swarmtai.analysis.paper import Paper, PaperClaim, PaperTable, PaperValue
from swarmtai.errors import SwarmtaiError
from swarmtai.runs import Run

HOLDS, FAILS, UNTESTABLE = "holds", "fails", "not testable"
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
    """Why the check is not testable."""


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


def measure(runs: Sequence[Run], name: str, level: float | None = None) -> tuple[float, str]:
    """Our value of one of paper.MEASURES over ``runs``, and how it was obtained; NaN with a
    reason when it cannot be measured."""
    if name == "initial_best_fitness":
        best = [float(r.population(0)["fitness"].max()) for r in runs]
        return float(np.mean(best)), f"mean over {len(runs)} runs of generation 0's best"
    if name == "initial_survivor_share":
        first = [r.population(0)["behaviour_simple"][:, SURVIVOR] for r in runs]
        survived = np.concatenate(first) > 0
        return float(survived.mean()), f"{int(survived.sum())} of {survived.size} genomes"
    if name in ("least_complexity", "least_complexity_generation"):
        row = complexity_table(runs, [_given(level)])[0]
        if not row.runs_reaching:
            return float("nan"), f"no run reached {level:g}"
        value = row.mean_complexity if name == "least_complexity" else row.mean_generation
        return value, f"{row.runs_reaching} of {len(runs)} runs reached {level:g}"
    return float("nan"), "our Kohonen map's regions are not the paper's"


def check_value(value: PaperValue, runs: RunSet | None, level: float | None = None) -> Check:
    """A number: ours measured on the runs of ``value.method``, agreeing when within the
    tolerance; not testable without those runs, with other sizes than ``value.requires``,
    or when no run reached ``level``."""
    members = _runs_of(runs, value.method)
    paper = f"{value.paper:g}"
    if value.measure == "paper_som_region":
        return _untestable(value, paper, "shown as published")
    if not members:
        return _untestable(value, paper, _absent(value.method, value.task))
    ours, how = measure(members, value.measure, level)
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
        HOLDS if agrees else FAILS,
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
            check = check_value(entry, runs, level)
            checks.append(dataclasses.replace(check, cell=(table.id, str(key), column.name)))
    return checks


# ---- claims --------------------------------------------------------------------------------


def _summary(method: str, values: np.ndarray) -> str:
    return f"{method} median {np.median(values):.3f} ({len(values)} runs)"


def check_claim(claim: PaperClaim, runs: RunSet | None) -> Check:
    """Test one claim on the runs of its task (see paper.toml's header for the kinds)."""
    groups = [_runs_of(runs, m) for m in claim.methods]
    paper = _paper_side(claim)
    missing = [m for m, g in zip(claim.methods, groups, strict=True) if not g]
    if missing:
        return _untestable(claim, paper, f"no {', '.join(missing)} runs of {claim.task}")
    needed = 1 if claim.kind in ("below", "share_of_runs") else 2
    few = [m for m, g in zip(claim.methods, groups, strict=True) if len(g) < needed]
    if few:
        return _untestable(claim, paper, f"fewer than {needed} runs of {', '.join(few)}")
    why = unmet_requirements([r for g in groups for r in g], claim.requires)
    if why:
        return _untestable(claim, paper, why)
    return _TESTS[claim.kind](claim, groups, paper)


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
    if claim.kind == "simpler":
        levels = ", ".join(f"{x:g}" for x in claim.levels)
        return f"{a} less complex than {b} at levels {levels}" + (f", {alpha}" if alpha else "")
    return f"{a} concentrated where {b} is not, {alpha}"


def _greater(claim: PaperClaim, groups: list[list[Run]], paper: str) -> Check:
    (a, b), (ra, rb) = claim.methods[:2], groups[:2]
    ha, hb = highest_fitness(ra), highest_fitness(rb)
    test, alpha = mann_whitney(ha, hb), _given(claim.alpha)
    if claim.kind == "no_difference":
        ok = test.p_value >= alpha
    else:
        ok = test.p_value < alpha and bool(np.median(ha) > np.median(hb))
    return Check(
        claim.id,
        claim.source,
        claim.text,
        paper,
        f"{_summary(a, ha)} vs {_summary(b, hb)}",
        HOLDS if ok else FAILS,
        f"Mann-Whitney U = {test.statistic:g}",
        test.p_value,
    )


def _greater_during(claim: PaperClaim, groups: list[list[Run]], paper: str) -> Check:
    first, last, alpha = _given(claim.first), _given(claim.last), _given(claim.alpha)
    p_values, sign = per_generation_tests(groups[0], groups[1])
    if len(p_values) <= last:
        return _untestable(claim, paper, f"runs end at generation {len(p_values) - 1}")
    window = slice(first, last + 1)
    significant = (p_values[window] < alpha) & (sign[window] > 0)
    worst = float(p_values[window].max())
    return Check(
        claim.id,
        claim.source,
        claim.text,
        paper,
        f"{claim.methods[0]} significantly above at {int(significant.sum())} of "
        f"{significant.size} generations",
        HOLDS if significant.all() else FAILS,
        "Mann-Whitney U per generation (largest p shown)",
        worst,
    )


def _below(claim: PaperClaim, groups: list[list[Run]], paper: str) -> Check:
    threshold = _given(claim.threshold)
    highest = highest_fitness(groups[0])
    return Check(
        claim.id,
        claim.source,
        claim.text,
        paper,
        f"highest of {len(highest)} {claim.methods[0]} runs: {highest.max():.3f}",
        HOLDS if (highest < threshold).all() else FAILS,
        "every run",
    )


def _share_of_runs(claim: PaperClaim, groups: list[list[Run]], paper: str) -> Check:
    from scipy.stats import binomtest

    threshold, share = _given(claim.threshold), _given(claim.paper_share)
    alpha = _given(claim.alpha)
    highest = highest_fitness(groups[0])
    hits = highest < threshold if claim.below else highest >= threshold
    k, n = int(hits.sum()), len(highest)
    p = float(binomtest(k, n, share).pvalue)
    return Check(
        claim.id,
        claim.source,
        claim.text,
        paper,
        f"{k} of {n} runs ({k / n:.0%})",
        HOLDS if p >= alpha else FAILS,
        f"binomial test against {share:.0%}",
        p,
    )


def _simpler(claim: PaperClaim, groups: list[list[Run]], paper: str) -> Check:
    (a, b), (ra, rb) = claim.methods[:2], groups[:2]
    found_a = least_complex_per_run(ra, claim.levels)
    found_b = least_complex_per_run(rb, claim.levels)
    parts: list[str] = []
    outcomes: list[bool | None] = []
    worst = 0.0
    for level in claim.levels:
        ca = [c for c, _ in found_a[float(level)]]
        cb = [c for c, _ in found_b[float(level)]]
        if not ca or not cb:
            parts.append(f"{level:g}: not reached")
            outcomes.append(None)
            continue
        ok = float(np.mean(ca)) < float(np.mean(cb))
        text = f"{level:g}: {np.mean(ca):.1f} vs {np.mean(cb):.1f}"
        if claim.alpha is not None:
            p = mann_whitney(ca, cb).p_value if len(ca) > 1 and len(cb) > 1 else 1.0
            ok = ok and p < claim.alpha
            worst = max(worst, p)
            text += f" (p {p:.3g})"
        parts.append(text)
        outcomes.append(ok)
    if any(x is False for x in outcomes):
        verdict = FAILS
    elif all(x is True for x in outcomes):
        verdict = HOLDS
    else:
        verdict = UNTESTABLE
    return Check(
        claim.id,
        claim.source,
        claim.text,
        paper,
        f"mean least complexity {a} vs {b} at " + "; ".join(parts),
        verdict,
        "Mann-Whitney U per level (largest p shown)" if claim.alpha is not None else "means",
        worst if claim.alpha is not None and any(x is not None for x in outcomes) else None,
    )


def _concentrated(claim: PaperClaim, groups: list[list[Run]], paper: str) -> Check:
    from swarmtai.analysis.som import pooled_behaviours, train_map

    behaviour, alpha = _given(claim.behaviour), _given(claim.alpha)
    (a, b), (ra, rb) = claim.methods[:2], groups[:2]
    samples = {a: pooled_behaviours(ra, behaviour), b: pooled_behaviours(rb, behaviour)}
    som = train_map(samples)
    top = np.argsort(som.shares(samples[a]))[::-1][:2]

    def share(run: Run) -> float:
        return float(som.shares(pooled_behaviours([run], behaviour))[top].sum())

    sa, sb = np.array([share(r) for r in ra]), np.array([share(r) for r in rb])
    test = mann_whitney(sa, sb)
    ok = test.p_value < alpha and bool(sa.mean() > sb.mean())
    return Check(
        claim.id,
        claim.source,
        claim.text,
        paper,
        f"share in {a}'s two main regions: {sa.mean():.1f} % vs {sb.mean():.1f} %",
        HOLDS if ok else FAILS,
        f"Mann-Whitney U = {test.statistic:g} on per-run shares",
        test.p_value,
    )


_TESTS = {
    "greater": _greater,
    "no_difference": _greater,
    "greater_during": _greater_during,
    "below": _below,
    "share_of_runs": _share_of_runs,
    "simpler": _simpler,
    "concentrated": _concentrated,
}


def compare(paper: Paper, runs_by_task: Mapping[str, RunSet]) -> dict[str, list[Check]]:
    """Every entry of ``paper`` checked against the runs of its task: ``values``, ``tables``
    (one check per cell) and ``claims``."""
    return {
        "values": [check_value(v, runs_by_task.get(v.task)) for v in paper.values],
        "tables": [c for t in paper.tables for c in check_table(t, runs_by_task.get(t.task))],
        "claims": [check_claim(c, runs_by_task.get(c.task)) for c in paper.claims],
    }


def table_notes(paper: Paper) -> dict[str, str]:
    """Each table's description and note, to head it in the comparison."""
    return {t.id: f"{t.text}. {t.note}".strip() for t in paper.tables}


def verdict_counts(checks: Sequence[Check]) -> dict[str, int]:
    return {v: sum(c.verdict == v for c in checks) for v in (HOLDS, FAILS, UNTESTABLE)}


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def _p(value: float | None) -> str:
    return "" if value is None else f"{value:.3g}"


MARK = {HOLDS: "agrees", FAILS: "differs", UNTESTABLE: "n/t"}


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
) -> str:
    """``paper-comparison.md``: what was run, a summary of the verdicts, then every claim and
    number with the paper's value, ours, the test, its p-value and the verdict, and the tables
    cell by cell. ``notes`` (table id -> text) heads each table."""
    everything = [c for group in checks.values() for c in group]
    counts = {name: verdict_counts(group) for name, group in checks.items()}
    lines = ["# Our study beside the paper", "", *what_was_run, "", "## Summary", ""]
    lines += ["| | holds | fails | not testable |", "|---|---|---|---|"]
    titles = {"values": "numbers", "tables": "table cells (Tables 1-3)", "claims": "claims"}
    for name, count in counts.items():
        lines.append(f"| {titles[name]} | {count[HOLDS]} | {count[FAILS]} | {count[UNTESTABLE]} |")
    total = verdict_counts(everything)
    lines.append(f"| **all** | {total[HOLDS]} | {total[FAILS]} | {total[UNTESTABLE]} |")
    lines += [
        "",
        "A number agrees when it is within the stated tolerance of the paper's. A claim holds "
        "when its test agrees with the paper at the paper's significance level: Mann-Whitney U "
        "tests (two-sided) on each run's highest post-evaluated fitness, per generation on the "
        "best-so-far fitness, or per fitness level on the least complexity (fitness in "
        "evolution); binomial tests for shares of runs. 'not testable' says why.",
        "",
        "## Claims",
        "",
        "| claim | source | the paper | ours | test | p | verdict |",
        "|---|---|---|---|---|---|---|",
    ]
    for c in checks.get("claims", []):
        lines.append(
            f"| {_cell(c.text)} | {c.source} | {_cell(c.paper)} | {_cell(c.ours)} | "
            f"{_cell(c.test)} | {_p(c.p_value)} | {c.verdict} |"
        )
    lines += ["", "## Numbers", "", "| entry | source | the paper | ours | verdict |"]
    lines.append("|---|---|---|---|---|")
    for c in checks.get("values", []):
        lines.append(
            f"| {_cell(c.text)} | {c.source} | {c.paper} | {_cell(c.ours)} | {c.verdict} |"
        )
    lines += _tables_markdown(checks.get("tables", []), notes or {})
    return "\n".join(lines) + "\n"
