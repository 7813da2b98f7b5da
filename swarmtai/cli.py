"""The ``swarmtai`` command line (README, "Command line").

Every user error ends with one line ``error: ...`` on stderr and exit code 2.
"""

from __future__ import annotations

import json
import shlex
import signal
import sys
from pathlib import Path
from typing import Any

import click
import numpy as np

from swarmtai.errors import StoppedError, SwarmtaiError
from swarmtai.reproduce import STUDIES
from swarmtai.sim.backend import ARCHS
from swarmtai.tasks import SCALING_TASK, TASKS
from swarmtai.text import plural
from swarmtai.world.layout import MAX_ROBOTS

ARCH = click.option(
    "--arch",
    type=click.Choice(ARCHS),
    default="cpu",
    show_default=True,
    help="Taichi backend.",
)

ONLY_TASKS = click.option(
    "--task",
    "tasks",
    multiple=True,
    type=click.Choice(list(TASKS)),
    help="Only these tasks (default both).",
)
"""A benchmark's choice of the registered tasks it measures."""


PLACEMENT_SEED = click.option(
    "--seed",
    type=click.IntRange(min=0),
    default=0,
    show_default=True,
    help="Seed of the placements.",
)


@click.group()
@click.version_option(package_name="swarmtai")
def cli() -> None:
    """Evolve neural controllers for robot swarms (Gomes et al. 2013)."""


@cli.command()
@click.argument("genome_path", metavar="GENOME.json", type=click.Path(path_type=Path))
@click.option("--task", "task_name", required=True, help=f"{' or '.join(TASKS)}.")
@click.option("--trials", type=click.IntRange(min=1, max=100_000), default=10, show_default=True)
@PLACEMENT_SEED
@click.option(
    "--poses",
    "poses_path",
    type=click.Path(path_type=Path),
    help='Fix every trial\'s start: {"robots": [[x, y, theta], ...]}.',
)
@click.option(
    "--trace",
    "trace_path",
    type=click.Path(path_type=Path),
    help="Write per-step arrays (pose, energy, inputs, outputs, charging) to this .npz.",
)
@click.option(
    "--steps", type=click.IntRange(min=1, max=1_000_000), help="Steps per trial (default 2500)."
)
@click.option(
    "--robots",
    type=click.IntRange(min=2, max=MAX_ROBOTS),
    help="Robots per arena (default: the paper's 7 / 5): how does the controller scale?",
)
@click.option(
    "--set",
    "overrides",
    multiple=True,
    metavar="sim.KEY=VALUE",
    help="Evaluate under another model value, e.g. sim.charge_distance=0.02 (repeatable).",
)
@click.option(
    "--all-behaviours",
    "all_behaviours",
    is_flag=True,
    help="Report every behaviour measure registered for the task (the generic state count "
    "and average state too, with their default options), not only the task's own.",
)
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
@ARCH
def evaluate(
    genome_path: Path,
    task_name: str,
    trials: int,
    seed: int,
    poses_path: Path | None,
    trace_path: Path | None,
    steps: int | None,
    robots: int | None,
    overrides: tuple[str, ...],
    all_behaviours: bool,
    as_json: bool,
    arch: str,
) -> None:
    """Simulate one genome on a task and report its fitness and behaviours."""
    from swarmtai.assessment import evaluate_genome, sim_params
    from swarmtai.neat.genome_json import load_genome
    from swarmtai.tasks import get_task
    from swarmtai.tasks.placement import load_poses

    task = get_task(task_name, robots)
    genome = load_genome(genome_path)
    if trace_path is not None:
        _check_output_file(trace_path, "--trace")
    params = sim_params(overrides, steps)
    start = None if poses_path is None else load_poses(poses_path, task.n_robots, params)
    done = evaluate_genome(
        genome,
        task_name,
        trials=trials,
        seed=seed,
        start=start,
        params=params,
        robots=robots,
        measures="all" if all_behaviours else "task",
        trace=trace_path is not None,
        arch=arch,
        where=genome_path,
    )
    if trace_path is not None:
        assert done.result is not None
        _write_trace(trace_path, done.result.trace)
    if as_json:
        try:
            click.echo(json.dumps(done.to_dict(), allow_nan=False))
        except ValueError:
            raise SwarmtaiError("the evaluation produced a non-finite number") from None
        return
    for line in done.lines():
        click.echo(line)


