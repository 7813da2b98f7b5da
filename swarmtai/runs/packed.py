"""The packed run directory: a run's per-generation files in a few compressed files, small
enough to commit (docs/evolution.md, "Packed runs").

```
RUN_DIR/
  config.toml, .swarmtai-run, generations.jsonl   as in every run (unchanged)
  population.npz       every generation's population arrays, each concatenated over the
                       generations (``KEY``) with the rows each generation has (``KEY.rows``);
                       fitness and integers exact, the other floats (scores, behaviours)
                       rounded to float32; LZMA-compressed members
  best.jsonl.xz        the best genome of generation g on line g (genome JSON)
  archive.npz          the novelty archive, exact, LZMA-compressed members
  checkpoint.json.xz   checkpoint.json, exact
  packed.json          the manifest, written last: the format and the generations it holds
```

A run is packed when ``packed.json`` exists: packing writes it after every other packed file
and only then removes the loose files (``population/``, ``best/``, ``checkpoint.json``, the
recording ``run.rrd``); unpacking writes the loose files, then removes ``packed.json`` and the
rest. A packing or unpacking stopped at any instant leaves a run that reads as one layout or
the other, never half of one, and doing it again finishes it.

This module is the format (names, writers, readers) and :func:`unpack_run`, which turns a packed
run back into the loose layout; :mod:`swarmtai.runs.compact` packs run directories.
"""

from __future__ import annotations

import json
import lzma
import zipfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from swarmtai.errors import SwarmtaiError
from swarmtai.fileio import write_atomic, write_text_atomic
from swarmtai.runs.layout import CHECKPOINT, best_path, npz_bytes, population_path, write_npz

PACKED_FORMAT = "swarmtai-packed-run/1"
POPULATION, BEST, PACKED_ARCHIVE, PACKED_CHECKPOINT, MANIFEST = (
    "population.npz",
    "best.jsonl.xz",
    "archive.npz",
    "checkpoint.json.xz",
    "packed.json",
)
PACKED_FILES = (POPULATION, BEST, PACKED_CHECKPOINT, MANIFEST)
"""The files only a packed run has (``archive.npz`` is every novelty run's)."""
EXACT = ("fitness",)
"""Float arrays kept in float64: the fitness decides the paper's tables (levels 0.2, 0.4, ...)
and the shares of runs at a threshold, so it is never rounded."""
ROWS = ".rows"
XZ_PRESET = 6
"""xz's default preset: every packed file is the same bytes for the same content."""


def is_packed(run_dir: Path) -> bool:
    """Whether the run's generations are stored packed (its manifest exists)."""
    return (run_dir / MANIFEST).is_file()


def stored_dtype(name: str, array: npt.NDArray[Any]) -> npt.DTypeLike:
    """How a population array is stored packed: float64 arrays other than :data:`EXACT` as
    float32 (7 significant digits: the simulator itself computes in float32), the rest as
    they are."""
    if array.dtype == np.float64 and name not in EXACT:
        return np.float32
    return array.dtype


def population_arrays(
    generations: Sequence[dict[str, npt.NDArray[Any]]],
) -> dict[str, npt.NDArray[Any]]:
    """``population.npz``'s arrays from each generation's population arrays (the loose
    ``population/gen-NNNN.npz``): per key the generations concatenated along the first axis,
    in the stored dtype, and the rows of each generation. Every generation must hold the same
    keys."""
    if not generations:
        return {}
    keys = sorted(generations[0])
    out: dict[str, npt.NDArray[Any]] = {}
    for key in keys:
        parts = []
        for g, arrays in enumerate(generations):
            if sorted(arrays) != keys:
                raise SwarmtaiError(f"generation {g} holds other population arrays than 0")
            parts.append(np.asarray(arrays[key]))
        joined = np.concatenate(parts, axis=0)
        out[key] = joined.astype(stored_dtype(key, joined))
        out[key + ROWS] = np.array([len(p) for p in parts], np.int64)
    return out


def split_population(arrays: dict[str, npt.NDArray[Any]]) -> list[dict[str, npt.NDArray[Any]]]:
    """The inverse of :func:`population_arrays`: each generation's arrays (floats as float64,
    the rounded ones rounded)."""
    keys = sorted(k for k in arrays if not k.endswith(ROWS))
    if not keys:
        return []
    rows = {k: arrays[k + ROWS] for k in keys}
    counts = {len(r) for r in rows.values()}
    if len(counts) != 1:
        raise SwarmtaiError("packed population arrays of different generation counts")
    n = counts.pop()
    out: list[dict[str, npt.NDArray[Any]]] = [{} for _ in range(n)]
    for key in keys:
        ends = np.cumsum(rows[key])
        if len(ends) and ends[-1] != len(arrays[key]):
            raise SwarmtaiError(f"packed population array {key} does not hold its rows")
        value = arrays[key]
        if value.dtype == np.float32:
            value = value.astype(np.float64)
        starts = ends - rows[key]
        for g in range(n):
            out[g][key] = value[starts[g] : ends[g]]
    return out


