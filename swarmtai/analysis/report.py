"""``swarmtai report RUNS_DIR --out REPORT_DIR``: the notebooks' analysis without a notebook.

Writes, per task found under RUNS_DIR (finished runs only; unfinished ones are listed):

- ``TASK-fitness.png`` -- every run's best-so-far post-evaluated fitness (thin lines) under its
  method's mean ± s.e. (Fig. 2, 6, 11);
- ``TASK-boxplot.png`` -- each run's highest post-evaluated fitness per method, every run a point;
- ``TASK-mann-whitney-generations.png`` / ``.csv`` -- per-generation Mann-Whitney p-values of
  the best so far between methods (§3.3's "from generation 5 to 40, p < 0.01");
- ``TASK-som-BC-METHOD.png`` and ``TASK-som-BC.csv`` -- one Kohonen map per behaviour (b_cm for
  aggregation, Fig. 3; b_extra as in Fig. 9 and 12, and b_simple, for sharing) trained on every
  method's behaviours, each method's share of individuals per neuron on one shading scale;
- ``TASK-exploration-METHOD.png`` -- the explored space of the task's ``exploration``
  behaviour (sharing: b_simple, Fig. 8, 10);
- ``TASK-elites-METHOD.png`` and ``TASK-qd.csv`` -- each method's best fitness per cell of a
  10 x 10 grid over the same behaviour, and its QD-score and coverage (quality diversity,
  swarmtai.analysis.quality);
- ``TASK-highest.csv``, ``TASK-runs.csv`` (every run: seed, highest fitness, first generation at
  each level), ``TASK-mann-whitney.csv``, ``TASK-complexity.csv`` (Tables 2-3 over each
  generation's best individual, with our first-reach generation), ``TASK-complexity-all.csv``
  (over all individuals), ``TASK-complexity-tests.csv``;
- ``report.md`` -- all tables in Markdown, with the figures linked and the fitness each uses.

Fitness: trajectories, box plots and the highest-fitness tests use the post-evaluated fitness
(the best individual of each generation in ``run.post_trials`` fresh trials); the complexity
tables use the fitness in evolution (the harmonic mean of the run's ``run.trials`` trials), as
the paper's Tables 2-3 do.
"""

from __future__ import annotations

import contextlib
import io
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

from swarmtai.analysis.collection import NoFinishedRunsError, RunSet, load_tasks
from swarmtai.analysis.exploration import exploration_histogram
from swarmtai.analysis.report_tables import (
    TEST_FLOOR,
    csv_text,
    generation_tests,
    markdown_table,
    quality_diversity_tables,
    task_tables,
)
from swarmtai.analysis.som import pooled_behaviours, train_map
from swarmtai.errors import SwarmtaiError
from swarmtai.fileio import write_atomic, write_text_atomic
from swarmtai.tasks import TASKS
from swarmtai.text import plural


def _save(fig: Any, path: Path) -> None:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    write_atomic(path, lambda fh: fh.write(buffer.getvalue()))


REPORT_MARKER = ".swarmtai-report"
"""Marks a folder the report wrote, so that writing a report into it again replaces only the
report's own files."""


def _report_folder(out: Path) -> bool:
    """Whether a report wrote ``out``: it holds the marker, or (a report written before the
    marker existed) a ``report.md`` of ours and nothing but the files a report writes."""
    if (out / REPORT_MARKER).is_file():
        return True
    head = out / "report.md"
    try:
        ours = head.is_file() and head.read_text(encoding="utf-8").startswith("# swarmtai report")
    except (OSError, UnicodeDecodeError):
        return False
    names = ("report.md", "paper-comparison.md", "extensions-comparison.md")
    return ours and all(
        p.is_file() and (p.name in names or p.suffix in (".png", ".csv")) for p in out.iterdir()
    )


def check_report_dir(out: Path) -> None:
    """A report goes to a new or empty folder, or to one a report was written to before (it
    holds the marker); any other folder holds the user's files and is refused untouched.
    Nothing is written."""
    from swarmtai.fileio import check_out_path

    check_out_path(out)
    if out.is_dir() and any(out.iterdir()) and not _report_folder(out):
        raise SwarmtaiError(
            f"{out} holds files that no swarmtai report wrote; give the report a new or empty "
            "folder"
        )


