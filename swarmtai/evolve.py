"""The evolution loop: the one module that joins NEAT, scoring and the simulator.

One generation g (paper §3.2, §4.2, §5; docs/evolution.md):

1. ask NEAT for the population and compile it;
2. evaluate every genome in ``run.trials`` trials in one batched simulator call, with trial
   placements drawn from ``default_rng([seed, g, 0])``: each genome its own ``run.trials``
   placements, drawn in population order, as the original code gives every evaluation fresh
   ones (``run.placements = "individual"``), or the same ``run.trials`` for every genome
   (``"shared"``);
3. score (fitness, random, novelty, PMCNS or scalarization) and tell NEAT;
4. post-evaluate the generation's highest-fitness individual in ``run.post_trials`` fresh trials
   (placements from ``default_rng([seed, g, 1])``); its harmonic mean is ``post_fitness`` and the
   running maximum ``best_so_far``;
5. hand the generation to the observers (rerun, progress), write its files and the checkpoint.

NEAT draws from ``default_rng([seed, 0])`` and the scoring modes (random scores, archive
additions) from ``default_rng([seed, 1])``; both generators' states are checkpointed, so a
resumed run continues exactly as if it had never stopped.
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from swarmtai.behaviours.values import from_arrays, to_arrays
from swarmtai.config import Config, run_config
from swarmtai.errors import SwarmtaiError
from swarmtai.evaluation import evaluate_phenotypes
from swarmtai.interrupt import deferred_interrupt
from swarmtai.neat.genome import Genome
from swarmtai.neat.genome_json import load_genome
from swarmtai.neat.phenotype import compile_genome
from swarmtai.neat.population import Population
from swarmtai.runs.checkpoint import Checkpoint
from swarmtai.runs.layout import best_path, population_path, read_npz, run_dir_name
from swarmtai.runs.lifecycle import OpenRun, discard_after, new_run, resumed_run
from swarmtai.runs.read import read_records
from swarmtai.runs.safety import write_run_config
from swarmtai.runs.writer import RunWriter
from swarmtai.search.novelty import Archive
from swarmtai.search.strategies import Generation
from swarmtai.tasks import get_task
from swarmtai.tasks.base import Task
from swarmtai.tasks.placement import random_poses


@dataclass
class GenerationData:
    """What observers receive for one generation."""

    record: dict[str, Any]
    fitness: npt.NDArray[np.float64]
    scores: npt.NDArray[np.float64]
    behaviours: dict[str, Any]
    """Name -> (P, D) vectors or sparse counts (swarmtai.behaviours.values)."""
    best_genome: Genome | None = None
    trajectory: npt.NDArray[np.float32] | None = None
    """(steps + 1, robots, 3) poses of the best genome in one trial, every few generations."""


@dataclass
class RunInfo:
    """What observers receive when the loop starts."""

    config: Config
    run_dir: Path
    start_generation: int
    history: list[GenerationData] = field(default_factory=list)
    """Generations finished before a resume (records and behaviours, no trajectories)."""


class Observer(Protocol):
    """An observer of the loop (rerun recording, progress bar); the loop never depends on one."""

    wants_trajectories: bool

    def start(self, info: RunInfo) -> None:
        """Called once before the first generation (after resuming, with the history)."""

    def generation(self, data: GenerationData) -> None:
        """Called for every finished generation, before its files are written."""

    def finish(self, summary: Summary) -> None:
        """Called once when the last generation is done."""

    def close(self) -> None:
        """Called once when the loop ends, finished or stopped by an error or an interrupt:
        release what it holds (the recording's file), so that a resume in the same process
        is not written over by a stream left open."""


@dataclass(frozen=True)
class Summary:
    run_dir: Path
    generations: int
    best_so_far: float | None
    last: dict[str, Any] | None


class PhaseTimer:
    """Wall time per phase of a generation: ``lap(phase)`` charges the time since the last lap."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}
        self.clock = time.perf_counter()

    def lap(self, phase: str) -> None:
        now = time.perf_counter()
        self.seconds[phase] = self.seconds.get(phase, 0.0) + now - self.clock
        self.clock = now


TRIALS, POST_TRIALS, TRAJECTORY = 0, 1, 2
"""Placement streams of a generation: its trials, its post-evaluation, the logged trajectory."""


def seed_rng(seed: int, *stream: int) -> np.random.Generator:
    return np.random.default_rng([seed, *stream])


def stream_poses(
    config: Config, task: Task, generation: int, stream: int, trials: int
) -> npt.NDArray[np.float64]:
    """``trials`` placements (trials, R, 3) of one stream of a generation, drawn in order from
    ``default_rng([seed, generation, stream])``."""
    rng = seed_rng(config.run.seed, generation, stream)
    return random_poses(trials, task.n_robots, config.sim, rng, energy=task.energy)


def trial_poses(
    config: Config, task: Task, generation: int, n_genomes: int
) -> npt.NDArray[np.float64]:
    """The generation's trial placements: (P, T, R, 3), each individual its own T fresh
    placements in population order (``run.placements = "individual"``, as every evaluation of
    the original code draws its own), or (T, R, 3) shared by all (``"shared"``)."""
    trials = config.run.trials
    if config.run.placements == "shared":
        return stream_poses(config, task, generation, TRIALS, trials)
    own = stream_poses(config, task, generation, TRIALS, n_genomes * trials)
    return own.reshape(n_genomes, trials, *own.shape[1:])


def write_config(run_dir: Path, config: Config) -> None:
    """Write config.toml and the run marker (with the configuration's hash)."""
    import tomli_w

    run_dir.mkdir(parents=True, exist_ok=True)
    write_run_config(run_dir, tomli_w.dumps(config.to_dict()))


def logs_trajectory(config: Config, generation: int) -> bool:
    """Whether the best genome's trajectory is recorded in this generation."""
    every = config.log.trajectories_every
    return bool(every) and (generation % every == 0 or generation == config.run.generations - 1)


def best_trajectory(
    simulator: Any, config: Config, task: Task, generation: int, genome: Genome
) -> npt.NDArray[np.float32]:
    """(steps + 1, robots, 3) poses of ``genome`` in the generation's trajectory trial."""
    start_pose = stream_poses(config, task, generation, TRAJECTORY, 1)
    traced = simulator.run([compile_genome(genome)], start_pose, trace=True).trace
    assert traced is not None
    return traced.pose[0, 0]


def _history(
    run_dir: Path,
    records: list[dict[str, Any]],
    names: Sequence[str],
    trajectory: Any = None,
) -> list[GenerationData]:
    """The finished generations of a resumed run, for the observers. ``trajectory(g,
    genome)``, when given, re-simulates the trajectories logged before the interruption (the
    simulation is deterministic, so they are the ones the first invocation logged)."""
    out = []
    for record in records:
        g = record["generation"]
        pop = read_npz(population_path(run_dir, g))
        path = None if trajectory is None else trajectory(g, load_genome(best_path(run_dir, g)))
        out.append(
            GenerationData(
                record=record,
                fitness=pop["fitness"],
                scores=pop["score"],
                behaviours={n: from_arrays(pop, f"behaviour_{n}") for n in names},
                trajectory=path,
            )
        )
    return out


def run_behaviours(config: Config) -> tuple[str, ...]:
    """The behaviours a run stores per individual: its task's own (the paper's, for every run)
    and its ``search.behaviour`` when that is a measure of its own (the generic measures)."""
    task = get_task(config.run.task, config.run.robots)
    names = tuple(task.behaviour_names)
    if config.search.behaviour not in names:
        names = (*names, config.search.behaviour)
    return names


def evolve(
    config: Config,
    run_dir: Path,
    *,
    arch: str = "cpu",
    resume: bool = False,
    observers: Sequence[Observer] = (),
) -> Summary:
    """Run (or resume) the evolution described by ``config`` in ``run_dir``: the run lifecycle
    (:func:`swarmtai.runs.new_run`, :func:`swarmtai.runs.resumed_run`) around
    :func:`evolve_run`. A resume must be given the configuration the run holds."""
    if not resume:
        with new_run(run_dir, config) as run:
            return evolve_run(run, arch=arch, observers=observers)
    with resumed_run(run_dir) as run:
        if run.config != config:
            raise SwarmtaiError(f"{run_dir} holds another configuration than the one given")
        return evolve_run(run, arch=arch, observers=observers)


def evolve_run(run: OpenRun, *, arch: str = "cpu", observers: Sequence[Observer] = ()) -> Summary:
    """Run an open run (one this process holds, validated) from its checkpoint, or from the
    start, to its last generation (module docstring); every observer is closed at the end,
    however the loop ends."""
    try:
        return _generations(run, arch=arch, observers=observers)
    finally:
        for obs in observers:
            obs.close()


def _generations(run: OpenRun, *, arch: str, observers: Sequence[Observer]) -> Summary:
    """:func:`evolve_run`'s loop, the observers left open."""
    from swarmtai.sim.taichi_sim import TaichiSimulator

    config, run_dir, checkpoint = run.config, run.run_dir, run.checkpoint
    seed = config.run.seed
    task = get_task(config.run.task, config.run.robots)
    s = config.search
    strategy = s.strategy(config.run.generations)
    measure, options = strategy.context.measure, strategy.context.behaviour_options
    states = measure.sampling(options)  # the kernel's state accumulators it needs
    simulator = TaichiSimulator(task, config.sim, arch=arch, states=states)  # bad --arch fails
    names = run_behaviours(config)
    if checkpoint is None:
        write_config(run_dir, config)
    start = run.start
    discard_after(run_dir, start - 1)
    if checkpoint is None:
        population = Population(task.n_inputs, task.n_outputs, config.neat, seed_rng(seed, 0))
        scoring_rng = seed_rng(seed, 1)
        best_so_far: float | None = None
        evaluations = 0
    else:  # every field was checked by runs.validate_resume
        population = Population.from_dict(checkpoint.population)
        scoring_rng = np.random.default_rng()
        scoring_rng.bit_generator.state = checkpoint.scoring_rng
        best_so_far = checkpoint.best_so_far
        evaluations = checkpoint.evaluations
        kept = None
        if checkpoint.archive_size > 0:  # a strategy that keeps an archive
            kept = Archive.from_arrays(read_npz(run_dir / "archive.npz"))  # validated
            kept.truncate(checkpoint.archive_size)  # rows of discarded generations dropped
        strategy.restore(checkpoint.strategy_state(type(strategy)), kept)
    wants_trajectories = any(o.wants_trajectories for o in observers)

    def trajectory(g: int, genome: Genome) -> npt.NDArray[np.float32] | None:
        if not logs_trajectory(config, g):
            return None
        return best_trajectory(simulator, config, task, g, genome)

    history = []
    if observers:
        rebuild = trajectory if wants_trajectories else None
        history = _history(run_dir, read_records(run_dir), names, rebuild)
    info = RunInfo(config, run_dir, start, history)
    for obs in observers:
        obs.start(info)
    writer = RunWriter(run_dir)

    record: dict[str, Any] | None = info.history[-1].record if info.history else None
    for g in range(start, config.run.generations):
        timer = PhaseTimer()
        seconds, lap = timer.seconds, timer.lap

        genomes = strategy.ask(population)
        lap("neat")
        phenotypes = [compile_genome(genome) for genome in genomes]
        lap("compile")
        ev = evaluate_phenotypes(
            task,
            simulator,
            phenotypes,
            trial_poses(config, task, g, len(genomes)),
            trial_mean=config.run.trial_mean,
        )
        behaviours: dict[str, Any] = dict(ev.behaviours)
        if not measure.stored:  # a measure of its own accumulators, computed for this run only
            behaviours[s.behaviour] = measure.describe(task, ev.result, config.sim, options)
        lap("simulation")
        generation = Generation(g, ev.fitness, behaviours[s.behaviour], genomes)
        scores = strategy.score(generation, scoring_rng)
        lap("novelty")
        best = int(np.argmax(ev.fitness))
        post_poses = stream_poses(config, task, g, POST_TRIALS, config.run.post_trials)
        post = float(
            evaluate_phenotypes(
                task, simulator, [phenotypes[best]], post_poses, trial_mean=config.run.trial_mean
            ).fitness[0]
        )
        best_so_far = post if best_so_far is None else max(best_so_far, post)
        lap("post_evaluation")
        species = strategy.tell(population, scores)
        lap("neat")
        evaluations += len(genomes)
        archive_size = len(strategy.archive) if strategy.archive is not None else 0
        complexity = np.array([genome.complexity for genome in genomes])
        path = trajectory(g, genomes[best]) if wants_trajectories else None
        record = {
            "generation": g,
            "best_fitness": float(ev.fitness[best]),
            "mean_fitness": float(ev.fitness.mean()),
            "post_fitness": post,
            "best_so_far": best_so_far,
            **strategy.record(),
            "archive_size": archive_size,
            "species": species,
            "best_complexity": int(complexity[best]),
            "min_complexity": int(complexity.min()),
            "evaluations": evaluations,
            "seconds": seconds,
        }
        data = GenerationData(record, ev.fitness, scores, behaviours, genomes[best], path)
        for obs in observers:
            obs.generation(data)
        lap("logging")
        pop_arrays: dict[str, npt.NDArray[Any]] = {
            "fitness": ev.fitness,
            "score": np.asarray(scores, np.float64),
            "complexity": complexity.astype(np.int64),
        }
        for n, b in behaviours.items():
            pop_arrays.update(to_arrays(b, f"behaviour_{n}"))
        archive = None if strategy.archive is None else strategy.archive.to_arrays()
        seconds["total"] = sum(seconds.values())
        with deferred_interrupt():
            writer.write_generation(
                g,
                record,
                pop_arrays,
                genomes[best],
                archive,
                Checkpoint(
                    generation=g,
                    population=population.to_dict(),
                    scoring_rng=dict(scoring_rng.bit_generator.state),
                    best_so_far=best_so_far,
                    evaluations=evaluations,
                    archive_size=archive_size,
                    strategy=strategy.state(),
                ),
            )
    summary = Summary(run_dir, config.run.generations, best_so_far, record)
    for obs in observers:
        obs.finish(summary)
    return summary


def refuse_on_resume(given: Mapping[str, object]) -> None:
    """A resume takes the run's stored configuration: a user error naming the first option of
    ``given`` (option name -> value, None: not given) that was given anyway."""
    extra = [name for name, value in given.items() if value is not None]
    if extra:
        raise SwarmtaiError(f"a resume uses the run's stored configuration; drop {extra[0]}")


@contextmanager
def started_run(
    preset: str,
    out: Path | None,
    *,
    seed: int | None = None,
    generations: int | None = None,
    population: int | None = None,
    trials: int | None = None,
    overrides: Sequence[str] = (),
    overwrite: bool = False,
    arch: str = "cpu",
) -> Iterator[Any]:
    """A new run of ``preset``, open in ``out`` (None: ``runs/PRESET-sSEED``), as ``swarmtai
    evolve --preset`` and :func:`swarmtai.api.evolve` start one: its configuration built and checked
    (:func:`swarmtai.config.run_config`), then its folder (:func:`swarmtai.runs.new_run`),
    then the Taichi backend, all before anything is written (an error exit then has no Taichi
    threads to tear down, and a backend that cannot start fails first)."""
    from swarmtai.sim import backend  # as the simulator: imported when a run starts

    config = run_config(
        preset,
        overrides,
        seed=seed,
        generations=generations,
        population=population,
        trials=trials,
    )
    run_dir = out if out is not None else Path("runs") / run_dir_name(preset, config.run.seed)
    with new_run(
        run_dir, config, overwrite=overwrite, before_writing=lambda: backend.init(arch)
    ) as run:
        yield run