def _check_output_file(path: Path, option: str) -> None:
    """An output file's path must not be a folder, and its folder must exist."""
    if path.is_dir():
        raise SwarmtaiError(f"{option} {path} is a folder; give a file name")
    if not path.parent.is_dir():
        raise SwarmtaiError(f"{option} {path}: the folder {path.parent} does not exist")


def _write_trace(path: Path, trace: Any) -> None:
    """Write the trace of the first genome's trials atomically (shapes: README, evaluate)."""
    from swarmtai.fileio import write_atomic

    arrays = {
        "pose": trace.pose[0],
        "energy": trace.energy[0],
        "inputs": trace.inputs[0],
        "outputs": trace.outputs[0],
        "charging": trace.charging[0],
    }
    try:
        write_atomic(path, lambda fh: np.savez_compressed(fh, **arrays))
    except OSError as exc:
        raise SwarmtaiError(f"cannot write trace {path}: {exc.strerror}") from exc


@cli.command()
@click.option("--preset", help="A preset of experiments.toml (see `swarmtai presets`).")
@click.option("--resume", "resume_dir", type=click.Path(path_type=Path), help="Continue this run.")
@click.option("--seed", type=click.IntRange(min=0), help="Shortcut for --set run.seed=N.")
@click.option("--generations", type=click.IntRange(min=1), help="Shortcut for run.generations.")
@click.option("--population", type=click.IntRange(min=2), help="Shortcut for neat.population.")
@click.option("--trials", type=click.IntRange(min=1), help="Shortcut for run.trials.")
@click.option(
    "--out", type=click.Path(path_type=Path), help="Run directory (default runs/PRESET-sSEED)."
)
@click.option(
    "--set", "overrides", multiple=True, metavar="SECTION.KEY=VALUE", help="Override any value."
)
@click.option("--overwrite", is_flag=True, help="Replace an existing run directory.")
@click.option("--quiet", is_flag=True, help="No progress line.")
@ARCH
def evolve(
    preset: str | None,
    resume_dir: Path | None,
    seed: int | None,
    generations: int | None,
    population: int | None,
    trials: int | None,
    out: Path | None,
    overrides: tuple[str, ...],
    overwrite: bool,
    quiet: bool,
    arch: str,
) -> None:
    """Evolve controllers: `--preset NAME` starts a run, `--resume RUN_DIR` continues one."""
    from swarmtai.config import run_config
    from swarmtai.runs.layout import run_dir_name
    from swarmtai.runs.lifecycle import new_run, resumed_run

    if (preset is None) == (resume_dir is None):
        raise SwarmtaiError("give either --preset NAME or --resume RUN_DIR")
    if resume_dir is not None:
        given = [
            o
            for o, v in (
                ("--seed", seed),
                ("--generations", generations),
                ("--population", population),
                ("--trials", trials),
                ("--out", out),
                ("--set", overrides or None),
            )
            if v is not None
        ]
        if given:
            raise SwarmtaiError(f"--resume uses the run's stored configuration; drop {given[0]}")
        with resumed_run(resume_dir) as run:
            if run.complete:
                total = plural(run.config.run.generations, "generation")
                click.echo(f"{resume_dir} is complete ({total})")
                return
            _run_evolution(run, arch=arch, quiet=quiet)
    else:
        assert preset is not None
        config = run_config(
            preset,
            overrides,
            seed=seed,
            generations=generations,
            population=population,
            trials=trials,
        )
        run_dir = out or Path("runs") / run_dir_name(preset, config.run.seed)
        from swarmtai.sim import backend

        # the folder is checked before Taichi starts (an error exit then has no Taichi threads
        # to tear down: one such exit was seen to crash there), and a backend that cannot start
        # fails before anything is written
        with new_run(
            run_dir, config, overwrite=overwrite, before_writing=lambda: backend.init(arch)
        ) as run:
            _run_evolution(run, arch=arch, quiet=quiet)


