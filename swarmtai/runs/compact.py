"""Packing and unpacking run directories (the packed layout: :mod:`swarmtai.runs.packed`).

A packed run holds what the report, the comparison, the notebooks and ``replay --best`` read,
and what a resume needs, in about a tenth of the loose layout's bytes: a study's runs can be
committed with the study and continued from a fresh clone on another machine
(docs/evolution.md, "Packed runs"). ``swarmtai pack`` packs a run or every run below a folder;
``swarmtai reproduce --compact`` packs its runs when it ends or is stopped; a resume unpacks
the run it continues (:func:`swarmtai.runs.resumed_run`), and packing it again when it ends
gives the files an uninterrupted run packs to.
"""

from __future__ import annotations

import contextlib
import json
import time
from collections.abc import Iterator
from pathlib import Path

from swarmtai.errors import SwarmtaiError
from swarmtai.runs.layout import (
    ARCHIVE,
    CHECKPOINT,
    CONFIG,
    GENERATION_FILE,
    RECORDING,
    best_path,
    population_path,
    read_npz,
)
from swarmtai.runs.lifecycle import discard_after, validate_resume
from swarmtai.runs.packed import (
    PACKED_FORMAT,
    is_packed,
    read_manifest,
    unpack_run,
    write_packed,
)
from swarmtai.runs.safety import RunInUseError, RunLock, is_run_dir, require_run_dir


def _remove_loose(run_dir: Path) -> None:
    """The loose layout's per-generation files, the checkpoint and the recording (a packed
    run's manifest exists, so they are copies or leftovers)."""
    for name in (CHECKPOINT, RECORDING):
        (run_dir / name).unlink(missing_ok=True)
    for folder in ("population", "best"):
        where = run_dir / folder
        if not where.is_dir():
            continue
        for path in where.iterdir():
            if path.is_file() and (
                GENERATION_FILE.fullmatch(path.name) or path.name.endswith(".tmp")
            ):
                path.unlink()
        with contextlib.suppress(OSError):  # not empty: the user's files stay
            where.rmdir()
    for tmp in run_dir.glob(".*.tmp"):
        tmp.unlink()


@contextlib.contextmanager
def _lock(run_dir: Path, wait: float) -> Iterator[None]:
    """Hold the run's lock for the block; tried for up to ``wait`` seconds while another
    process holds it."""
    deadline = time.monotonic() + wait
    while True:
        try:
            lock = RunLock(run_dir).__enter__()
            break
        except RunInUseError:
            if time.monotonic() >= deadline:
                raise
            time.sleep(0.5)
    try:
        yield
    finally:
        lock.__exit__(None, None, None)


def packed_grids() -> dict[str, float]:
    """The population arrays that packing rounds to a grid, with its step: every registered
    behaviour measure that declares one (``Behaviour.packed_step``)."""
    from swarmtai.behaviours import BEHAVIOURS  # the registry: lazily, as the lifecycle does

    return {f"behaviour_{n}": b.packed_step for n, b in BEHAVIOURS.items() if b.packed_step}


def pack_run(run_dir: Path, *, wait: float = 0.0) -> bool:
    """Pack one run directory in place (under its lock, waited for up to ``wait`` seconds):
    validated first as a resume would be, generations after its checkpoint discarded, the
    packed files written, then the loose ones removed. Returns False for a run with no
    finished generation (nothing to pack); a packed run is left as it is (a packing that was
    stopped is finished), one packed in an older format is unpacked and packed again."""
    require_run_dir(run_dir)
    with _lock(run_dir, wait):
        if is_packed(run_dir):
            if read_manifest(run_dir)["format"] == PACKED_FORMAT:
                _remove_loose(run_dir)
                return True
            unpack_run(run_dir)  # an older format: rewritten in this one
        _, checkpoint = validate_resume(run_dir)
        if checkpoint is None:
            return False
        g = checkpoint.generation
        discard_after(run_dir, g)
        populations = [read_npz(population_path(run_dir, i)) for i in range(g + 1)]
        genomes = [
            json.loads(best_path(run_dir, i).read_text(encoding="utf-8")) for i in range(g + 1)
        ]
        archive = read_npz(run_dir / ARCHIVE) if (run_dir / ARCHIVE).exists() else None
        write_packed(
            run_dir,
            populations=populations,
            best_genomes=genomes,
            checkpoint_text=(run_dir / CHECKPOINT).read_text(encoding="utf-8"),
            archive=archive,
            grids=packed_grids(),
        )
        _remove_loose(run_dir)
    return True


def run_dirs_below(folder: Path) -> list[Path]:
    """``folder`` itself when it is a run, else every run directory below it (sorted)."""
    if is_run_dir(folder):
        return [folder]
    if not folder.is_dir():
        raise SwarmtaiError(f"{folder} is not a folder")
    runs = sorted(p.parent for p in folder.rglob(CONFIG) if is_run_dir(p.parent))
    if not runs:
        raise SwarmtaiError(f"{folder} holds no swarmtai run directory")
    return runs


def pack_runs(folder: Path) -> list[tuple[Path, bool]]:
    """Pack every run below ``folder`` (:func:`pack_run`); (run, packed) per run."""
    return [(run, pack_run(run)) for run in run_dirs_below(folder)]
