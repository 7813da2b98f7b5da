"""The run directory (the README): self-describing, append-only, no pickle.

```
RUN_DIR/
  config.toml               resolved configuration (preset + overrides + seed)
  generations.jsonl         one JSON object per finished generation
  population/gen-NNNN.npz   fitness, score, complexity, behaviour_<name> per individual
  archive.npz               novelty archive: behaviours (A, D), generation (A,), fitness (A,)
                            where the strategy keeps it (NSLC)
  best/gen-NNNN.json        the generation's highest-fitness genome (genome JSON)
  checkpoint.json           everything needed to resume (written atomically, last)
  run.rrd                   the rerun recording
  .swarmtai-run             format marker and the hash of config.toml as the run started
  .swarmtai.lock            advisory lock held by the process running the run
```

A directory is a swarmtai run only if it holds ``config.toml`` and the marker. Nothing else is
ever deleted: :func:`remove_run_files` removes only the files a run writes, and only in a run
directory; :func:`validate_resume` checks everything a resume needs before anything is
discarded; :class:`RunLock` keeps two processes off one run.

Files are written in that order each generation, each atomically, the checkpoint last: a run
killed at any instant resumes from the last checkpoint, and whatever was written for later
generations is discarded. ``.npz`` files are written with fixed zip timestamps, so two identical
runs produce byte-identical files.
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import json
import lzma
import os
import re
import signal
import zipfile
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from swarmtai.errors import SwarmtaiError
from swarmtai.fileio import write_atomic, write_text_atomic
from swarmtai.neat.genome import Genome
from swarmtai.neat.genome_json import genome_from_dict, genome_to_dict, load_genome
from swarmtai.packed import (
    MANIFEST,
    PACKED_FILES,
    is_packed,
    npz_bytes,
    read_manifest,
    read_packed_best,
    read_packed_checkpoint_text,
    read_packed_population,
)

CHECKPOINT_FORMAT = "swarmtai-checkpoint/2"
CHECKPOINT_FORMAT_1 = "swarmtai-checkpoint/1"
"""The first format, read for resuming runs made before the strategy registry."""
RUN_FORMAT = "swarmtai-run/1"
CONFIG, GENERATIONS, ARCHIVE, CHECKPOINT, RECORDING, MARKER, LOCK = (
    "config.toml",
    "generations.jsonl",
    "archive.npz",
    "checkpoint.json",
    "run.rrd",
    ".swarmtai-run",
    ".swarmtai.lock",
)
GENERATION_FILE = re.compile(r"gen-\d{4,}\.(npz|json)")
"""Names of the per-generation files in ``population/`` and ``best/``."""


def write_npz(path: Path, arrays: dict[str, npt.NDArray[Any]]) -> None:
    data = npz_bytes(arrays)
    write_atomic(path, lambda fh: fh.write(data))


def read_npz(path: Path) -> dict[str, npt.NDArray[Any]]:
    try:
        with np.load(path, allow_pickle=False) as z:
            return {k: z[k] for k in z.files}
    except (ValueError, zipfile.BadZipFile, EOFError, lzma.LZMAError) as exc:
        raise SwarmtaiError(f"cannot read {path}: not a valid .npz file") from exc
    except OSError as exc:
        raise SwarmtaiError(f"cannot read {path}: {exc.strerror or exc}") from exc


def run_dir_name(preset: str, seed: int) -> str:
    """A run's folder name in ``runs/`` (evolve's default) and in a sweep: ``PRESET-sSEED``."""
    return f"{preset}-s{seed}"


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


@dataclass(frozen=True)
class Checkpoint:
    """What a run needs to go on after ``generation`` (``checkpoint.json``,
    ``swarmtai-checkpoint/2``): the NEAT population (its ``to_dict``), the scoring generator's
    state, how many rows of ``archive.npz`` count, the best post-evaluated fitness so far, the
    evaluations made, and the search strategy's state as one entry (its ``state()``:
    :mod:`swarmtai.search.strategies`). Read with :func:`read_checkpoint`, which also reads the
    first format (``/1``, whose strategy fields were ``mc`` and ``schedule``);
    :func:`validate_resume` checks every field."""

    generation: int
    population: dict[str, Any]
    scoring_rng: dict[str, Any]
    archive_size: int
    best_so_far: float | None
    evaluations: int
    strategy: dict[str, Any] = field(default_factory=dict)
    """The strategy's state; in a first-format checkpoint, its strategy fields as stored."""
    format_1: bool = False
    """True when read from a first-format file."""

    @property
    def next_generation(self) -> int:
        """The first generation a resume computes."""
        return self.generation + 1

    def strategy_state(self, strategy: Any) -> dict[str, Any]:
        """The state of the run's ``strategy`` (a :class:`~swarmtai.search.strategies.Strategy`
        class), converted from a first-format checkpoint's fields where need be."""
        if self.format_1:
            return dict(strategy.state_from_format_1(self.strategy))
        return dict(self.strategy)

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``checkpoint.json`` (keys in the file's order; always the
        present format)."""
        return {
            "format": CHECKPOINT_FORMAT,
            "generation": self.generation,
            "population": self.population,
            "scoring_rng": self.scoring_rng,
            "archive_size": self.archive_size,
            "best_so_far": self.best_so_far,
            "evaluations": self.evaluations,
            "strategy": self.strategy,
        }


CHECKPOINT_FIELDS: tuple[str, ...] = ("generation", "population", "scoring_rng", "archive_size")
CHECKPOINT_FIELDS += ("best_so_far", "evaluations")
"""The keys every checkpoint holds besides its format and strategy state."""


def read_checkpoint(run_dir: Path) -> Checkpoint | None:
    """The checkpoint, None if the run never finished a generation; corrupt -> SwarmtaiError.
    Its fields are as stored (JSON types); :func:`validate_resume` checks them. A packed run's
    is read from its packed copy (:mod:`swarmtai.packed`)."""
    path = run_dir / CHECKPOINT
    try:
        if is_packed(run_dir):
            text = read_packed_checkpoint_text(run_dir)
            if text is None:
                return None
        elif not path.exists():
            return None
        else:
            text = path.read_text(encoding="utf-8")
        obj = json.loads(text)
    except (OSError, ValueError, RecursionError) as exc:
        raise SwarmtaiError(f"corrupt checkpoint {path}: {type(exc).__name__}") from exc
    formats = (CHECKPOINT_FORMAT, CHECKPOINT_FORMAT_1)
    if not isinstance(obj, dict) or obj.get("format") not in formats:
        raise SwarmtaiError(f"corrupt checkpoint {path}: not a {CHECKPOINT_FORMAT} file")
    first = obj["format"] == CHECKPOINT_FORMAT_1
    for key in (*CHECKPOINT_FIELDS, "mc" if first else "strategy"):
        if key not in obj:
            raise SwarmtaiError(f"corrupt checkpoint {path}: missing '{key}'")
    if first:
        strategy = {key: obj[key] for key in ("mc", "schedule") if key in obj}
    else:
        strategy = obj["strategy"]
    if not isinstance(strategy, dict):
        raise SwarmtaiError(f"corrupt checkpoint {path}: its strategy state is not an object")
    return Checkpoint(
        **{key: obj[key] for key in CHECKPOINT_FIELDS}, strategy=strategy, format_1=first
    )


def read_records(run_dir: Path) -> list[dict[str, Any]]:
    """Every complete line of generations.jsonl (a torn last line is ignored)."""
    path = run_dir / GENERATIONS
    if not path.exists():
        return []
    records = []
    for line in _record_lines(path):
        if not isinstance(line, dict):
            break
        records.append(line)
    return records


def _record_lines(path: Path) -> list[Any]:
    """Every line of generations.jsonl parsed (None where a line is not JSON)."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SwarmtaiError(f"cannot read {path}: {type(exc).__name__}") from exc
    out: list[Any] = []
    for line in text.splitlines():
        try:
            out.append(json.loads(line))
        except (ValueError, RecursionError):
            out.append(None)
    return out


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


