"""The report's tables (:mod:`swarmtai.analysis.report` writes them with its figures): per task
the highest post-evaluated fitness per method, the Mann-Whitney tests between methods, Tables
2-3 in both readings with our first-reach generation, quality diversity, and one row per run;
and how a table is written as CSV and Markdown.

Fitness: the highest-fitness tests use the post-evaluated fitness (the best individual of each
generation in ``run.post_trials`` fresh trials); the complexity tables use the fitness in
evolution (the harmonic mean of the run's ``run.trials`` trials), as the paper's Tables 2-3 do.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Callable
from functools import partial
from typing import Any

import numpy as np
import numpy.typing as npt

from swarmtai.analysis.collection import RunSet
from swarmtai.analysis.complexity import (
    READINGS,
    complexity_rows,
    first_reach_per_run,
    least_complex_per_run,
)
from swarmtai.analysis.evidence import smallest_p
from swarmtai.analysis.fitness import (
    first_reaching,
    highest_fitness,
    mann_whitney,
    per_generation_tests,
)
from swarmtai.analysis.paper import paper_levels
from swarmtai.analysis.quality import BINS, QualityDiversity, method_measures
from swarmtai.tasks import TASKS


def csv_text(rows: list[list[Any]]) -> str:
    out = io.StringIO()
    csv.writer(out, lineterminator="\n").writerows(rows)
    return out.getvalue()


def markdown_table(rows: list[list[Any]]) -> str:
    head, *body = rows
    lines = ["| " + " | ".join(map(str, head)) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(_fmt(v) for v in row) + " |" for row in body]
    return "\n".join(lines) + "\n"


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return "-" if np.isnan(value) else f"{value:.4g}"
    return str(value)


TEST_FLOOR = 0.05
"""A pair of methods is tested only when its run counts can reach p < TEST_FLOOR at all (the
smallest two-sided Mann-Whitney p of n1 runs against n2 is 2 / C(n1 + n2, n1)): at least 4
against 4, or 3 against 5 or more. Below that a p-value can only look like 'no difference'."""


def testable(n1: int, n2: int) -> bool:
    """Whether n1 runs against n2 can reach p < TEST_FLOOR (see TEST_FLOOR)."""
    return n1 > 0 and n2 > 0 and smallest_p(n1, n2) < TEST_FLOOR


def _too_few(n1: int, n2: int) -> str:
    return (
        f"too few runs for a test ({n1} against {n2}: the smallest reachable p is "
        f"{smallest_p(n1, n2):.2g}; a test needs one below {TEST_FLOOR:g}, e.g. 4 runs "
        "against 4)"
    )


def _all_pairs(methods: list[str]) -> list[tuple[str, str]]:
    """Every pair of methods, Fit always as method B, as the paper states its claims
    ("NS-simple reaches higher fitness than Fit") and paper-comparison.md tests them, so that
    the U both files print is the same sample's."""
    pairs = [(a, b) for i, a in enumerate(methods) for b in methods[i + 1 :]]
    return [(b, a) if a == "Fit" else (a, b) for a, b in pairs]


def _reference_pairs(methods: list[str]) -> list[tuple[str, str]]:
    """The pairs the paper tests: every method against Fit, or every pair without Fit."""
    if "Fit" in methods:
        return [(m, "Fit") for m in methods if m != "Fit"]
    return [(a, b) for i, a in enumerate(methods) for b in methods[i + 1 :]]


def generation_tests(runs: RunSet) -> dict[str, npt.NDArray[np.float64]]:
    """``"A vs B"`` -> per-generation Mann-Whitney p-values of the best so far (see
    :func:`_reference_pairs` for the pairs; only the pairs that are :func:`testable`)."""
    groups = runs.groups
    return {
        f"{a} vs {b}": per_generation_tests(groups[a], groups[b])[0]
        for a, b in _reference_pairs(runs.methods)
        if testable(len(groups[a]), len(groups[b]))
    }