def prepare_report_dir(out: Path) -> None:
    """:func:`check_report_dir`, then mark the folder as a report's."""
    check_report_dir(out)
    write_text_atomic(out / REPORT_MARKER, "swarmtai report\n")


TITLES = {
    "highest": "Highest post-evaluated fitness per run (each run's final best so far)",
    "runs": "Every run: its seed, its highest post-evaluated fitness and the first generation at "
    "which its best fitness in evolution (the harmonic mean of its trials) reaches each level",
    "mann-whitney": "Mann-Whitney U tests of the highest post-evaluated fitness (two-sided)",
    "mann-whitney-generations": "Per-generation Mann-Whitney p-values of the best so far "
    "(post-evaluated, two-sided)",
    "complexity": "Tables 2-3 over each generation's best individual (the reading the original "
    "code allows, compared with the paper first): the least complex generation-best at or above "
    "each fitness level, fitness in evolution (the harmonic mean of the run's trials) -- runs "
    "reaching the "
    "level, mean generation, mean complexity (neurons + enabled connections) -- and, ours and "
    "not the paper's, the mean first generation whose best reaches the level (a lower bound of "
    "the generation column by construction)",
    "complexity-all": "Tables 2-3 over all individuals: the least complex individual of any "
    "generation at or above each fitness level (a minimum over about population-size times more "
    "candidates: earlier generations and lower complexities than the paper's reading)",
    "complexity-tests": "Mann-Whitney U tests of the per-run least complexity at each level, in "
    "both readings (§4.5)",
}


def write_report(
    runs_dir: str | Path,
    out_dir: str | Path,
    *,
    som_shape: tuple[int, int] = (5, 5),
    unfinished: bool = False,
    loaded: dict[str, RunSet | SwarmtaiError] | None = None,
) -> list[Path]:
    """Write the report (see the module docstring); return the files written. Unfinished runs
    are listed and left out, unless ``unfinished``. ``loaded`` is :func:`load_tasks` of
    ``runs_dir``, when the caller has it already."""
    root, out = Path(runs_dir), Path(out_dir)
    check_report_dir(out)
    by_task = load_tasks(root, unfinished=unfinished) if loaded is None else loaded
    # everything is read before anything is written: a refused report leaves no folder; a run
    # that cannot be read is an error, not a silently missing method
    for result in by_task.values():
        if isinstance(result, SwarmtaiError) and not isinstance(result, NoFinishedRunsError):
            raise result
    if not any(isinstance(r, RunSet) for r in by_task.values()):
        causes = "; ".join(str(e) for e in by_task.values()) or f"no runs under {root}"
        raise SwarmtaiError(f"nothing to report: {causes}")
    created = not out.exists()
    fresh = created or not any(out.iterdir())
    prepare_report_dir(out)
    written: list[Path] = []
    try:
        _write_report_files(by_task, root, out, som_shape, written)
    except BaseException:  # a run that fails to read half-way leaves no half-written report
        if fresh:
            for path in [*written, out / REPORT_MARKER]:
                path.unlink(missing_ok=True)
            if created:
                with contextlib.suppress(OSError):
                    out.rmdir()
        raise
    return written