_MISSING = object()
"""A record's field that is not there (``None`` is a field that is there, as NaN)."""


@dataclass
class Run:
    """A run directory read back for analysis (:func:`load_run`)."""

    path: Path
    config: dict[str, Any]
    records: list[dict[str, Any]]
    """One dict per finished generation (generations.jsonl)."""
    archive: dict[str, npt.NDArray[Any]]
    """``behaviours`` (A, D) and ``generation`` (A,); empty arrays without novelty."""
    _fitness_complexity: list[tuple[npt.NDArray[Any], npt.NDArray[Any]]] | None = field(
        default=None, repr=False, compare=False
    )
    _packed: list[dict[str, npt.NDArray[Any]]] | None = field(
        default=None, repr=False, compare=False
    )
    """A packed run's population arrays, read once (:mod:`swarmtai.packed`)."""
    _packed_best: list[Any] | None = field(default=None, repr=False, compare=False)
    """A packed run's best genomes (JSON objects), decompressed once."""

    @property
    def packed(self) -> bool:
        """Whether the run is stored packed (docs/evolution.md, "Packed runs")."""
        return is_packed(self.path)

    def __repr__(self) -> str:
        """One line: the folder, preset, seed and generations (the records are in ``records``)."""
        run = self.config.get("run", {})
        total = run.get("generations", "?")
        state = "finished" if self.finished else f"of {total}"
        return (
            f"Run({str(self.path)!r}, {self.config.get('preset') or run.get('task', '?')} seed "
            f"{run.get('seed', '?')}, {self.generations} generations {state}"
            f"{', packed' if self.packed else ''})"
        )

    def _repr_html_(self) -> str:
        """A notebook shows the run as a small table: what it is and where it stands."""
        import html

        run, search = self.config.get("run", {}), self.config.get("search", {})
        last = self.records[-1] if self.records else {}
        rows = {
            "folder": str(self.path),
            "preset": self.config.get("preset") or run.get("task", "?"),
            "search": f"{search.get('mode', '?')} on b_{search.get('behaviour', '?')}",
            "seed": run.get("seed", "?"),
            "generations": f"{self.generations} of {run.get('generations', '?')}",
            "best so far": f"{last['best_so_far']:.4f}" if "best_so_far" in last else "-",
            "archive": last.get("archive_size", "-"),
            "layout": "packed" if self.packed else "loose",
        }
        cells = "".join(
            f"<tr><th>{k}</th><td>{html.escape(str(v))}</td></tr>" for k, v in rows.items()
        )
        return f"<table>{cells}</table>"

    @property
    def generations(self) -> int:
        return len(self.records)

    @property
    def finished(self) -> bool:
        """Whether the run reached its configured ``run.generations``."""
        return self.generations >= int(self.config["run"]["generations"])

    def column(self, name: str) -> npt.NDArray[np.float64]:
        """One field of every generation record as an array (None -> NaN); a record without it,
        or with something other than a number, is an error naming the file."""
        values = []
        for r in self.records:
            value = r.get(name, _MISSING)
            if value is None:
                value = np.nan
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise SwarmtaiError(
                    f"{self.path / GENERATIONS}: generation {r.get('generation', '?')} has no "
                    f"number {name!r}"
                )
            values.append(value)
        return np.array(values, float)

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
        if not self.packed:
            return read_npz(population_path(self.path, generation))
        if self._packed is None:
            self._packed = read_packed_population(self.path)
        if not 0 <= generation < len(self._packed):
            raise SwarmtaiError(f"{self.path} holds no population of generation {generation}")
        return dict(self._packed[generation])

    def fitness_complexity(self) -> list[tuple[npt.NDArray[Any], npt.NDArray[Any]]]:
        """Every generation's (fitness, complexity) arrays, read once and kept: the complexity
        tables and their tests look at them level after level."""
        if self._fitness_complexity is None:
            pops = [self.population(g) for g in range(self.generations)]
            self._fitness_complexity = [(p["fitness"], p["complexity"]) for p in pops]
        return self._fitness_complexity

    def behaviours(self, name: str) -> npt.NDArray[np.float64]:
        """(generations, P, D) behaviour ``name`` of every individual of every generation (a
        vector behaviour; :meth:`behaviour_values` reads sparse counts too)."""
        pops = [self.population(g) for g in range(self.generations)]
        if pops and f"behaviour_{name}" not in pops[0]:
            raise SwarmtaiError(
                f"{self.path}: no vector behaviour {name!r} stored (sparse counts: "
                "use behaviour_values)"
            )
        return np.stack([p[f"behaviour_{name}"] for p in pops])

    def archive_behaviours(self) -> Any:
        """The novelty archive's behaviours: (A, D) vectors or
        :class:`~swarmtai.behaviours.values.SparseCounts` (empty without novelty)."""
        from swarmtai.behaviours.values import from_arrays

        values = from_arrays(self.archive, "behaviours")
        return np.zeros((0, 0)) if values is None else values

    def behaviour_values(self, name: str, generation: int) -> Any:
        """Behaviour ``name`` of one generation's individuals: (P, D) vectors or
        :class:`~swarmtai.behaviours.values.SparseCounts` (None: not stored)."""
        from swarmtai.behaviours.values import from_arrays

        return from_arrays(self.population(generation), f"behaviour_{name}")

    def best_genome(self, generation: int | None = None) -> Genome:
        """The highest-fitness genome of ``generation`` (default: the last one)."""
        g = self.generations - 1 if generation is None else generation
        if not 0 <= g < self.generations:
            raise SwarmtaiError(f"{self.path} has generations 0..{self.generations - 1}, not {g}")
        if not self.packed:
            return load_genome(best_path(self.path, g))
        if self._packed_best is None:
            self._packed_best = read_packed_best(self.path)
        genomes = self._packed_best
        if g >= len(genomes):
            raise SwarmtaiError(f"{self.path}: its packed best genomes stop before generation {g}")
        return genome_from_dict(genomes[g])


