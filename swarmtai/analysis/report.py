"""``swarmtai report RUNS_DIR --out REPORT_DIR``: the notebooks' analysis without a notebook.

Writes, per task found under RUNS_DIR:

- ``TASK-fitness.png`` -- best-so-far fitness trajectories per method;
- ``TASK-boxplot.png`` -- per-run highest fitness per method;
- ``TASK-som.png`` and ``TASK-som.csv`` -- a Kohonen map trained on every method's behaviours
  and each method's share of individuals per neuron;
- ``sharing-exploration-METHOD.png`` -- the explored b_simple space (survivors x mean energy);
- ``TASK-highest.csv``, ``TASK-mann-whitney.csv``, ``TASK-complexity.csv``;
- ``report.md`` -- all tables in Markdown, with the figures linked.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import Any

import numpy as np

from swarmtai.analysis.collection import RunSet, load_runs
from swarmtai.analysis.complexity import complexity_table
from swarmtai.analysis.exploration import exploration_histogram
from swarmtai.analysis.fitness import compare_methods, highest_fitness
from swarmtai.analysis.som import pooled_behaviours, train_map
from swarmtai.errors import SwarmtaiError
from swarmtai.fileio import write_atomic, write_text_atomic

SOM_BEHAVIOUR = {"aggregation": "cm", "sharing": "simple"}
"""The behaviour each task's Kohonen map is trained on (the paper's Fig. 3 uses b_cm)."""
LEVELS = {
    "aggregation": [0.60, 0.65, 0.70, 0.75, 0.80, 0.85],
    "sharing": [0.1, 0.2, 0.3, 0.4, 0.5, 0.6],
}
"""Fitness levels of the complexity tables (the paper's Tables 2 and 3)."""


def _csv(rows: list[list[Any]]) -> str:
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


def _save(fig: Any, path: Path) -> None:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    write_atomic(path, lambda fh: fh.write(buffer.getvalue()))


def task_tables(runs: RunSet, task: str) -> dict[str, list[list[Any]]]:
    """The report's tables for one task, as rows (the first row is the header)."""
    groups = runs.groups
    highest: list[list[Any]] = [["method", "runs", "median", "mean", "max"]]
    for method, members in groups.items():
        h = highest_fitness(members)
        highest.append([method, len(members), float(np.median(h)), float(h.mean()), float(h.max())])
    tests: list[list[Any]] = [["method A", "method B", "U", "p-value"]]
    for a, b, result in compare_methods(groups):
        tests.append([a, b, result.statistic, result.p_value])
    complexity = [["fitness level"]]
    for method in groups:
        complexity[0] += [f"{method} runs", f"{method} generation", f"{method} complexity"]
    levels = LEVELS[task]
    tables = {m: complexity_table(groups[m], levels) for m in groups}
    for i, level in enumerate(levels):
        row: list[Any] = [level]
        for method in groups:
            r = tables[method][i]
            row += [r.runs_reaching, r.mean_generation, r.mean_complexity]
        complexity.append(row)
    return {"highest": highest, "mann-whitney": tests, "complexity": complexity}


def write_report(
    runs_dir: str | Path, out_dir: str | Path, *, som_shape: tuple[int, int] = (5, 5)
) -> list[Path]:
    """Write the report (see the module docstring); return the files written."""
    from swarmtai.analysis import plots

    root, out = Path(runs_dir), Path(out_dir)
    written: list[Path] = []
    markdown = ["# swarmtai report", "", f"Runs under `{root}`.", ""]
    everything = load_runs(root)
    tasks = sorted(
        {r.config["run"]["task"] for members in everything.groups.values() for r in members}
    )
    for task in tasks:
        runs = load_runs(root, task=task)
        groups = runs.groups
        markdown += [f"## {task}", ""]
        markdown += [", ".join(f"{m}: {len(rs)} runs" for m, rs in groups.items()), ""]
        figures = {
            f"{task}-fitness.png": plots.fitness_trajectories(
                groups, f"{task}: fitness trajectories"
            ),
            f"{task}-boxplot.png": plots.highest_fitness_boxplot(
                groups, f"{task}: highest fitness"
            ),
        }
        name = SOM_BEHAVIOUR[task]
        samples = {m: pooled_behaviours(rs, name) for m, rs in groups.items()}
        som = train_map(samples, som_shape)
        som_rows: list[list[Any]] = [["region", *groups]]
        shares = {m: som.shares(samples[m]) for m in groups}
        for region in range(som_shape[0] * som_shape[1]):
            som_rows.append([region, *(float(shares[m][region]) for m in groups)])
        for method in groups:
            figures[f"{task}-som-{method}.png"] = plots.som_map(
                som, shares[method], f"{task}, b_{name}: {method}"
            )
        if task == "sharing":
            for method, members in groups.items():
                counts, xe, ye = exploration_histogram(members, "simple")
                figures[f"sharing-exploration-{method}.png"] = plots.exploration_map(
                    counts, xe, ye, f"Explored b_simple: {method}"
                )
        for filename, fig in figures.items():
            _save(fig, out / filename)
            written.append(out / filename)
            markdown += [f"![{filename}]({filename})", ""]
        tables = task_tables(runs, task)
        tables["som"] = som_rows
        titles = {
            "highest": "Highest post-evaluated fitness per run",
            "mann-whitney": "Mann-Whitney U tests of the highest fitness (two-sided)",
            "complexity": "Least complex individual above each fitness level (Tables 2-3)",
            "som": f"Share of individuals per Kohonen-map region, b_{name} (%, Table 1)",
        }
        for key, rows in tables.items():
            path = out / f"{task}-{key}.csv"
            write_text_atomic(path, _csv(rows))
            written.append(path)
            markdown += [f"### {titles[key]}", "", markdown_table(rows)]
    path = out / "report.md"
    write_text_atomic(path, "\n".join(markdown))
    written.append(path)
    if not written:
        raise SwarmtaiError(f"nothing to report under {root}")
    return written
