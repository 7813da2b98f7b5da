"""A run's lifecycle: a new run, a resumed one (validated before anything is discarded or
locked, unpacked if packed), and the validation of everything a resume needs."""

from __future__ import annotations

import contextlib
import json
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from swarmtai.errors import SwarmtaiError
from swarmtai.fileio import write_text_atomic
from swarmtai.neat.genome_json import genome_from_dict, load_genome
from swarmtai.runs.checkpoint import Checkpoint, read_checkpoint
from swarmtai.runs.layout import (
    ARCHIVE,
    CHECKPOINT,
    CONFIG,
    GENERATION_FILE,
    GENERATIONS,
    best_path,
    population_path,
    read_npz,
)
from swarmtai.runs.packed import (
    MANIFEST,
    is_packed,
    read_manifest,
    read_packed_best,
    read_packed_population,
    unpack_run,
)
from swarmtai.runs.read import _record_lines, read_records
from swarmtai.runs.safety import (
    RunLock,
    _marker,
    abandon_new_run,
    config_digest,
    prepare_new_run,
    require_run_dir,
)


def discard_after(run_dir: Path, generation: int) -> None:
    """Remove everything written for generations after ``generation`` (-1: all of them), and
    temporary files left by a write that was interrupted."""
    for tmp in [*run_dir.glob(".*.tmp"), *run_dir.glob("*/.*.tmp")]:
        tmp.unlink()
    records = [r for r in read_records(run_dir) if r["generation"] <= generation]
    text = "".join(json.dumps(r) + "\n" for r in records)
    write_text_atomic(run_dir / GENERATIONS, text)
    for folder in ("population", "best"):
        for path in sorted((run_dir / folder).glob("gen-*")):
            if GENERATION_FILE.fullmatch(path.name) and int(path.stem[4:]) > generation:
                path.unlink()
    if generation < 0:
        (run_dir / ARCHIVE).unlink(missing_ok=True)


@dataclass(frozen=True)
class OpenRun:
    """A run directory this process holds (its lock): the configuration it runs and, when it
    goes on from a finished generation, the checkpoint it goes on from."""

    run_dir: Path
    config: Any
    checkpoint: Checkpoint | None

    @property
    def start(self) -> int:
        """The first generation to compute."""
        return 0 if self.checkpoint is None else self.checkpoint.next_generation

    @property
    def complete(self) -> bool:
        return self.start >= self.config.run.generations


@contextlib.contextmanager
def new_run(
    run_dir: Path,
    config: Any,
    *,
    overwrite: bool = False,
    before_writing: Callable[[], None] | None = None,
) -> Iterator[OpenRun]:
    """A fresh run of ``config`` in ``run_dir`` (the run lifecycle, with :func:`resumed_run`):
    the folder is checked before anything is written (a folder of someone else's files, or a
    run without ``overwrite``, is refused untouched), ``before_writing`` is called (what may
    still fail without a trace: the CLI starts Taichi there, so a refused folder exits before
    Taichi's threads exist), then the folder is locked and the old run's files removed with
    ``overwrite``; if the block fails before the run finished generation 0, what it wrote is
    removed again (:func:`abandon_new_run`), so the same command can simply run again."""
    prepare_new_run(run_dir, overwrite=overwrite, dry_run=True)  # before any lock file
    if before_writing is not None:
        before_writing()
    created = not run_dir.exists()
    run_dir.mkdir(parents=True, exist_ok=True)
    acquired = False
    try:
        with RunLock(run_dir):
            acquired = True  # only a run that holds the lock may clean up after itself
            prepare_new_run(run_dir, overwrite=overwrite)
            yield OpenRun(run_dir, config, None)
    except BaseException:
        if acquired:
            abandon_new_run(run_dir, created=created)
        raise


@contextlib.contextmanager
def resumed_run(run_dir: Path) -> Iterator[OpenRun]:
    """The run in ``run_dir`` as it stands, to go on with: validated (:func:`validate_resume`)
    before its lock file is touched, so a damaged run is refused untouched, then locked. Under
    the lock it is validated again only if its checkpoint changed meanwhile (another process
    finished a generation before this one got the lock). A packed run is unpacked under the
    lock (:func:`swarmtai.runs.packed.unpack_run`): a run goes on in the loose layout."""
    config, checkpoint = validate_resume(run_dir)
    with RunLock(run_dir):
        if read_checkpoint(run_dir) != checkpoint:
            config, checkpoint = validate_resume(run_dir)
        if is_packed(run_dir):
            unpack_run(run_dir)
        yield OpenRun(run_dir, config, checkpoint)