def read_config_file(run_dir: Path) -> dict[str, Any]:
    """The resolved configuration stored in config.toml."""
    from swarmtai.config import tomllib

    path = run_dir / CONFIG
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except OSError as exc:
        raise SwarmtaiError(f"{run_dir} is not a run directory (no readable {CONFIG})") from exc
    except (tomllib.TOMLDecodeError, UnicodeDecodeError, RecursionError) as exc:
        raise SwarmtaiError(f"corrupt {path}: {exc}") from exc
    run = data.get("run")
    if not isinstance(run, dict) or not isinstance(run.get("task"), str):
        raise SwarmtaiError(f"{path} is not a swarmtai run's configuration (no [run] task)")
    return data


def load_run(path: str | Path) -> Run:
    """Read a run directory for notebooks: config, per-generation records, archive, genomes."""
    run_dir = Path(path)
    config = read_config_file(run_dir)
    archive_file = run_dir / ARCHIVE
    if archive_file.exists():
        archive = read_npz(archive_file)
    else:
        archive = {"behaviours": np.zeros((0, 0)), "generation": np.zeros(0, np.int64)}
    records = read_records(run_dir)
    if (run_dir / GENERATIONS).exists():
        lines = _record_lines(run_dir / GENERATIONS)
        for i, line in enumerate(lines[len(records) :], start=len(records)):
            if line is None and i == len(lines) - 1:
                break  # a torn last line: the run was stopped while writing it
            raise SwarmtaiError(
                f"{run_dir / GENERATIONS}: line {i + 1} is not a JSON object; the run's history "
                "is damaged (a run is never analysed with some of its generations dropped)"
            )
    numbers = [r.get("generation") for r in records]
    if numbers != list(range(len(records))):
        first = next((i for i, g in enumerate(numbers) if g != i), 0)
        raise SwarmtaiError(
            f"{run_dir / GENERATIONS}: record {first + 1} is generation {numbers[first]!r}, "
            f"not {first}; the records must count the generations from 0"
        )
    return Run(run_dir, config, records, archive)