def task_tables(runs: RunSet, task: str) -> dict[str, list[list[Any]]]:
    """The report's tables for one task, as rows (the first row is the header)."""
    groups = runs.groups
    highest: list[list[Any]] = [["method", "runs", "median", "mean", "max"]]
    for method, members in groups.items():
        h = highest_fitness(members)
        highest.append([method, len(members), float(np.median(h)), float(h.mean()), float(h.max())])
    tests: list[list[Any]] = [
        ["method A", "method B", "U of method A", "p-value", "smallest reachable p", "note"]
    ]
    for a, b in _all_pairs(list(groups)):
        result = mann_whitney(highest_fitness(groups[a]), highest_fitness(groups[b]))
        n1, n2 = len(groups[a]), len(groups[b])
        if testable(n1, n2):
            tests.append([a, b, result.statistic, result.p_value, smallest_p(n1, n2), ""])
        else:
            tests.append([a, b, "", "", smallest_p(n1, n2), _too_few(n1, n2)])
    levels = paper_levels(task)
    firsts = {m: first_reach_per_run(groups[m], levels) for m in groups}
    per_run = {
        reading: {m: least_complex_per_run(groups[m], levels, reading) for m in groups}
        for reading in READINGS
    }
    complexity = {
        reading: _complexity_table(per_run[reading], firsts if reading == "best" else None, levels)
        for reading in READINGS
    }
    complexity_tests: list[list[Any]] = [
        ["reading", "fitness level", "method A", "method B", "U of method A", "p-value", "note"]
    ]
    for reading in READINGS:
        for level in levels:
            for a, b in _reference_pairs(list(groups)):
                ca = [c for c, _ in per_run[reading][a][float(level)]]
                cb = [c for c, _ in per_run[reading][b][float(level)]]
                row: list[Any] = [reading, level, a, b]
                if testable(len(ca), len(cb)):
                    result = mann_whitney(ca, cb)
                    row += [result.statistic, result.p_value, ""]
                elif not ca or not cb:
                    row += ["", "", f"no {a if not ca else b} run reached it"]
                else:
                    row += ["", "", _too_few(len(ca), len(cb))]
                complexity_tests.append(row)
    curves = generation_tests(runs)
    generations: list[list[Any]] = [["generation", *curves]]
    length = max((len(v) for v in curves.values()), default=0)
    for g in range(length):
        generations.append(
            [g, *(float(v[g]) if g < len(v) else float("nan") for v in curves.values())]
        )
    tables = {
        "highest": highest,
        "runs": run_rows(runs, task),
        "mann-whitney": tests,
        "mann-whitney-generations": generations,
        "complexity": complexity["best"],
        "complexity-all": complexity["all"],
        "complexity-tests": complexity_tests,
    }
    if not curves:  # no pair with runs enough: no per-generation table (the report says why)
        del tables["mann-whitney-generations"]
    return tables


def _complexity_table(
    per_run: dict[str, dict[float, list[tuple[int, int]]]],
    firsts: dict[str, dict[float, list[int]]] | None,
    levels: list[float],
) -> list[list[Any]]:
    """Tables 2-3 in one reading: per level and method, the runs reaching it, the mean
    generation and complexity of their least complex candidates and, when ``firsts`` is given,
    the mean first-reach generation (ours)."""
    header: list[Any] = ["fitness level"]
    for method in per_run:
        header += [f"{method} runs", f"{method} generation", f"{method} complexity"]
        if firsts is not None:
            header.append(f"{method} first reach (ours)")
    table: list[list[Any]] = [header]
    rows = {
        m: complexity_rows(found, levels, None if firsts is None else firsts[m])
        for m, found in per_run.items()
    }
    for i, level in enumerate(levels):
        row: list[Any] = [level]
        for method in per_run:
            r = rows[method][i]
            row += [r.runs_reaching, r.mean_generation, r.mean_complexity]
            if firsts is not None:
                row.append(r.mean_first_reach)
        table.append(row)
    return table


DEFAULT_LEVELS = (0.2, 0.4, 0.6, 0.8)
"""Fitness levels of the per-run table for a task that names none (each task's ``run_levels``:
Table 2's and Table 3's)."""


def quality_diversity_tables(
    groups: dict[str, list[Any]],
    task: str,
    explored: tuple[str, str, str],
    tables: dict[str, list[list[Any]]],
    titles: dict[str, str],
    figures: dict[str, tuple[Callable[[], Any], str]],
) -> None:
    """The ``qd`` table (each method's QD-score and coverage over the task's exploration grid:
    the median of its runs and its runs pooled) and each method's heat map of the best fitness
    per cell (swarmtai.analysis.quality)."""
    from swarmtai.analysis import plots

    name, across, up = explored
    header = ["method", "runs", "QD-score (median)", "coverage (median)"]
    rows: list[list[Any]] = [[*header, "QD-score (pooled)", "coverage (pooled)"]]
    for method, members in groups.items():
        measures, grid = method_measures(members, name)
        pooled = QualityDiversity.of(grid)
        rows.append(
            [
                method,
                len(members),
                float(np.median([m.qd_score for m in measures])),
                float(np.median([m.coverage for m in measures])),
                pooled.qd_score,
                pooled.coverage,
            ]
        )
        figures[f"{task}-elites-{method}.png"] = (
            partial(
                plots.elite_map, grid, f"Best fitness per cell, b_{name}: {method}", across, up
            ),
            f"The best fitness {method} found in each cell of a {BINS} x {BINS} grid over "
            f"b_{name} ({across} across, {up} up), every evaluated individual of every run "
            "counted (fitness in evolution; blank: never reached): the grid the QD-score sums.",
        )
    tables["qd"] = rows
    titles["qd"] = (
        f"Quality diversity over b_{name} ({BINS} x {BINS} cells): QD-score (sum of each cell's "
        "best fitness) and coverage (share of cells reached)"
    )


def run_rows(runs: RunSet, task: str) -> list[list[Any]]:
    """One row per run: method, seed, folder, highest post-evaluated fitness, and the first
    generation whose best fitness in evolution reaches each level (blank: never)."""
    levels = TASKS[task].run_levels if task in TASKS else DEFAULT_LEVELS
    rows: list[list[Any]] = [
        [
            "method",
            "seed",
            "run",
            "highest fitness",
            *(f"first generation at {x:g}" for x in levels),
        ]
    ]
    for method, members in runs.groups.items():
        for run in members:
            firsts = [
                "" if f is None else f for f in first_reaching(run.column("best_fitness"), levels)
            ]
            highest = float(np.nanmax(run.column("best_so_far")))
            rows.append([method, run.config["run"]["seed"], run.path.name, highest, *firsts])
    return rows
