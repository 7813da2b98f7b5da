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

:mod:`~swarmtai.analysis.checks` holds the rows and checks the numbers and tables,
:mod:`~swarmtai.analysis.claim_tests` tests the claims; this module runs them all
(:func:`compare`) and renders them (:func:`comparison_markdown`).

Fitness conventions, as the paper's: "highest fitness" is each run's highest post-evaluated
fitness (its final best so far, §3.3's Fig. 2 and box plots); the complexity tables use the
fitness in evolution (the harmonic mean of the run's trials, Tables 2-3).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from swarmtai.analysis.checks import (
    CONTRADICTED,
    HOLDS,
    INCONCLUSIVE,
    UNTESTABLE,
    VERDICTS,
    Check,
    check_table,
    check_value,
)
from swarmtai.analysis.claim_tests import check_claim
from swarmtai.analysis.collection import RunSet
from swarmtai.analysis.paper import Paper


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
