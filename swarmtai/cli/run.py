"""The commands of one run: ``evolve`` (a new or resumed run), ``evaluate`` (a genome's
fitness), ``replay`` (a recording of a run's or a genome's trials), ``save-population`` (a run's
latest population as a population file) and ``presets``."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import click
import numpy as np

from swarmtai.cli.options import ARCH, PLACEMENT_SEED, GivenPath
from swarmtai.errors import SwarmtaiError
from swarmtai.tasks import TASKS
from swarmtai.text import plural
from swarmtai.world.layout import MAX_ROBOTS


@click.command()
@click.argument("genome_path", metavar="GENOME.json", type=GivenPath())
@click.option("--task", "task_name", required=True, help=f"{' or '.join(TASKS)}.")
@click.option("--trials", type=click.IntRange(min=1, max=100_000), default=10, show_default=True)
@PLACEMENT_SEED
@click.option(
    "--poses",
    "poses_path",
    type=GivenPath(),
    help='Fix every trial\'s start: {"robots": [[x, y, theta], ...]}.',
)
@click.option(
    "--trace",
    "trace_path",
    type=GivenPath(),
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
    from swarmtai.assessment import evaluate_genome, sim_params, write_trace
    from swarmtai.fileio import check_output_file
    from swarmtai.neat.genome_json import load_genome
    from swarmtai.tasks import get_task
    from swarmtai.tasks.placement import load_poses

    task = get_task(task_name, robots)
    genome = load_genome(genome_path)
    if trace_path is not None:
        check_output_file(trace_path, "--trace")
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
        assert done.result.trace is not None  # asked for with trace=True
        write_trace(trace_path, done.result.trace)
    if as_json:
        try:
            click.echo(json.dumps(done.to_dict(), allow_nan=False))
        except ValueError:
            raise SwarmtaiError("the evaluation produced a non-finite number") from None
        return
    for line in done.lines():
        click.echo(line)


@click.command()
@click.option("--preset", help="A preset of experiments.toml (see `swarmtai presets`).")
@click.option("--resume", "resume_dir", type=GivenPath(), help="Continue this run.")
@click.option("--seed", type=click.IntRange(min=0), help="Shortcut for --set run.seed=N.")
@click.option("--generations", type=click.IntRange(min=1), help="Shortcut for run.generations.")
@click.option("--population", type=click.IntRange(min=2), help="Shortcut for neat.population.")
@click.option("--trials", type=click.IntRange(min=1), help="Shortcut for run.trials.")
@click.option("--out", type=GivenPath(), help="Run directory (default runs/PRESET-sSEED).")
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
    from swarmtai.evolve import refuse_on_resume, started_run
    from swarmtai.runs.lifecycle import resumed_run

    if (preset is None) == (resume_dir is None):
        raise SwarmtaiError("give either --preset NAME or --resume RUN_DIR")
    if resume_dir is not None:
        refuse_on_resume(
            {
                "--seed": seed,
                "--generations": generations,
                "--population": population,
                "--trials": trials,
                "--out": out,
                "--set": overrides or None,
            }
        )
        with resumed_run(resume_dir) as run:
            if run.complete:
                total = plural(run.config.run.generations, "generation")
                click.echo(f"{resume_dir} is complete ({total})")
                return
            _run_evolution(run, arch=arch, quiet=quiet)
        return
    assert preset is not None
    with started_run(
        preset,
        out,
        seed=seed,
        generations=generations,
        population=population,
        trials=trials,
        overrides=overrides,
        overwrite=overwrite,
        arch=arch,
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


@click.command()
@click.argument("target", metavar="RUN_DIR|GENOME.json", type=GivenPath())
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
@click.option("--rrd", "rrd_path", required=True, type=GivenPath(), help="Output recording.")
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
    from swarmtai.fileio import check_output_file
    from swarmtai.replay import REPLAY_TRACE_COPIES, replay_target
    from swarmtai.replay import replay as run_replay
    from swarmtai.resources import check_batch
    from swarmtai.tasks.placement import random_poses

    check_output_file(rrd_path, "--rrd")
    chosen = replay_target(
        target, generation=generation, best=use_best, task_name=task_name, steps=steps
    )
    task, params, genome, title = chosen.task, chosen.params, chosen.genome, chosen.title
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
        genome, task, params, poses, rrd_path, arch=arch, title=title, trial_mean=chosen.trial_mean
    )
    click.echo(
        f"replayed {title}: {plural(summary.trials, 'trial')} x {summary.steps} steps, fitness "
        f"{summary.fitness:.4f}; open with: rerun {rrd_path}"
    )


@click.command()
def presets() -> None:
    """List the presets of experiments.toml with a one-line description."""
    from swarmtai.config import preset_size
    from swarmtai.presets import experiments_path, preset_summaries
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


@click.command("save-population")
@click.argument("run_dir", metavar="RUN_DIR", type=GivenPath())
@click.argument("out", metavar="OUT.json.gz", type=GivenPath())
@click.option("--overwrite", is_flag=True, help="Replace OUT if it exists.")
def save_population(run_dir: Path, out: Path, overwrite: bool) -> None:
    """Save a run's latest population (its checkpoint's genomes) as a population file, which
    `swarmtai bench sim --population OUT` measures."""
    from swarmtai.bench import save_run_population

    saved = save_run_population(run_dir, out, overwrite=overwrite)
    click.echo(f"{saved} -> {out}")