@contextlib.contextmanager
def locked(run_dir: Path) -> Iterator[None]:
    """Hold ``run_dir``'s lock for the block."""
    with RunLock(run_dir):
        yield


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _is_number(value: Any) -> bool:
    return (_is_int(value) or isinstance(value, float)) and np.isfinite(float(value))


def _is_fitness(value: Any) -> bool:
    """A fitness of the paper's tasks: a number in [0, 1] (F_a and F_s are normalised)."""
    return _is_number(value) and 0.0 <= float(value) <= 1.0


def validate_resume(run_dir: Path) -> tuple[Any, Checkpoint | None]:
    """Everything a resume needs, checked before anything is discarded or rewritten: the
    directory is a run, config.toml is the one it started with (hash), the checkpoint's fields
    have their types and ranges, generations.jsonl holds generations 0..g in order, and every
    population, best and archive file the checkpoint needs exists and parses. Returns the
    configuration and the checkpoint (None: no generation finished yet)."""
    from swarmtai.config import Config
    from swarmtai.fileio import tomllib

    require_run_dir(run_dir)
    marker = _marker(run_dir)
    assert marker is not None
    try:
        text = (run_dir / CONFIG).read_text(encoding="utf-8")
        data = tomllib.loads(text)
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError, RecursionError) as exc:
        raise SwarmtaiError(f"corrupt {run_dir / CONFIG}: {type(exc).__name__}") from exc
    if marker.get("config_sha256") != config_digest(text):
        raise SwarmtaiError(
            f"{run_dir / CONFIG} was changed after the run started; a resume must use the "
            "configuration the run started with (restore the file, or start a new run)"
        )
    config = Config.from_dict(data)
    checkpoint = read_checkpoint(run_dir)
    if checkpoint is None:
        return config, None
    where = f"corrupt checkpoint {run_dir / CHECKPOINT}"
    g = checkpoint.generation
    total = config.run.generations
    if not _is_int(g) or not 0 <= g < total:
        raise SwarmtaiError(f"{where}: generation {g!r} is not in 0..{total - 1}")
    for key in ("archive_size", "evaluations"):
        value = getattr(checkpoint, key)
        if not _is_int(value) or value < 0:
            raise SwarmtaiError(f"{where}: {key} {value!r} is not a count")
    if checkpoint.best_so_far is not None and not _is_fitness(checkpoint.best_so_far):
        raise SwarmtaiError(f"{where}: best_so_far {checkpoint.best_so_far!r} is not a fitness")
    from swarmtai.search.strategies import STRATEGIES

    strategy = STRATEGIES[config.search.mode]
    try:
        state = checkpoint.strategy_state(strategy)
        problem = strategy.check_state(state, config.search.options)
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        problem = f"bad {strategy.name} state ({type(exc).__name__})"
    if problem is not None:
        raise SwarmtaiError(f"{where}: {problem}")
    try:
        rng = np.random.default_rng()
        rng.bit_generator.state = checkpoint.scoring_rng
    except (TypeError, ValueError, KeyError, OverflowError) as exc:
        raise SwarmtaiError(f"{where}: bad generator state") from exc
    from swarmtai.neat.population import Population

    try:
        population = Population.from_dict(checkpoint.population)
    except (RecursionError, OverflowError, AttributeError) as exc:
        raise SwarmtaiError(f"{where}: bad NEAT state ({type(exc).__name__})") from exc
    if population.generation != g + 1:
        raise SwarmtaiError(f"{where}: NEAT state is at generation {population.generation}")
    from swarmtai.tasks import get_task

    task = get_task(config.run.task, config.run.robots)
    if (population.n_inputs, population.n_outputs) != (task.n_inputs, task.n_outputs):
        raise SwarmtaiError(
            f"{where}: its population has networks of {population.n_inputs} inputs and "
            f"{population.n_outputs} outputs; a {task.name} run needs {task.n_inputs} and "
            f"{task.n_outputs}"
        )
    lines = _record_lines(run_dir / GENERATIONS) if (run_dir / GENERATIONS).exists() else []
    head = lines[: g + 1]
    if len(head) < g + 1 or any(
        not isinstance(r, dict) or r.get("generation") != i for i, r in enumerate(head)
    ):
        raise SwarmtaiError(
            f"{run_dir / GENERATIONS} does not hold generations 0..{g} in order; "
            "the run's history is damaged, so it is not resumed"
        )
    _check_generation_files(run_dir, g)
    if checkpoint.archive_size > 0:
        stored = read_npz(run_dir / ARCHIVE)
        from swarmtai.behaviours import BEHAVIOURS
        from swarmtai.behaviours.values import SparseCounts, from_arrays, n_rows

        values = from_arrays(stored, "behaviours")
        if values is not None and BEHAVIOURS[config.search.behaviour].sparse != isinstance(
            values, SparseCounts
        ):
            raise SwarmtaiError(
                f"{run_dir / ARCHIVE} does not hold {config.search.behaviour} behaviours"
            )
        rows = -1 if values is None else n_rows(values)
        if rows < checkpoint.archive_size or "generation" not in stored:
            raise SwarmtaiError(f"{run_dir / ARCHIVE} holds fewer rows than the checkpoint needs")
        _check_archive_values(
            run_dir / ARCHIVE,
            values,
            stored["generation"],
            config,
            task,
            g,
            checkpoint.archive_size,
        )
        fitness = stored.get("fitness")
        if strategy.keeps_fitness and fitness is None:
            raise SwarmtaiError(
                f"{run_dir / ARCHIVE} holds no fitness; a {strategy.name} run needs it"
            )
        if fitness is not None and (
            fitness.shape != (rows,) or not np.all((fitness >= 0.0) & (fitness <= 1.0))
        ):
            raise SwarmtaiError(f"{run_dir / ARCHIVE}: its fitness is not one in [0, 1] per row")
    return config, checkpoint


