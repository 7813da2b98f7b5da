"""Writing one generation of a run: its files in the crash-safe order (the checkpoint last,
:mod:`swarmtai.runs.layout`), and the fault injection the crash tests use."""

from __future__ import annotations

import json
import os
import signal
from pathlib import Path
from typing import Any

import numpy.typing as npt

from swarmtai.fileio import write_text_atomic
from swarmtai.neat.genome import Genome
from swarmtai.neat.genome_json import genome_to_dict
from swarmtai.runs.checkpoint import Checkpoint
from swarmtai.runs.layout import (
    ARCHIVE,
    CHECKPOINT,
    GENERATIONS,
    best_path,
    population_path,
    write_npz,
)

FAULT_ENV = "SWARMTAI_FAULT"
"""Fault injection for the crash tests: ``GENERATION:POINT`` makes the process SIGKILL itself
at that point of that generation's writes (POINT: population, best, archive, record,
checkpoint, or checkpoint-torn, which dies half-way through writing the checkpoint)."""


def _fault(generation: int, point: str, path: Path | None = None) -> None:
    spec = os.environ.get(FAULT_ENV)
    if spec != f"{generation}:{point}":
        return
    if path is not None:  # leave a torn temporary file, as a crash inside write_atomic would
        (path.parent / f".{path.name}.torn.tmp").write_text('{"format": "swarmtai-check')
    os.kill(os.getpid(), signal.SIGKILL)


class RunWriter:
    """Writes one generation's files in the crash-safe order."""

    def __init__(self, run_dir: Path) -> None:
        self.dir = run_dir

    def write_generation(
        self,
        generation: int,
        record: dict[str, Any],
        population: dict[str, npt.NDArray[Any]],
        best: Genome,
        archive: dict[str, npt.NDArray[Any]] | None,
        checkpoint: Checkpoint,
    ) -> None:
        _fault(generation, "population")
        write_npz(population_path(self.dir, generation), population)
        _fault(generation, "best")
        write_text_atomic(
            best_path(self.dir, generation), json.dumps(genome_to_dict(best), indent=1) + "\n"
        )
        _fault(generation, "archive")
        if archive is not None:  # the arrays of the strategy's archive (Archive.to_arrays)
            write_npz(self.dir / ARCHIVE, archive)
        _fault(generation, "record")
        with open(self.dir / GENERATIONS, "a", encoding="utf-8") as fh:
            fh.write(json.dumps(record) + "\n")
            fh.flush()
        _fault(generation, "checkpoint")
        _fault(generation, "checkpoint-torn", self.dir / CHECKPOINT)
        write_text_atomic(self.dir / CHECKPOINT, json.dumps(checkpoint.to_dict()) + "\n")