# ---- safety: recognise, lock, validate, remove only what a run wrote -----------------------


def config_digest(text: str) -> str:
    """The hash stored in the marker: SHA-256 of config.toml's text."""
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def write_run_config(run_dir: Path, text: str) -> None:
    """Write config.toml and the marker that makes ``run_dir`` a recognisable run."""
    write_text_atomic(run_dir / CONFIG, text)
    marker = {"format": RUN_FORMAT, "config_sha256": config_digest(text)}
    write_text_atomic(run_dir / MARKER, json.dumps(marker) + "\n")


def _marker(run_dir: Path) -> dict[str, Any] | None:
    try:
        obj = json.loads((run_dir / MARKER).read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return None
    if not isinstance(obj, dict) or obj.get("format") != RUN_FORMAT:
        return None
    return obj


def is_run_dir(path: Path) -> bool:
    """True for a directory swarmtai made: it holds config.toml and a valid marker."""
    return path.is_dir() and (path / CONFIG).is_file() and _marker(path) is not None


def require_run_dir(path: Path) -> None:
    """Raise a one-line error unless ``path`` is a swarmtai run directory."""
    if not path.exists():
        raise SwarmtaiError(f"{path} does not exist")
    if not is_run_dir(path):
        raise SwarmtaiError(f"{path} is not a swarmtai run directory")


def abandon_new_run(run_dir: Path, *, created: bool) -> None:
    """After a fresh run failed before finishing generation 0, remove what it wrote (and the
    folder, if the run made it and nothing else is in it), so the same command can simply be
    run again. A run that finished a generation is kept: it can be resumed."""
    import shutil

    if not run_dir.is_dir() or (run_dir / CHECKPOINT).exists():
        return
    if is_run_dir(run_dir) and only_ours(run_dir):
        remove_run_files(run_dir)
    if created and not any(p.is_file() and p.name != LOCK for p in run_dir.rglob("*")):
        shutil.rmtree(run_dir, ignore_errors=True)


def check_out_path(path: Path) -> None:
    """A run directory must not be /, the home directory, a file, or below a file."""
    resolved = path.resolve()
    if resolved == Path(resolved.anchor) or resolved == Path.home().resolve():
        raise SwarmtaiError(f"--out {path} is {resolved}; give a folder of its own for the run")
    if path.exists() and not path.is_dir():
        raise SwarmtaiError(f"--out {path} is a file, not a folder")
    for parent in resolved.parents:
        if parent.exists() and not parent.is_dir():
            raise SwarmtaiError(f"--out {path} lies below {parent}, which is a file")


def _owned_files(run_dir: Path) -> list[Path]:
    """Every file in ``run_dir`` that a run writes (the lock aside)."""
    names = (CONFIG, GENERATIONS, ARCHIVE, CHECKPOINT, RECORDING, *PACKED_FILES)
    files = [run_dir / name for name in names]
    files += [p for p in run_dir.glob(".*.tmp") if p.is_file()]
    for folder in ("population", "best"):
        if (run_dir / folder).is_dir():
            files += [
                p
                for p in (run_dir / folder).iterdir()
                if p.is_file() and (GENERATION_FILE.fullmatch(p.name) or p.name.endswith(".tmp"))
            ]
    files.append(run_dir / MARKER)
    return [p for p in files if p.is_file()]


def remove_run_files(run_dir: Path) -> None:
    """Remove the files a run wrote in ``run_dir`` (the marker last), and its ``population/``
    and ``best/`` folders if that empties them. Anything else stays where it is. Refuses a
    directory that is not a swarmtai run."""
    if not is_run_dir(run_dir):
        raise SwarmtaiError(f"{run_dir} is not a swarmtai run directory; nothing was removed")
    for path in _owned_files(run_dir):
        path.unlink()
    for folder in ("population", "best"):
        with contextlib.suppress(OSError):  # not empty: the user's files stay
            (run_dir / folder).rmdir()


def only_ours(run_dir: Path) -> bool:
    """True when ``run_dir`` holds nothing but what a run (or its lock) wrote."""
    owned = {p.resolve() for p in _owned_files(run_dir)} | {(run_dir / LOCK).resolve()}
    for path in run_dir.rglob("*"):
        if path.is_dir():
            if path.relative_to(run_dir).parts[0] not in ("population", "best"):
                return False
        elif path.resolve() not in owned:
            return False
    return True


def prepare_new_run(run_dir: Path, *, overwrite: bool, dry_run: bool = False) -> None:
    """Check that a fresh run may be written to ``run_dir``; with ``overwrite`` remove the
    files of the swarmtai run it holds (not with ``dry_run``, which only checks). Call with the
    run's lock held unless ``dry_run``."""
    check_out_path(run_dir)
    if not run_dir.exists():
        return
    others = [p for p in run_dir.iterdir() if p.name != LOCK]
    if not others:
        return
    if not is_run_dir(run_dir):
        raise SwarmtaiError(
            f"{run_dir} exists and is not a swarmtai run directory; nothing was touched "
            "(give another --out)"
        )
    if not overwrite:
        raise SwarmtaiError(
            f"{run_dir} exists; continue it with --resume {run_dir} or replace it with --overwrite"
        )
    if not dry_run:
        remove_run_files(run_dir)


class RunInUseError(SwarmtaiError):
    """Another process holds the run's lock."""


class RunLock:
    """An advisory ``fcntl`` lock on ``RUN_DIR/.swarmtai.lock``, holding the owner's PID. A
    second process gets a one-line error naming the holder; the lock goes with the process."""

    def __init__(self, run_dir: Path) -> None:
        self.path = run_dir / LOCK
        self.fd: int | None = None

    def __enter__(self) -> RunLock:
        import fcntl

        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            holder = os.read(fd, 64).decode("ascii", "replace").strip() or "unknown"
            os.close(fd)
            if exc.errno in (errno.EAGAIN, errno.EACCES, errno.EWOULDBLOCK):
                raise RunInUseError(
                    f"{self.path.parent} is in use by process {holder}; wait for it to finish"
                ) from None
            raise
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self.fd = fd
        return self

    def __exit__(self, *exc: object) -> None:
        if self.fd is not None:
            os.close(self.fd)  # closing releases the lock
            self.fd = None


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
    lock (:func:`swarmtai.compact.unpack_run`): a run goes on in the loose layout."""
    config, checkpoint = validate_resume(run_dir)
    with RunLock(run_dir):
        if read_checkpoint(run_dir) != checkpoint:
            config, checkpoint = validate_resume(run_dir)
        if is_packed(run_dir):
            from swarmtai.compact import unpack_run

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
    from swarmtai.config import Config, tomllib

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
