"""``swarmtai bench``: the throughput benchmarks (simulator, scaling, behaviour measures, XOR)
and what random populations score (docs/performance.md; never asserted in tests)."""

from __future__ import annotations

import json
from pathlib import Path

import click

from swarmtai.cli.options import ARCH, ONLY_TASKS, GivenPath
from swarmtai.errors import SwarmtaiError
from swarmtai.tasks import SCALING_TASK, TASKS


@click.group()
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
    type=GivenPath(),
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


@bench.command("compare")
@click.argument("checkouts", nargs=-1, required=True, type=GivenPath(file_okay=False))
@click.option("--genomes", type=click.IntRange(min=1), default=200, show_default=True)
@click.option("--trials", type=click.IntRange(min=1), default=10, show_default=True)
@click.option("--steps", type=click.IntRange(min=50), default=1000, show_default=True)
@click.option(
    "--rounds",
    type=click.IntRange(min=1),
    default=6,
    show_default=True,
    help="Timings of each checkout, taken in turn; the medians count.",
)
@ONLY_TASKS
@click.option(
    "--population",
    "population_path",
    type=GivenPath(),
    help="Also time these genomes (as bench sim --population).",
)
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
@ARCH
def bench_compare_command(
    checkouts: tuple[Path, ...],
    genomes: int,
    trials: int,
    steps: int,
    rounds: int,
    tasks: tuple[str, ...],
    population_path: Path | None,
    as_json: bool,
    arch: str,
) -> None:
    """The simulator of several checkouts (the first is the baseline), timed in turn round
    after round by each one's own `bench sim`: median rates and paired ratios."""
    import dataclasses

    from swarmtai.bench_compare import BenchSize, compare, format_comparison

    size = BenchSize(genomes, trials, steps, population_path, arch)
    rows = compare(checkouts, size, tasks=tasks or tuple(TASKS), rounds=rounds)
    if as_json:
        click.echo(json.dumps([dataclasses.asdict(r) for r in rows]))
    else:
        click.echo(format_comparison(rows, checkouts))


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
    type=GivenPath(),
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