def _run_evolution(run: Any, *, arch: str, quiet: bool) -> None:
    """Run or resume with the observers, turning Ctrl-C into a note on how to continue."""
    from swarmtai.evolve import evolve_run
    from swarmtai.observers import make_observers
    from swarmtai.runs.checkpoint import read_checkpoint

    config, run_dir = run.config, run.run_dir
    observers = make_observers(config, run_dir, progress=not quiet)
    try:
        summary = evolve_run(run, arch=arch, observers=observers)
    except OSError as exc:  # a full disk, a quota, a folder made read-only under the run
        stopped = read_checkpoint(run_dir)
        kept = plural(0 if stopped is None else stopped.next_generation, "finished generation")
        where = exc.filename or run_dir
        raise SwarmtaiError(
            f"{exc.strerror or exc} (writing {where}); {run_dir} keeps {kept}: make room, "
            f"then continue with: swarmtai evolve --resume {run_dir}"
        ) from exc
    except KeyboardInterrupt:
        stopped = read_checkpoint(run_dir)
        if stopped is None:
            click.echo("\ninterrupted before the first generation finished", err=True)
        else:
            click.echo(
                f"\ninterrupted: {run_dir} holds "
                f"{plural(stopped.next_generation, 'finished generation')}; continue with: "
                f"swarmtai evolve --resume {run_dir}",
                err=True,
            )
        sys.exit(130)
    best = summary.best_so_far
    click.echo(
        f"run written to {run_dir}: {plural(summary.generations, 'generation')}, best "
        "post-evaluated "
        f"fitness {best:.4f}"
        if best is not None
        else f"run written to {run_dir}"
    )


@cli.command()
@click.argument("target", metavar="RUN_DIR|GENOME.json", type=click.Path(path_type=Path))
@click.option(
    "--generation", type=click.IntRange(min=0), help="Replay this generation's best genome."
)
@click.option(
    "--best",
    "use_best",
    is_flag=True,
    help="Replay the genome with the highest post-evaluated fitness (default).",
)
@click.option("--task", "task_name", help=f"{' or '.join(TASKS)} (for a genome file).")
@click.option("--trials", type=click.IntRange(min=1, max=10_000), default=1, show_default=True)
@PLACEMENT_SEED
@click.option("--steps", type=click.IntRange(min=1), help="Steps per trial (default: the run's).")
@click.option(
    "--rrd", "rrd_path", required=True, type=click.Path(path_type=Path), help="Output recording."
)
@ARCH
def replay(
    target: Path,
    generation: int | None,
    use_best: bool,
    task_name: str | None,
    trials: int,
    seed: int,
    steps: int | None,
    rrd_path: Path,
    arch: str,
) -> None:
    """Re-simulate a genome (of a run, or a genome file) and log its trials to rerun."""
    import dataclasses

    from swarmtai.config import Config
    from swarmtai.neat.genome_json import load_genome
    from swarmtai.replay import REPLAY_TRACE_COPIES
    from swarmtai.replay import replay as run_replay
    from swarmtai.resources import check_batch
    from swarmtai.runs.read import load_run
    from swarmtai.tasks import check_genome, get_task
    from swarmtai.tasks.placement import random_poses
    from swarmtai.world.params import SimParams

    if generation is not None and use_best:
        raise SwarmtaiError("give --generation G or --best, not both")
    if not target.exists():
        raise SwarmtaiError(f"{target} does not exist")
    _check_output_file(rrd_path, "--rrd")
    if target.is_dir():
        run = load_run(target)
        if not run.records:
            raise SwarmtaiError(f"{target} has no finished generation")
        config = Config.from_dict(run.config)
        if task_name is not None and task_name != config.run.task:
            raise SwarmtaiError(f"{target} is a {config.run.task} run, not {task_name}")
        task, params = get_task(config.run.task, config.run.robots), config.sim
        if generation is None:
            generation = int(np.argmax(run.column("post_fitness")))
        genome = run.best_genome(generation)
        title = f"{config.preset or target.name} seed {config.run.seed}, generation {generation}"
        trial_mean = config.run.trial_mean
    else:
        if generation is not None or use_best:
            raise SwarmtaiError("--generation and --best need a run directory")
        if task_name is None:
            raise SwarmtaiError(f"a genome file needs --task {'|'.join(TASKS)}")
        task, params = get_task(task_name), SimParams()
        genome = load_genome(target)
        title = target.stem
        trial_mean = "harmonic"
    check_genome(task, genome, target)
    if steps is not None:
        params = dataclasses.replace(params, steps=steps)
    check_batch(  # the trace, and the recording's columns built from it
        trials,
        task.n_robots,
        params.steps,
        nodes=len(genome.nodes),
        inputs=task.n_inputs,
        trace=True,
        trace_copies=REPLAY_TRACE_COPIES,
    )
    poses = random_poses(
        trials, task.n_robots, params, np.random.default_rng(seed), energy=task.energy
    )
    summary = run_replay(
        genome, task, params, poses, rrd_path, arch=arch, title=title, trial_mean=trial_mean
    )
    click.echo(
        f"replayed {title}: {plural(summary.trials, 'trial')} x {summary.steps} steps, fitness "
        f"{summary.fitness:.4f}; open with: rerun {rrd_path}"
    )


