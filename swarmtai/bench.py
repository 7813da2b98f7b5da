"""``swarmtai bench sim``: throughput of the Taichi step beside the NumPy reference.

Both run the same work: the paper's batch (200 genomes x 10 trials x 2500 steps) of random
initial fully connected genomes. The reference is far slower, so it runs a slice of that batch
(``reference_worlds`` worlds x ``reference_steps`` steps) and its rate is robot-steps per second
of that slice. Two populations are measured, because dead and stopped robots are cheap:

- ``random``: random initial genomes, the normal energy model (the figure the targets quote);
- ``moving``: the same genomes with the stop output disabled (o2 bias -10) and no energy drain,
  so every robot stays alive and drives for the whole trial.

With ``--population FILE`` (a population file, e.g. ``benchmarks/sharing-evolved.json.gz``, or a
run directory, whose checkpoint holds its latest population) a third, ``evolved``, is measured:
those genomes, on their task, beside random genomes of the same number in the same process,
which is where real runs spend their time (recurrent, grown networks whose robots live).
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path
from typing import Any

import numpy as np

from swarmtai.neat.genome import Genome, fully_connected
from swarmtai.neat.phenotype import compile_genome, flatten
from swarmtai.sim import reference
from swarmtai.tasks import SCALING_TASK, TASKS, get_task
from swarmtai.tasks.placement import random_poses
from swarmtai.world.params import SimParams


def _never_stop(genome: Genome) -> Genome:
    """The genome with its stop output's bias set to -10 (o2 = sigmoid(-10) < 0.5)."""
    stop_id = genome.n_inputs + 2
    nodes = tuple(
        dataclasses.replace(n, bias=-10.0) if n.id == stop_id else n for n in genome.nodes
    )
    return dataclasses.replace(genome, nodes=nodes)


def cases(genomes: list[Genome], params: SimParams) -> dict[str, tuple[list[Genome], SimParams]]:
    """The two benchmarked populations: ``random`` as given, and ``moving``, the same genomes
    that never stop, with no energy drain, so every robot lives and drives the whole trial."""
    moving = dataclasses.replace(params, drain_idle=0.0, drain_motor=0.0)
    return {"random": (genomes, params), "moving": ([_never_stop(g) for g in genomes], moving)}


