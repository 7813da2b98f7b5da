"""The run directory (the README): self-describing, append-only, no pickle.

```
RUN_DIR/
  config.toml               resolved configuration (preset + overrides + seed)
  generations.jsonl         one JSON object per finished generation
  population/gen-NNNN.npz   fitness, score, complexity, behaviour_<name> per individual
  archive.npz               novelty archive: behaviours (A, D), generation (A,)
  best/gen-NNNN.json        the generation's highest-fitness genome (genome JSON)
  checkpoint.json           everything needed to resume (written atomically, last)
  run.rrd                   the rerun recording
```

Files are written in that order each generation, each atomically, the checkpoint last: a run
killed at any instant resumes from the last checkpoint, and whatever was written for later
generations is discarded. ``.npz`` files are written with fixed zip timestamps, so two identical
runs produce byte-identical files.
"""

from __future__ import annotations

import io
import json
import os
import signal
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from swarmtai.errors import SwarmtaiError
from swarmtai.fileio import write_atomic, write_text_atomic
from swarmtai.neat.genome import Genome
from swarmtai.neat.genome_json import genome_to_dict, load_genome

CHECKPOINT_FORMAT = "swarmtai-checkpoint/1"
CONFIG, GENERATIONS, ARCHIVE, CHECKPOINT, RECORDING = (
    "config.toml",
    "generations.jsonl",
    "archive.npz",
    "checkpoint.json",
    "run.rrd",
)