@cli.command()
@click.argument("runs_dir", metavar="RUNS_DIR", type=click.Path(path_type=Path))
@click.option(
    "--out", "out_dir", required=True, type=click.Path(path_type=Path), help="Report folder."
)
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


@cli.command()
@click.argument("target", metavar="RUN_DIR|FOLDER", type=click.Path(path_type=Path))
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


@cli.command()
@click.option("--preset", "presets_", multiple=True, required=True, help="Repeat for several.")
@click.option("--seeds", required=True, help="e.g. 0-29 or 0,3,5-7.")
@click.option("--out", type=click.Path(path_type=Path), default=Path("runs"), show_default=True)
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
    from swarmtai.sweep import Resources, format_rows, parse_seeds
    from swarmtai.sweep import sweep as run_sweep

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


@cli.command()
@click.option(
    "--study",
    type=click.Choice(list(STUDIES)),
    default="quick",
    show_default=True,
    help="; ".join(f"{s.name}: {s.summary}" for s in STUDIES.values()) + " (docs/reproduction.md).",
)
@click.option("--seeds", type=click.IntRange(min=1, max=1000), help="Seeds 0..N-1.")
@click.option("--presets", "presets_", multiple=True, help="Replace the study's presets.")
@click.option("--out", type=click.Path(path_type=Path), help="Default: reproduction-STUDY.")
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

    chosen = select(study, seeds, presets_)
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


@cli.command()
def presets() -> None:
    """List the presets of experiments.toml with a one-line description."""
    from swarmtai.config import experiments_path, preset_size, preset_summaries
    from swarmtai.progress import duration

    rows = preset_summaries()
    sizes = {name: preset_size(name) for name, _ in rows}
    width = max(len(name) for name, _ in rows)
    size_width = max(len(size) for size, _ in sizes.values())
    click.echo(f"{'preset':<{width}}  {'size':<{size_width}}  {'~time':>7}  description")
    for name, description in rows:
        size, seconds = sizes[name]
        click.echo(f"{name:<{width}}  {size:<{size_width}}  {duration(seconds):>7}  {description}")
    click.echo(
        f"({experiments_path()}; ~time: a rough estimate for one run on one CPU core, from "
        "robot-steps measured on evolved populations)"
    )


@cli.group()
def bench() -> None:
    """Benchmarks (throughput, never asserted in tests)."""