def bench_sim(
    *,
    arch: str = "cpu",
    genomes: int = 200,
    trials: int = 10,
    steps: int = 2500,
    reference_worlds: int = 2,
    reference_steps: int = 200,
    seed: int = 0,
    tasks: tuple[str, ...] = tuple(TASKS),
    repeats: int = 3,
    evolved: list[Genome] | None = None,
) -> dict[str, Any]:
    """Measure robot-steps per second of both simulators on both tasks (see module docstring).
    The Taichi batch runs ``repeats`` times and its rate is that of the median run (a shared
    machine's slow moments skew a single run); every run's seconds are kept. ``evolved``
    (genomes of one task) adds the ``evolved`` case on that task only, with as many random
    genomes beside it. What cannot fit in memory or would take more than an hour is refused
    first (:func:`check_bench_fits`)."""
    if repeats < 1:
        raise ValueError(f"repeats must be at least 1, not {repeats}")
    from swarmtai.sim.taichi_sim import TaichiSimulator

    check_bench_fits(
        tasks=tasks,
        genomes=genomes,
        trials=trials,
        steps=steps,
        repeats=repeats,
        reference_worlds=reference_worlds,
        reference_steps=reference_steps,
        evolved=evolved,
    )
    if evolved is not None:
        tasks = (task_of(evolved[0]),)
        genomes = len(evolved)
    out: dict[str, Any] = {
        "arch": arch,
        "genomes": genomes,
        "trials": trials,
        "steps": steps,
        "reference_worlds": reference_worlds,
        "reference_steps": reference_steps,
        "repeats": repeats,
    }
    for name in tasks:
        task = get_task(name)
        params = SimParams(steps=steps)
        rng = np.random.default_rng(seed)
        population: list[Genome] = [
            fully_connected(task.n_inputs, task.n_outputs, rng) for _ in range(genomes)
        ]
        poses = random_poses(trials, task.n_robots, params, rng, energy=task.energy)
        row: dict[str, Any] = {"robots": task.n_robots}
        measured = cases(population, params)
        if evolved is not None:
            measured["evolved"] = (evolved, params)
        for case, (members, case_params) in measured.items():
            phenotypes = [compile_genome(g) for g in members]
            batch = flatten(phenotypes)
            sim = TaichiSimulator(task, case_params, arch=arch)
            runs = _timed_runs(sim, batch, poses, steps, repeats)
            seconds = float(np.median(runs))
            work = genomes * trials * task.n_robots * steps
            rate = work / seconds
            n_ref_genomes = max(1, reference_worlds // trials)
            ref_trials = min(trials, reference_worlds)
            start = time.perf_counter()
            reference.simulate(
                task,
                case_params,
                phenotypes[:n_ref_genomes],
                poses[:ref_trials],
                steps=reference_steps,
            )
            ref_seconds = time.perf_counter() - start
            ref_rate = n_ref_genomes * ref_trials * task.n_robots * reference_steps / ref_seconds
            prefix = "" if case == "random" else f"{case}_"
            row[f"{prefix}taichi_robot_steps_per_s"] = rate
            row[f"{prefix}reference_robot_steps_per_s"] = ref_rate
            row[f"{prefix}ratio"] = rate / ref_rate
            row[f"{prefix}taichi_seconds"] = seconds
            row[f"{prefix}taichi_seconds_runs"] = runs
        if evolved is not None:
            row["evolved_vs_random"] = (
                row["evolved_taichi_robot_steps_per_s"] / row["taichi_robot_steps_per_s"]
            )
        out[name] = row
    return out


def task_of(genome: Genome) -> str:
    """The registered task whose sensors and actuators match the genome's inputs and outputs."""
    from swarmtai.errors import SwarmtaiError

    for name in TASKS:
        task = get_task(name)
        if (task.n_inputs, task.n_outputs) == (genome.n_inputs, genome.n_outputs):
            return name
    raise SwarmtaiError(
        f"no task has {genome.n_inputs} inputs and {genome.n_outputs} outputs, as these genomes"
    )


def load_evolved(path: Path) -> list[Genome]:
    """The genomes of a population file, or a run directory's latest population (from its
    checkpoint)."""
    from swarmtai.errors import SwarmtaiError
    from swarmtai.neat.genome_json import genomes_from_list, load_population
    from swarmtai.runs.checkpoint import read_checkpoint
    from swarmtai.runs.safety import is_run_dir

    if path.is_dir():
        checkpoint = read_checkpoint(path) if is_run_dir(path) else None
        if checkpoint is None:
            raise SwarmtaiError(f"{path} is not a run directory with a finished generation")
        population = checkpoint.population
        genomes = population.get("genomes") if isinstance(population, dict) else None
        return genomes_from_list(genomes, f"{path}'s checkpoint")
    return load_population(path)


def save_run_population(run_dir: Path, out: Path, *, overwrite: bool = False) -> str:
    """Write ``run_dir``'s latest population (its checkpoint's genomes) as a population file
    ``out`` that :func:`load_evolved` and ``bench sim --population`` read; return what the
    file records as its source (preset, seed, generation and the run's sizes). An existing
    ``out`` is replaced only with ``overwrite``; nothing is written when anything is wrong."""
    from swarmtai.errors import SwarmtaiError
    from swarmtai.fileio import check_output_file
    from swarmtai.neat.genome_json import save_population
    from swarmtai.runs.checkpoint import read_checkpoint
    from swarmtai.runs.read import load_run

    check_output_file(out, "OUT")
    if out.exists() and not overwrite:
        raise SwarmtaiError(f"{out} exists; give --overwrite to replace it")
    genomes = load_evolved(run_dir)
    checkpoint = read_checkpoint(run_dir)
    assert checkpoint is not None  # load_evolved refused a run without one
    config = load_run(run_dir).config
    source = (
        f"{config.get('preset') or run_dir.name} seed {config['run']['seed']}, generation "
        f"{checkpoint.generation} (population {config['neat']['population']} x "
        f"{config['run']['trials']} trials x {config['sim']['steps']} steps)"
    )
    save_population(out, genomes, source)
    return f"{len(genomes)} genomes of {source}"


def load_task_population(path: Path, task_name: str) -> list[Genome]:
    """:func:`load_evolved`, refused unless its genomes are ``task_name``'s."""
    from swarmtai.errors import SwarmtaiError

    population = load_evolved(path)
    found = task_of(population[0])
    if found != task_name:
        raise SwarmtaiError(f"{path} holds {found} genomes, not {task_name} genomes")
    return population


SECONDS_PER_GENE_STEP = 1e-9
"""What one node or connection gene adds to a Taichi robot-step on one CPU thread: 20 genomes
of 20000 hidden nodes and 40000 connections ran at 0.02 M robot-steps/s (sharing, on this
project's 2-core development machine), where fully connected ones run at 4-18 M/s."""
REFERENCE_SECONDS_PER_GENE_STEP = 1.7e-6
"""The same for the NumPy reference: 0.01 k robot-steps/s for those genomes."""
MAX_BENCH_SECONDS = 3600.0
"""The longest estimated time ``bench sim`` starts on an evolved population."""


def check_bench_fits(
    *,
    tasks: tuple[str, ...],
    genomes: int,
    trials: int,
    steps: int,
    repeats: int,
    reference_worlds: int,
    reference_steps: int,
    evolved: list[Genome] | None = None,
) -> None:
    """Refuse a ``bench sim`` whose batches cannot fit in memory (an evolved population's
    largest network, for every genome, as the flattened batch lays it out) or whose
    measurement would take more than :data:`MAX_BENCH_SECONDS`: robot-steps x the task's time
    per robot-step and the time per gene, in Taichi (every timed run and the compiling one)
    and in the reference, for the random and moving cases (fully connected genomes) and the
    evolved one; before anything is compiled."""
    from swarmtai.errors import SwarmtaiError
    from swarmtai.progress import duration
    from swarmtai.resources import check_batch

    if evolved is not None:
        tasks, genomes = (task_of(evolved[0]),), len(evolved)
    seconds = 0.0
    for name in tasks:
        task = get_task(name)
        full = task.n_inputs * task.n_outputs + task.n_inputs + task.n_outputs
        cases_genes: list[float] = [full, full]
        if evolved is not None:
            nodes = max(len(g.nodes) for g in evolved)
            check_batch(genomes * trials, task.n_robots, 1, nodes=nodes, inputs=task.n_inputs)
            cases_genes.append(sum(len(g.nodes) + len(g.connections) for g in evolved) / genomes)
        robot_steps = genomes * trials * task.n_robots * steps * (repeats + 1)
        reference_robot_steps = reference_worlds * task.n_robots * reference_steps
        for genes in cases_genes:
            seconds += robot_steps * (task.seconds_per_robot_step + genes * SECONDS_PER_GENE_STEP)
            seconds += reference_robot_steps * genes * REFERENCE_SECONDS_PER_GENE_STEP
    if seconds > MAX_BENCH_SECONDS:
        raise SwarmtaiError(
            f"this benchmark would take about {duration(seconds)} ({genomes} genomes x {trials} "
            f"trials x {steps} steps x {repeats} repeats, {reference_worlds} x {reference_steps} "
            "in the reference); use fewer genomes, trials, steps, repeats or reference steps"
        )


def format_sim(result: dict[str, Any]) -> str:
    """A human-readable table of :func:`bench_sim`'s result."""
    lines = [
        f"bench sim on {result['arch']}: {result['genomes']} genomes x {result['trials']} trials "
        f"x {result['steps']} steps, median of {result['repeats']} runs (reference: "
        f"{result['reference_worlds']} worlds x {result['reference_steps']} steps)",
        f"{'task':<12}{'case':<8}{'taichi M/s':>12}{'reference k/s':>15}{'ratio':>9}{'seconds':>9}",
    ]
    for name in TASKS:
        if name not in result:
            continue
        row = result[name]
        for case, prefix in (("random", ""), ("moving", "moving_"), ("evolved", "evolved_")):
            if prefix + "ratio" not in row:
                continue
            lines.append(
                f"{name:<12}{case:<8}{row[prefix + 'taichi_robot_steps_per_s'] / 1e6:>12.2f}"
                f"{row[prefix + 'reference_robot_steps_per_s'] / 1e3:>15.2f}"
                f"{row[prefix + 'ratio']:>9.0f}{row[prefix + 'taichi_seconds']:>9.2f}"
            )
        if "evolved_vs_random" in row:
            lines.append(f"{name:<12}evolved / random: {row['evolved_vs_random']:.2f}")
    return "\n".join(lines)


def _timed_runs(sim: Any, batch: Any, poses: np.ndarray, steps: int, repeats: int) -> list[float]:
    """Seconds of ``repeats`` simulator calls, after a compiling (or cache-loading) warm-up."""
    sim.run(batch, poses, steps=2)
    runs = []
    for _ in range(repeats):
        start = time.perf_counter()
        sim.run(batch, poses, steps=steps)
        runs.append(time.perf_counter() - start)
    return runs


def _rate(sim: Any, batch: Any, poses: np.ndarray, steps: int) -> float:
    """Robot-steps per second of one simulator call (after a compiling warm-up call)."""
    (seconds,) = _timed_runs(sim, batch, poses, steps, 1)
    return batch.n_genomes * poses.shape[0] * poses.shape[1] * steps / seconds


def bench_scaling(
    *,
    arch: str = "cpu",
    robots: tuple[int, ...] = (5, 20, 100),
    populations: tuple[int, ...] = (50, 200, 1000, 2000),
    steps: int = 500,
    phase_generations: int = 2,
    seed: int = 0,
    task_name: str = SCALING_TASK,
) -> dict[str, Any]:
    """Throughput against swarm size and population size on task ``task_name``, and the share
    of each phase of a paper-size generation of the task's ``phase_preset`` (the last of
    ``phase_generations``).

    Swarm size: 200 worlds (100 genomes x 2 trials), ``steps`` steps, both populations of
    :func:`bench_sim` (random; moving, which never stops or dies). Population: G genomes x 10
    trials of the task's swarm, random genomes.
    """
    import tempfile
    from pathlib import Path

    from swarmtai.config import build_config
    from swarmtai.evolve import evolve
    from swarmtai.observers import RerunObserver
    from swarmtai.sim.taichi_sim import TaichiSimulator

    preset = get_task(task_name).phase_preset
    out: dict[str, Any] = {
        "arch": arch,
        "task": task_name,
        "steps": steps,
        "robots": [],
        "populations": [],
        "phase_preset": preset,
    }
    rng = np.random.default_rng(seed)
    for n in robots:
        task = get_task(task_name, n)
        params = SimParams()
        genomes = [fully_connected(task.n_inputs, task.n_outputs, rng) for _ in range(100)]
        poses = random_poses(2, n, params, rng, energy=task.energy)
        row: dict[str, float] = {"robots": n}
        for case, (members, case_params) in cases(genomes, params).items():
            batch = flatten([compile_genome(g) for g in members])
            row[f"{case}_robot_steps_per_s"] = _rate(
                TaichiSimulator(task, case_params, arch=arch), batch, poses, steps
            )
        out["robots"].append(row)
    task = get_task(task_name)
    sim = TaichiSimulator(task, SimParams(), arch=arch)
    for size in populations:
        genomes = [fully_connected(task.n_inputs, task.n_outputs, rng) for _ in range(size)]
        poses = random_poses(10, task.n_robots, SimParams(), rng, energy=task.energy)
        batch = flatten([compile_genome(g) for g in genomes])
        out["populations"].append(
            {"genomes": size, "robot_steps_per_s": _rate(sim, batch, poses, steps)}
        )
    config = build_config(preset, [], {"run.generations": phase_generations})
    with tempfile.TemporaryDirectory() as tmp:
        run_dir = Path(tmp) / "run"
        run_dir.mkdir()
        evolve(config, run_dir, arch=arch, observers=[RerunObserver(run_dir)])
        from swarmtai.runs.read import read_records

        seconds = read_records(run_dir)[-1]["seconds"]
    total = seconds["total"]
    out["phases"] = {
        "generation_seconds": total,
        "share": {k: v / total for k, v in seconds.items() if k != "total"},
        "neat_compile_novelty_share": (seconds["neat"] + seconds["compile"] + seconds["novelty"])
        / total,
    }
    small, large = out["robots"][0], out["robots"][-1]
    out["per_robot_slowdown"] = {
        case: small[f"{case}_robot_steps_per_s"] / large[f"{case}_robot_steps_per_s"]
        for case in ("random", "moving")
    }
    return out


def format_scaling(result: dict[str, Any]) -> str:
    """A human-readable table of :func:`bench_scaling`'s result."""
    lines = [
        f"bench scaling, {result['task']}, on {result['arch']} ({result['steps']} steps per trial)",
        "",
    ]
    lines.append(f"{'robots/arena':<14}{'random M/s':>12}{'moving M/s':>12}")
    for row in result["robots"]:
        lines.append(
            f"{row['robots']:<14}{row['random_robot_steps_per_s'] / 1e6:>12.2f}"
            f"{row['moving_robot_steps_per_s'] / 1e6:>12.2f}"
        )
    slow = result["per_robot_slowdown"]
    lines.append(
        f"per-robot throughput, smallest / largest swarm: random {slow['random']:.2f}x, "
        f"moving {slow['moving']:.2f}x"
    )
    lines += ["", f"{'genomes x 10 trials':<20}{'M robot-steps/s':>16}"]
    for row in result["populations"]:
        lines.append(f"{row['genomes']:<20}{row['robot_steps_per_s'] / 1e6:>16.2f}")
    phases = result["phases"]
    lines += [
        "",
        f"{result['phase_preset']} generation (200 x 10 trials): "
        f"{phases['generation_seconds']:.2f} s",
    ]
    for name, share in phases["share"].items():
        lines.append(f"  {name:<16}{100 * share:>6.1f} %")
    lines.append(f"  NEAT + compile + novelty: {100 * phases['neat_compile_novelty_share']:.1f} %")
    return "\n".join(lines)