def _write_report_files(
    by_task: dict[str, RunSet | SwarmtaiError],
    root: Path,
    out: Path,
    som_shape: tuple[int, int],
    written: list[Path],
) -> None:
    """The report's figures, tables and report.md (:func:`write_report`), each appended to
    ``written`` once written."""
    from swarmtai.analysis import plots

    markdown = ["# swarmtai report", "", f"Runs under `{root}`.", ""]
    for task, runs in by_task.items():
        if isinstance(runs, SwarmtaiError):
            markdown += [f"## {task}", "", f"Nothing to report: {runs}.", ""]
            continue
        groups = runs.groups
        markdown += [f"## {task}", ""]
        markdown += [
            ", ".join(f"{m}: {plural(len(rs), 'run')}" for m, rs in groups.items()),
            "",
        ]
        if runs.left_out:
            names = ", ".join(
                f"{r.path.name} ({r.generations} of {r.config['run']['generations']} generations)"
                for r in runs.left_out
            )
            markdown += [f"Unfinished runs, left out: {names}.", ""]
        tables = task_tables(runs, task)
        titles = dict(TITLES)
        n_runs = ", ".join(f"{m} {len(rs)}" for m, rs in groups.items())
        # each figure is drawn only when it is saved (then closed): a study of many methods
        # would otherwise hold dozens of figures open at once
        figures: dict[str, tuple[Callable[[], Any], str]] = {
            f"{task}-fitness.png": (
                partial(
                    plots.fitness_trajectories,
                    groups,
                    f"{task}: best so far, post-evaluated (runs; mean ± s.e.)",
                ),
                "Best fitness so far per generation, post-evaluated: one thin line per run, "
                f"the method's mean ± standard error as the band ({n_runs} runs). Higher is "
                "better; a band rising earlier found good controllers sooner.",
            ),
            f"{task}-boxplot.png": (
                partial(
                    plots.highest_fitness_boxplot,
                    groups,
                    f"{task}: highest post-evaluated fitness per run",
                ),
                "Each run's highest post-evaluated fitness (one point per run) with the "
                "method's median and quartiles: the spread shows how often a method succeeds.",
            ),
        }
        curves = generation_tests(runs)
        if curves:
            figures[f"{task}-mann-whitney-generations.png"] = (
                partial(
                    plots.pvalue_curves,
                    curves,
                    f"{task}: per-generation Mann-Whitney tests of the best so far",
                ),
                "Two-sided Mann-Whitney p-value of the best fitness so far, per generation, for "
                "each pair of methods (log scale): below the dashed p = 0.05 and 0.01 lines the "
                "methods differ at that generation.",
            )
        else:
            markdown += [
                "No per-generation tests: no pair of methods has runs enough to reach "
                f"p < {TEST_FLOOR:g} ({n_runs} runs).",
                "",
            ]
        for name in TASKS[task].som_behaviours if task in TASKS else ():
            samples = {m: pooled_behaviours(rs, name) for m, rs in groups.items()}
            som = train_map(samples, som_shape)
            shares = {m: som.shares(samples[m]) for m in groups}
            top = max(float(v.max()) for v in shares.values())
            som_rows: list[list[Any]] = [["region", *groups]]
            for region in range(som_shape[0] * som_shape[1]):
                som_rows.append([region, *(float(shares[m][region]) for m in groups)])
            tables[f"som-{name}"] = som_rows
            titles[f"som-{name}"] = (
                f"Share of individuals per Kohonen-map region, b_{name} (%, as Table 1)"
            )
            for method in groups:
                figures[f"{task}-som-{name}-{method}.png"] = (
                    partial(
                        plots.som_map,
                        som,
                        shares[method],
                        f"{task}, b_{name}: {method}",
                        behaviour=name,
                        vmax=top,
                    ),
                    f"{method}'s share of all individuals it evaluated in each region of one "
                    f"Kohonen map of b_{name}, trained on every method's behaviours (as the "
                    "paper's Fig. 3, 9 and 12): the darker a cell, the more of the method's "
                    "search went there; every method's map shares one scale.",
                )
        explored = TASKS[task].exploration if task in TASKS else None
        if explored is not None:
            name, across, up = explored
            histograms = {m: exploration_histogram(rs, name) for m, rs in groups.items()}
            peak = max(float(h[0].max()) for h in histograms.values())
            for method, (counts, xe, ye) in histograms.items():
                figures[f"{task}-exploration-{method}.png"] = (
                    partial(
                        plots.exploration_map,
                        counts,
                        xe,
                        ye,
                        f"Explored b_{name}: {method}",
                        across,
                        up,
                        peak=peak,
                    ),
                    f"Where {method}'s evaluated individuals fall in b_{name} ({across} across, "
                    f"{up} up; paper Fig. 8 and 10), log-scaled counts on one scale for every "
                    "method: a wider grey area is a wider exploration.",
                )
        if explored is not None:
            quality_diversity_tables(groups, task, explored, tables, titles, figures)
        for filename, (draw, caption) in figures.items():
            _save(draw(), out / filename)
            written.append(out / filename)
            markdown += [f"![{filename}]({filename})", "", f"*{caption}*", ""]
        for key, rows in tables.items():
            path = out / f"{task}-{key}.csv"
            write_text_atomic(path, csv_text(rows))
            written.append(path)
            if key != "mann-whitney-generations":  # long: the CSV and the figure hold it
                markdown += [f"### {titles[key]}", "", markdown_table(rows)]
    path = out / "report.md"
    write_text_atomic(path, "\n".join(markdown))
    written.append(path)
    if len(written) == 1:
        raise SwarmtaiError(f"nothing to report under {root}")