@bench.command("sim")
@click.option("--genomes", type=click.IntRange(min=1), default=200, show_default=True)
@click.option("--trials", type=click.IntRange(min=1), default=10, show_default=True)
@click.option("--steps", type=click.IntRange(min=50), default=2500, show_default=True)
@click.option("--reference-worlds", type=click.IntRange(min=1), default=2, show_default=True)
@click.option("--reference-steps", type=click.IntRange(min=1), default=200, show_default=True)
@click.option(
    "--repeats",
    type=click.IntRange(min=1),
    default=3,
    show_default=True,
    help="Timed runs of each Taichi batch; the median counts.",
)
@ONLY_TASKS
@click.option(
    "--population",
    "population_path",
    type=click.Path(path_type=Path),
    help="Also measure these genomes (a population file, such as those in benchmarks/, or a "
    "run directory's latest population), beside as many random ones; --genomes is then their "
    "number.",
)
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
@ARCH
def bench_sim_command(
    genomes: int,
    trials: int,
    steps: int,
    reference_worlds: int,
    reference_steps: int,
    repeats: int,
    tasks: tuple[str, ...],
    population_path: Path | None,
    as_json: bool,
    arch: str,
) -> None:
    """Robot-steps per second of the Taichi step and of the NumPy reference, both tasks."""
    from swarmtai.bench import bench_sim, format_sim, load_evolved, task_of

    evolved = None if population_path is None else load_evolved(population_path)
    if evolved is not None and tasks and task_of(evolved[0]) not in tasks:
        raise SwarmtaiError(f"{population_path} holds {task_of(evolved[0])} genomes")
    result = bench_sim(
        arch=arch,
        genomes=genomes,
        trials=trials,
        steps=steps,
        reference_worlds=reference_worlds,
        reference_steps=reference_steps,
        tasks=tasks or tuple(TASKS),
        repeats=repeats,
        evolved=evolved,
    )
    click.echo(json.dumps(result) if as_json else format_sim(result))


@bench.command("scaling")
@click.option("--steps", type=click.IntRange(min=50), default=500, show_default=True)
@click.option(
    "--task",
    "task_name",
    type=click.Choice(list(TASKS)),
    default=SCALING_TASK,
    show_default=True,
)
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
@ARCH
def bench_scaling_command(steps: int, task_name: str, as_json: bool, arch: str) -> None:
    """Throughput against swarm size (5, 20, 100 robots) and population size (50-2000), and
    the share of each phase of a paper-size generation of the task's phase preset."""
    from swarmtai.bench import bench_scaling, format_scaling

    result = bench_scaling(arch=arch, steps=steps, task_name=task_name)
    click.echo(json.dumps(result) if as_json else format_scaling(result))


@bench.command("behaviours")
@ONLY_TASKS
@click.option("--repeats", type=click.IntRange(min=1), default=2, show_default=True)
@click.option(
    "--benchmarks",
    type=click.Path(path_type=Path),
    default=Path("benchmarks"),
    show_default=True,
    help="The folder of the committed evolved populations, TASK-evolved.json.gz (the "
    "repository's benchmarks/).",
)
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
@ARCH
def bench_behaviours_command(
    tasks: tuple[str, ...], repeats: int, benchmarks: Path, as_json: bool, arch: str
) -> None:
    """What each behaviour measure costs a paper-size generation of the committed evolved
    populations (benchmarks/), against the task's paper measure: simulation, the measure's
    own computation, and novelty against a 1600-row archive."""
    from swarmtai.bench_behaviours import bench_behaviours, format_behaviours

    result = bench_behaviours(
        arch=arch, tasks=tasks or tuple(TASKS), repeats=repeats, benchmarks=benchmarks
    )
    click.echo(json.dumps(result) if as_json else format_behaviours(result))