def _check_archive_values(
    path: Path,
    values: Any,
    generations: npt.NDArray[Any],
    config: Any,
    task: Any,
    g: int,
    kept: int,
) -> None:
    """An archive a resume may trust: dense behaviours a finite (rows, D) array of the run's
    measure's dimension, sparse counts well-formed, finite and not negative, one generation per
    row, and the ``kept`` rows the checkpoint goes on with added in generations 0..g (rows after
    them are a later generation's, written before a crash, and are discarded)."""
    from swarmtai.behaviours import get_behaviour
    from swarmtai.behaviours.values import SparseCounts, n_rows

    rows = n_rows(values)
    if isinstance(values, SparseCounts):
        indptr, counts = values.indptr, values.counts
        if (
            indptr.ndim != 1
            or indptr[0] != 0
            or np.any(np.diff(indptr) < 0)
            or indptr[-1] != len(values.keys)
            or len(values.keys) != len(counts)
            or not np.all(np.isfinite(counts))
            or np.any(counts < 0)
        ):
            raise SwarmtaiError(f"{path} holds malformed, negative or non-finite state counts")
    else:
        measure = get_behaviour(config.search.behaviour, config.run.task)
        options = measure.options(config.search.behaviour_options)
        width = measure.dimension(options, config.sim, task)
        if values.ndim != 2 or (width is not None and values.shape[1] != width):
            raise SwarmtaiError(
                f"{path} holds behaviours of shape {values.shape}; this run's are (rows, {width})"
            )
        if not np.all(np.isfinite(values)):
            raise SwarmtaiError(f"{path} holds behaviours that are not finite (NaN or inf)")
    if (
        generations.ndim != 1
        or len(generations) != rows
        or not np.issubdtype(generations.dtype, np.integer)
        or np.any(generations[:kept] < 0)
        or np.any(generations[:kept] > g)
    ):
        raise SwarmtaiError(f"{path}: its generations are not one of 0..{g} per row")


def _check_generation_files(run_dir: Path, g: int) -> None:
    """Every population and best-genome file of generations 0..g parses: the loose files, or a
    packed run's (it must hold exactly those generations)."""
    if not is_packed(run_dir):
        for i in range(g + 1):
            read_npz(population_path(run_dir, i))
            load_genome(best_path(run_dir, i))
        return
    stored = read_manifest(run_dir)["generations"]
    populations = read_packed_population(run_dir)
    genomes = read_packed_best(run_dir)
    if not stored == len(populations) == len(genomes) == g + 1:
        raise SwarmtaiError(
            f"{run_dir / MANIFEST}: the packed run holds {len(populations)} populations and "
            f"{len(genomes)} best genomes, its checkpoint needs {g + 1} of each"
        )
    for i, obj in enumerate(genomes):
        try:
            genome_from_dict(obj)
        except SwarmtaiError as exc:
            raise SwarmtaiError(f"{run_dir}: packed best genome {i}: {exc}") from exc