def write_packed(
    run_dir: Path,
    *,
    populations: Sequence[dict[str, npt.NDArray[Any]]],
    best_genomes: Sequence[dict[str, Any]],
    checkpoint_text: str,
    archive: dict[str, npt.NDArray[Any]] | None,
) -> None:
    """Write a packed run's files, each atomically, the manifest last."""
    if len(populations) != len(best_genomes):
        raise SwarmtaiError("a packed run needs one best genome per generation")
    data = npz_bytes(population_arrays(populations), zipfile.ZIP_LZMA)
    write_atomic(run_dir / POPULATION, lambda fh: fh.write(data))
    lines = "".join(json.dumps(genome) + "\n" for genome in best_genomes)
    best = lzma.compress(lines.encode("utf-8"), preset=XZ_PRESET)
    write_atomic(run_dir / BEST, lambda fh: fh.write(best))
    if archive is not None:
        archive_bytes = npz_bytes(archive, zipfile.ZIP_LZMA)
        write_atomic(run_dir / PACKED_ARCHIVE, lambda fh: fh.write(archive_bytes))
    checkpoint = lzma.compress(checkpoint_text.encode("utf-8"), preset=XZ_PRESET)
    write_atomic(run_dir / PACKED_CHECKPOINT, lambda fh: fh.write(checkpoint))
    manifest = {
        "format": PACKED_FORMAT,
        "generations": len(populations),
        "rounded_to_float32": sorted(
            k for k, v in populations[0].items() if stored_dtype(k, np.asarray(v)) == np.float32
        )
        if populations
        else [],
    }
    write_text_atomic(run_dir / MANIFEST, json.dumps(manifest, indent=1) + "\n")


def read_manifest(run_dir: Path) -> dict[str, Any]:
    path = run_dir / MANIFEST
    try:
        obj = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError) as exc:
        raise SwarmtaiError(f"corrupt {path}: {type(exc).__name__}") from exc
    if (
        not isinstance(obj, dict)
        or obj.get("format") != PACKED_FORMAT
        or not isinstance(obj.get("generations"), int)
        or isinstance(obj.get("generations"), bool)
        or obj["generations"] < 0
    ):
        raise SwarmtaiError(f"corrupt {path}: not a {PACKED_FORMAT} manifest")
    return obj


def _xz_text(path: Path) -> str:
    try:
        return lzma.decompress(path.read_bytes()).decode("utf-8")
    except (OSError, lzma.LZMAError, UnicodeDecodeError, EOFError) as exc:
        raise SwarmtaiError(f"cannot read {path}: {type(exc).__name__}") from exc


def read_packed_population(run_dir: Path) -> list[dict[str, npt.NDArray[Any]]]:
    """Every generation's population arrays of a packed run."""
    path = run_dir / POPULATION
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except (ValueError, zipfile.BadZipFile, EOFError, OSError, lzma.LZMAError) as exc:
        raise SwarmtaiError(f"cannot read {path}: not a valid packed population") from exc
    try:
        return split_population(arrays)
    except (KeyError, ValueError, TypeError) as exc:
        raise SwarmtaiError(f"cannot read {path}: not a valid packed population") from exc


def read_packed_best(run_dir: Path) -> list[Any]:
    """The best genomes' JSON objects of a packed run, in generation order (unchecked: the
    genome reader checks each)."""
    path = run_dir / BEST
    out = []
    for i, line in enumerate(_xz_text(path).splitlines()):
        try:
            out.append(json.loads(line))
        except (ValueError, RecursionError) as exc:
            raise SwarmtaiError(f"{path}: line {i + 1} is not JSON") from exc
    return out


def read_packed_checkpoint_text(run_dir: Path) -> str | None:
    """The checkpoint's text of a packed run (None: the run had none)."""
    path = run_dir / PACKED_CHECKPOINT
    return _xz_text(path) if path.exists() else None


def unpack_run(run_dir: Path) -> None:
    """Turn a packed run back into the loose layout, so that it can go on (the caller holds
    its lock and has validated it): the loose files and the checkpoint are written, then the
    manifest is removed, then the other packed files."""
    populations = read_packed_population(run_dir)
    genomes = read_packed_best(run_dir)
    checkpoint = read_packed_checkpoint_text(run_dir)
    if checkpoint is None:
        raise SwarmtaiError(f"{run_dir / PACKED_CHECKPOINT} is missing; the run cannot go on")
    for g, arrays in enumerate(populations):
        write_npz(population_path(run_dir, g), arrays)
    for g, genome in enumerate(genomes):
        write_text_atomic(best_path(run_dir, g), json.dumps(genome, indent=1) + "\n")
    write_text_atomic(run_dir / CHECKPOINT, checkpoint)
    (run_dir / MANIFEST).unlink()
    for name in (POPULATION, BEST, PACKED_CHECKPOINT):
        (run_dir / name).unlink(missing_ok=True)