@bench.command("xor")
@click.option("--runs", type=click.IntRange(min=1), default=20, show_default=True)
@click.option("--generations", type=click.IntRange(min=1), default=150, show_default=True)
@click.option("--population", type=click.IntRange(min=2), default=150, show_default=True)
@click.option(
    "--seed", type=click.IntRange(min=0), default=0, show_default=True, help="Run r uses seed + r."
)
@click.option(
    "--swarm-defaults",
    is_flag=True,
    help="Use the swarm paper's mutation rates (10% x U(-0.5, 0.5)) instead of the NEAT "
    "paper's XOR setup.",
)
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
def bench_xor_command(
    runs: int, generations: int, population: int, seed: int, swarm_defaults: bool, as_json: bool
) -> None:
    """NEAT on XOR (no simulator): success rate and generations to solve."""
    from swarmtai.xor import bench_xor

    result = bench_xor(
        runs, generations, seed, swarm_defaults=swarm_defaults, population=population
    )
    if as_json:
        click.echo(json.dumps(result))
        return
    median = result["median_generations"]
    mean = result["mean_generations"]
    click.echo(
        f"xor ({result['config']}, population {population}): solved "
        f"{round(result['success_rate'] * runs)}/{runs} within {generations} generations; "
        f"median {median if median is not None else '-'}, "
        f"mean {f'{mean:.1f}' if mean is not None else '-'} generations"
    )


@bench.command("random-population")
@click.option(
    "--task",
    "tasks",
    type=click.Choice(list(TASKS)),
    multiple=True,
    help="Task(s) to measure (default: both).",
)
@click.option(
    "--seeds",
    type=click.IntRange(min=1),
    default=3,
    show_default=True,
    help="Seeds 0..N-1, each a run's generation 0.",
)
@click.option("--genomes", type=click.IntRange(min=2), default=200, show_default=True)
@click.option("--trials", type=click.IntRange(min=1), default=10, show_default=True)
@click.option(
    "--set",
    "overrides",
    multiple=True,
    metavar="SECTION.KEY=VALUE",
    help="Override a preset value, e.g. sim.charge_distance=0.02 (repeatable).",
)
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object per task.")
@ARCH
def bench_random_population_command(
    tasks: tuple[str, ...],
    seeds: int,
    genomes: int,
    trials: int,
    overrides: tuple[str, ...],
    as_json: bool,
    arch: str,
) -> None:
    """What random initial populations score: best fitness (paper §3.3: about 0.55 in
    aggregation) and the share of genomes with a survivor (§4.2: about 1% in sharing)."""
    from swarmtai.calibration import format_random_population, random_population

    for name in tasks or tuple(TASKS):
        result = random_population(
            name, seeds=range(seeds), genomes=genomes, trials=trials, overrides=overrides, arch=arch
        )
        click.echo(json.dumps(result) if as_json else format_random_population(result))


def main(argv: list[str] | None = None) -> None:
    """Entry point: run the CLI, turning user errors into one line and exit code 2."""
    try:
        cli.main(args=argv, prog_name="swarmtai", standalone_mode=False)
    except click.exceptions.Exit as exc:
        sys.exit(exc.exit_code)
    except click.exceptions.Abort:
        click.echo("error: aborted", err=True)
        sys.exit(130)
    except click.ClickException as exc:
        click.echo(f"error: {exc.format_message()}", err=True)
        sys.exit(2)
    except StoppedError as exc:  # a sweep or reproduce stopped by Ctrl-C or SIGTERM
        name = "Ctrl-C" if exc.signal == signal.SIGINT else signal.Signals(exc.signal).name
        command = "swarmtai " + " ".join(shlex.quote(a) for a in (argv or sys.argv[1:]))
        click.echo(
            f"\nstopped by {name}: {exc}; to continue, run the same command: {command}", err=True
        )
        sys.exit(128 + exc.signal)
    except SwarmtaiError as exc:
        click.echo(f"error: {exc}", err=True)
        sys.exit(2)
    except OSError as exc:  # a path the user gave: unwritable, full disk, not a folder, ...
        where = f" ({exc.filename})" if exc.filename else ""
        click.echo(f"error: {exc.strerror or exc}{where}", err=True)
        sys.exit(2)
    except MemoryError:
        click.echo("error: out of memory; use a smaller batch", err=True)
        sys.exit(2)
    except RecursionError:
        click.echo("error: an input file is nested too deeply", err=True)
        sys.exit(2)


if __name__ == "__main__":
    main()
