"""The commands over many runs: ``sweep`` (presets x seeds on Ray), ``reproduce`` (the
studies and their paper comparison), ``report`` (figures and tables of a folder of runs) and
``pack`` (the committable layout)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import click

from swarmtai.cli.options import ARCH, GivenPath
from swarmtai.errors import SwarmtaiError
from swarmtai.reproduce import STUDIES
from swarmtai.text import plural


@click.command()
@click.argument("runs_dir", metavar="RUNS_DIR", type=GivenPath())
@click.option("--out", "out_dir", required=True, type=GivenPath(), help="Report folder.")
@click.option(
    "--unfinished", is_flag=True, help="Include unfinished runs (left out and listed by default)."
)
def report(runs_dir: Path, out_dir: Path, unfinished: bool) -> None:
    """Figures (PNG) and tables (Markdown, CSV) of every finished run under RUNS_DIR, grouped by
    task and method."""
    from swarmtai.analysis.report import write_report

    if out_dir.exists() and not out_dir.is_dir():
        raise SwarmtaiError(f"--out {out_dir} is a file, not a folder")
    written = write_report(runs_dir, out_dir, unfinished=unfinished)
    click.echo(f"wrote {len(written)} files to {out_dir} (see {out_dir / 'report.md'})")


@click.command()
@click.argument("target", metavar="RUN_DIR|FOLDER", type=GivenPath())
def pack(target: Path) -> None:
    """Pack a run directory, or every run below FOLDER, into the packed layout: what the
    report, the notebooks, replay --best and a resume need, in a few compressed files (scores
    and behaviours rounded to float32; docs/evolution.md, "Packed runs"). A resume unpacks it."""
    from swarmtai.runs.compact import pack_run, run_dirs_below

    runs = run_dirs_below(target)
    before = sum(p.stat().st_size for run in runs for p in run.rglob("*") if p.is_file())
    packed = [run for run in runs if pack_run(run)]
    after = sum(p.stat().st_size for run in runs for p in run.rglob("*") if p.is_file())
    skipped = len(runs) - len(packed)
    click.echo(
        f"packed {plural(len(packed), 'run')} ({before / 2**20:.1f} MiB -> "
        f"{after / 2**20:.1f} MiB)"
        + (
            f"; {plural(skipped, 'run')} with no finished generation left as it is"
            if skipped
            else ""
        )
    )


@click.command()
@click.option("--preset", "presets_", multiple=True, required=True, help="Repeat for several.")
@click.option("--seeds", required=True, help="e.g. 0-29 or 0,3,5-7.")
@click.option("--out", type=GivenPath(), default=Path("runs"), show_default=True)
@click.option("--address", help="Ray cluster address (default: a local Ray instance).")
@click.option("--cpus-per-run", type=click.FloatRange(min=0.1), default=1.0, show_default=True)
@click.option("--gpus-per-run", type=click.FloatRange(min=0.0), default=0.0, show_default=True)
@click.option("--generations", type=click.IntRange(min=1), help="Shortcut for run.generations.")
@click.option("--population", type=click.IntRange(min=2), help="Shortcut for neat.population.")
@click.option("--trials", type=click.IntRange(min=1), help="Shortcut for run.trials.")
@click.option(
    "--set", "overrides", multiple=True, metavar="SECTION.KEY=VALUE", help="Override any value."
)
@click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON.")
@click.option("--quiet", is_flag=True, help="No progress lines on stderr.")
@click.option(
    "--progress-every",
    type=click.FloatRange(min=1.0, max=3600.0),
    default=30.0,
    show_default=True,
    help="Seconds between progress lines.",
)
@ARCH
def sweep(
    presets_: tuple[str, ...],
    seeds: str,
    out: Path,
    address: str | None,
    cpus_per_run: float,
    gpus_per_run: float,
    generations: int | None,
    population: int | None,
    trials: int | None,
    overrides: tuple[str, ...],
    as_json: bool,
    quiet: bool,
    progress_every: float,
    arch: str,
) -> None:
    """Run presets x seeds as Ray tasks; a restarted sweep skips finished runs and resumes the
    unfinished ones. Progress (runs done, running, left; each run's generation and best so far;
    an ETA) goes to stderr while it runs."""
    from swarmtai.sweep import Resources, format_rows
    from swarmtai.sweep import sweep as run_sweep
    from swarmtai.sweep_plan import parse_seeds

    rows = run_sweep(
        presets_,
        parse_seeds(seeds),
        out,
        overrides=overrides,
        shortcuts={
            "run.generations": generations,
            "neat.population": population,
            "run.trials": trials,
        },
        resources=Resources(address, cpus_per_run, gpus_per_run, arch),
        progress_stream=None if quiet else sys.stderr,
        progress_every=progress_every,
    )
    click.echo(json.dumps(rows) if as_json else format_rows(rows))


@click.command()
@click.option(
    "--study",
    type=click.Choice(list(STUDIES)),
    default="quick",
    show_default=True,
    help="; ".join(f"{s.name}: {s.summary}" for s in STUDIES.values()) + " (docs/reproduction.md).",
)
@click.option("--seeds", type=click.IntRange(min=1, max=1000), help="Seeds 0..N-1.")
@click.option("--presets", "presets_", multiple=True, help="Replace the study's presets.")
@click.option(
    "--set",
    "overrides",
    multiple=True,
    metavar="SECTION.KEY=VALUE",
    help="Change a value in every run (after the study's own sizes).",
)
@click.option("--out", type=GivenPath(), help="Default: reproduction-STUDY.")
@click.option("--address", help="Ray cluster address (default: a local Ray instance).")
@click.option("--cpus-per-run", type=click.FloatRange(min=0.1), default=1.0, show_default=True)
@click.option("--gpus-per-run", type=click.FloatRange(min=0.0), default=0.0, show_default=True)
@click.option("--quiet", is_flag=True, help="No progress lines on stderr.")
@click.option("--json", "as_json", is_flag=True, help="Print the sweep's rows and verdicts.")
@click.option(
    "--compact",
    is_flag=True,
    help="Pack every run when the study ends or is stopped (a folder to commit; the same "
    "command continues it anywhere).",
)
@click.option(
    "--report-only",
    is_flag=True,
    help="Run nothing: write the report and the comparison from the runs as they stand.",
)
@ARCH
def reproduce(
    study: str,
    seeds: int | None,
    presets_: tuple[str, ...],
    overrides: tuple[str, ...],
    out: Path | None,
    address: str | None,
    cpus_per_run: float,
    gpus_per_run: float,
    quiet: bool,
    as_json: bool,
    compact: bool,
    report_only: bool,
    arch: str,
) -> None:
    """Run the paper's study (resumably: a second call continues it) into OUT/runs, then write
    OUT/report: the report's figures and tables and paper-comparison.md, every published
    number and claim beside ours with its test and verdict (extensions-comparison.md and
    variants-comparison.md for the extension and variants studies)."""
    from swarmtai.reproduce import reproduce as run_study
    from swarmtai.reproduce import select
    from swarmtai.sweep import Resources

    chosen = select(study, seeds, presets_, overrides)
    out = out if out is not None else Path(f"reproduction-{study}")
    result = run_study(
        chosen,
        out,
        command="swarmtai " + " ".join(sys.argv[1:]) if sys.argv[1:] else "swarmtai reproduce",
        resources=Resources(address, cpus_per_run, gpus_per_run, arch),
        progress_stream=None if quiet else sys.stderr,
        compact=compact,
        report_only=report_only,
    )
    if as_json:
        click.echo(json.dumps(result))
        return
    counts = result["all"]
    what = (
        f"the report of the runs in {out / 'runs'} as they stand"
        if report_only
        else f"{plural(len(result['rows']), 'run')} in {out / 'runs'}"
    )
    click.echo(
        f"{what}; the claims beside ours: "
        f"{result['written'][-1]} ({counts['holds']} hold, "
        f"{counts['contradicted']} contradicted, {counts['inconclusive']} inconclusive, "
        f"{counts['not testable']} not testable)"
    )