def npz_bytes(arrays: dict[str, npt.NDArray[Any]]) -> bytes:
    """An uncompressed .npz with fixed timestamps (np.savez stamps the current time)."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_STORED) as zf:
        for name in sorted(arrays):
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            member = io.BytesIO()
            np.lib.format.write_array(
                member, np.ascontiguousarray(arrays[name]), allow_pickle=False
            )
            zf.writestr(info, member.getvalue())
    return buffer.getvalue()


def write_npz(path: Path, arrays: dict[str, npt.NDArray[Any]]) -> None:
    data = npz_bytes(arrays)
    write_atomic(path, lambda fh: fh.write(data))


def read_npz(path: Path) -> dict[str, npt.NDArray[Any]]:
    try:
        with np.load(path, allow_pickle=False) as z:
            return {k: z[k] for k in z.files}
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise SwarmtaiError(f"cannot read {path}: {exc}") from exc


def population_path(run_dir: Path, generation: int) -> Path:
    return run_dir / "population" / f"gen-{generation:04d}.npz"


def best_path(run_dir: Path, generation: int) -> Path:
    return run_dir / "best" / f"gen-{generation:04d}.json"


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
        archive: tuple[npt.NDArray[np.float64], npt.NDArray[np.int64]] | None,
        checkpoint: dict[str, Any],
    ) -> None:
        _fault(generation, "population")
        write_npz(population_path(self.dir, generation), population)
        _fault(generation, "best")
        write_text_atomic(
            best_path(self.dir, generation), json.dumps(genome_to_dict(best), indent=1) + "\n"
        )
        _fault(generation, "archive")
        if archive is not None:
            write_npz(self.dir / ARCHIVE, {"behaviours": archive[0], "generation": archive[1]})
        _fault(generation, "record")
        with open(self.dir / GENERATIONS, "a", encoding="utf-8") as fh:
            fh.write(json.dumps(record) + "\n")
            fh.flush()
        _fault(generation, "checkpoint")
        _fault(generation, "checkpoint-torn", self.dir / CHECKPOINT)
        write_text_atomic(self.dir / CHECKPOINT, json.dumps(checkpoint) + "\n")


def read_checkpoint(run_dir: Path) -> dict[str, Any] | None:
    """The checkpoint, None if the run never finished a generation; corrupt -> SwarmtaiError."""
    path = run_dir / CHECKPOINT
    if not path.exists():
        return None
    try:
        obj = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise SwarmtaiError(f"corrupt checkpoint {path}: {exc}") from exc
    if not isinstance(obj, dict) or obj.get("format") != CHECKPOINT_FORMAT:
        raise SwarmtaiError(f"corrupt checkpoint {path}: not a {CHECKPOINT_FORMAT} file")
    for key in (
        "generation",
        "population",
        "scoring_rng",
        "mc",
        "archive_size",
        "best_so_far",
        "evaluations",
    ):
        if key not in obj:
            raise SwarmtaiError(f"corrupt checkpoint {path}: missing '{key}'")
    return obj


def read_records(run_dir: Path) -> list[dict[str, Any]]:
    """Every complete line of generations.jsonl (a torn last line is ignored)."""
    path = run_dir / GENERATIONS
    if not path.exists():
        return []
    records = []
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            records.append(json.loads(line))
        except json.JSONDecodeError:
            break
    return records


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
            if int(path.stem.split("-")[1]) > generation:
                path.unlink()
    if generation < 0:
        (run_dir / ARCHIVE).unlink(missing_ok=True)


@dataclass
class Run:
    """A run directory read back for analysis (:func:`load_run`)."""

    path: Path
    config: dict[str, Any]
    records: list[dict[str, Any]]
    """One dict per finished generation (generations.jsonl)."""
    archive: dict[str, npt.NDArray[Any]]
    """``behaviours`` (A, D) and ``generation`` (A,); empty arrays without novelty."""

    @property
    def generations(self) -> int:
        return len(self.records)

    def column(self, name: str) -> npt.NDArray[np.float64]:
        """One field of every generation record as an array (None -> NaN)."""
        return np.array([np.nan if r[name] is None else r[name] for r in self.records], float)

    def table(self) -> dict[str, npt.NDArray[Any]]:
        """The per-generation table: field name -> array (timings as ``seconds_<phase>``)."""
        if not self.records:
            return {}
        out = {k: self.column(k) for k, v in self.records[0].items() if k != "seconds"}
        for phase in self.records[0].get("seconds", {}):
            out[f"seconds_{phase}"] = np.array([r["seconds"][phase] for r in self.records])
        return out

    def population(self, generation: int) -> dict[str, npt.NDArray[Any]]:
        """fitness, score, complexity and behaviour_<name> of one generation's individuals."""
        return read_npz(population_path(self.path, generation))

    def behaviours(self, name: str) -> npt.NDArray[np.float64]:
        """(generations, P, D) behaviour ``name`` of every individual of every generation."""
        return np.stack([self.population(g)[f"behaviour_{name}"] for g in range(self.generations)])

    def best_genome(self, generation: int | None = None) -> Genome:
        """The highest-fitness genome of ``generation`` (default: the last one)."""
        g = self.generations - 1 if generation is None else generation
        if not 0 <= g < self.generations:
            raise SwarmtaiError(f"{self.path} has generations 0..{self.generations - 1}, not {g}")
        return load_genome(best_path(self.path, g))


def read_config_file(run_dir: Path) -> dict[str, Any]:
    """The resolved configuration stored in config.toml."""
    from swarmtai.config import tomllib

    path = run_dir / CONFIG
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except OSError as exc:
        raise SwarmtaiError(f"{run_dir} is not a run directory (no readable {CONFIG})") from exc
    except tomllib.TOMLDecodeError as exc:
        raise SwarmtaiError(f"corrupt {path}: {exc}") from exc


def load_run(path: str | Path) -> Run:
    """Read a run directory for notebooks: config, per-generation records, archive, genomes."""
    run_dir = Path(path)
    config = read_config_file(run_dir)
    archive_file = run_dir / ARCHIVE
    if archive_file.exists():
        archive = read_npz(archive_file)
    else:
        archive = {"behaviours": np.zeros((0, 0)), "generation": np.zeros(0, np.int64)}
    return Run(run_dir, config, read_records(run_dir), archive)
