"""The rows of the comparison (:class:`Check`), their verdicts, and the checks of the paper's
numbers and table cells against our runs (:mod:`swarmtai.analysis.comparison` puts them
together; :mod:`swarmtai.analysis.claim_tests` tests the claims).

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
from swarmtai.analysis.complexity import complexity_table
from swarmtai.analysis.paper import PaperTable, PaperValue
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


def runs_of(runs: RunSet | None, method: str) -> list[Run]:
    if runs is None:
        return []
    if method == "any":
        return [r for members in runs.groups.values() for r in members]
    return list(runs.groups.get(method, []))


T = TypeVar("T")


def given(value: T | None) -> T:
    """A field :func:`~swarmtai.analysis.paper.load_paper` has checked is present."""
    if value is None:
        raise SwarmtaiError("paper.toml: a claim lacks a field its kind needs")
    return value


def untestable(entry: Any, paper: str, why: str, value: float | None = None) -> Check:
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
        row = complexity_table(runs, [given(level)], reading)[0]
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
    members = runs_of(runs, value.method)
    paper = f"{value.paper:g}"
    if value.measure == "paper_som_region":
        return untestable(value, paper, "shown as published")
    if not members:
        return untestable(value, paper, _absent(value.method, value.task))
    ours, how = measure(members, value.measure, level, value.method, reading)
    if np.isnan(ours):
        return untestable(value, paper, how)
    why = unmet_requirements(members, value.requires)
    if why:  # measured, but on other sizes than the number depends on
        return untestable(value, paper, f"{how}; not comparable: {why}", value=ours)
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
