"""The packed run directory: a run's per-generation files in a few compressed files, small
enough to commit (docs/evolution.md, "Packed runs").

```
RUN_DIR/
  config.toml, .swarmtai-run, generations.jsonl   as in every run (unchanged)
  population.npz       every generation's population arrays, each concatenated over the
                       generations (``KEY``) with the rows each generation has (``KEY.rows``),
                       stored by the encodings below; LZMA-compressed members
  best.jsonl.xz        the best genome of generation g on line g (genome JSON)
  archive.npz          the novelty archive, exact, LZMA-compressed members
  checkpoint.json.xz   checkpoint.json, exact
  packed.json          the manifest, written last: the format and the generations it holds
```

How each population array is stored (format /2; the manifest's ``encodings`` names them, so
reading needs nothing but the file):

- **joined**: an array that is, exactly, two others side by side (b_cmcl is b_cm beside b_cl,
  Eq. 5) is not stored; reading joins its parts again. Exact.
- **table**: a float array with at most 256 distinct values (b_cl: cluster counts averaged over
  the trials, multiples of 1/70 with 7 robots) is stored as uint8 codes (``KEY``) and the values
  (``KEY.table``). Exact.
- **grid**: a behaviour whose measure declares a grid (``Behaviour.packed_step``; b_cm, a
  continuous normalised distance) is rounded to a multiple of the step and stored as integer
  codes differenced along each row (a b_cm row is a time series: neighbouring samples are
  close). The error is at most half a step, and rounding twice is rounding once, so a run
  packed, resumed and packed again ends on the bytes an uninterrupted run packs to.
- otherwise fitness and integers exact, the other floats (scores, behaviours) rounded to
  float32. Format /1 stored every array this way; it is read as before, and packing a /1 run
  rewrites it as /2.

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
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from swarmtai.errors import SwarmtaiError
from swarmtai.fileio import write_atomic, write_text_atomic
from swarmtai.runs.layout import CHECKPOINT, best_path, npz_bytes, population_path, write_npz

PACKED_FORMAT = "swarmtai-packed-run/2"
READ_FORMATS = ("swarmtai-packed-run/1", PACKED_FORMAT)
"""The packed formats this version reads (it writes :data:`PACKED_FORMAT`)."""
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
TABLE = ".table"
TABLE_SIZE = 256
"""A float array with at most this many distinct values is stored as uint8 codes (exact)."""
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
    grids: Mapping[str, float] | None = None,
) -> tuple[dict[str, npt.NDArray[Any]], dict[str, Any]]:
    """``population.npz``'s arrays from each generation's population arrays (the loose
    ``population/gen-NNNN.npz``), and their encodings (module docstring): per key the
    generations concatenated along the first axis, then encoded, and the rows of each
    generation. ``grids``: the step of each array rounded to a grid. Every generation must hold
    the same keys."""
    if not generations:
        return {}, {}
    keys = sorted(generations[0])
    joined: dict[str, npt.NDArray[Any]] = {}
    rows: dict[str, npt.NDArray[np.int64]] = {}
    for key in keys:
        parts = []
        for g, arrays in enumerate(generations):
            if sorted(arrays) != keys:
                raise SwarmtaiError(f"generation {g} holds other population arrays than 0")
            parts.append(np.asarray(arrays[key]))
        joined[key] = np.concatenate(parts, axis=0)
        rows[key] = np.array([len(p) for p in parts], np.int64)
    out: dict[str, npt.NDArray[Any]] = {}
    encodings: dict[str, Any] = {}
    for key, value in joined.items():
        out[key + ROWS] = rows[key]
        parts_of = _parts_of(key, joined)
        if parts_of is not None:
            encodings[key] = {"joined": list(parts_of)}
            continue
        encoded, encoding = _encode(key, value, (grids or {}).get(key))
        out.update({key + suffix: a for suffix, a in encoded.items()})
        if encoding is not None:
            encodings[key] = encoding
    return out, encodings


def _parts_of(key: str, arrays: Mapping[str, npt.NDArray[Any]]) -> tuple[str, str] | None:
    """The two other (rows, columns) float arrays that ``arrays[key]`` is, exactly, side by
    side (first, second), if any."""
    value = arrays[key]
    if value.ndim != 2 or value.dtype != np.float64:
        return None
    candidates = [
        k
        for k, a in arrays.items()
        if k != key
        and a.ndim == 2
        and a.dtype == np.float64
        and a.shape[0] == value.shape[0]
        and 0 < a.shape[1] < value.shape[1]
    ]
    for first in candidates:
        width = arrays[first].shape[1]
        if not np.array_equal(arrays[first], value[:, :width]):
            continue
        for second in candidates:
            if second == first or arrays[second].shape[1] != value.shape[1] - width:
                continue
            if np.array_equal(arrays[second], value[:, width:]):
                return first, second
    return None


def _encode(
    key: str, value: npt.NDArray[Any], step: float | None
) -> tuple[dict[str, npt.NDArray[Any]], dict[str, Any] | None]:
    """One array's stored members (name suffix -> array) and its encoding (None: as it is, or
    rounded to float32 by :func:`stored_dtype`)."""
    if value.dtype != np.float64:
        return {"": value}, None
    if step is not None and np.isfinite(value).all():
        # before the table: a gridded array may have few distinct values once rounded, and
        # only rounding it again gives the same bytes when a resumed run is packed again
        codes = np.round(value / step).astype(np.int64)
        if codes.ndim == 2:
            codes = np.diff(codes, axis=1, prepend=0)
        return {"": _narrowest(codes)}, {"grid": step}
    bits = np.ascontiguousarray(value).view(np.int64)  # the table is exact to the bit
    distinct = np.unique(bits)
    if distinct.size <= TABLE_SIZE:
        codes = np.searchsorted(distinct, bits).astype(np.uint8)
        return {"": codes, TABLE: distinct.view(np.float64)}, {"table": True}
    return {"": value.astype(stored_dtype(key, value))}, None


def _narrowest(codes: npt.NDArray[np.int64]) -> npt.NDArray[Any]:
    """``codes`` in the narrowest signed integer type that holds them."""
    for dtype in (np.int8, np.int16, np.int32):
        info = np.iinfo(dtype)
        if codes.size == 0 or (codes.min() >= info.min and codes.max() <= info.max):
            return codes.astype(dtype)
    return codes


def _decode(
    key: str, arrays: Mapping[str, npt.NDArray[Any]], encodings: Mapping[str, Any]
) -> npt.NDArray[Any]:
    """The concatenated array ``key`` as packing stored it (float32-rounded floats as float64,
    gridded ones on their grid)."""
    encoding = encodings.get(key)
    if encoding is None:
        value = arrays[key]
        return value.astype(np.float64) if value.dtype == np.float32 else value
    if "joined" in encoding:
        first, second = encoding["joined"]
        return np.concatenate(
            [_decode(first, arrays, encodings), _decode(second, arrays, encodings)], axis=1
        )
    if "table" in encoding:
        return np.asarray(arrays[key + TABLE], np.float64)[arrays[key]]
    codes = np.asarray(arrays[key], np.int64)
    if codes.ndim == 2:
        codes = np.cumsum(codes, axis=1)
    return codes * float(encoding["grid"])


def split_population(
    arrays: Mapping[str, npt.NDArray[Any]], encodings: Mapping[str, Any] | None = None
) -> list[dict[str, npt.NDArray[Any]]]:
    """The inverse of :func:`population_arrays`: each generation's arrays (floats as float64,
    the rounded ones rounded)."""
    encodings = encodings or {}
    keys = sorted(k[: -len(ROWS)] for k in arrays if k.endswith(ROWS))
    if not keys:
        return []
    rows = {k: arrays[k + ROWS] for k in keys}
    counts = {len(r) for r in rows.values()}
    if len(counts) != 1:
        raise SwarmtaiError("packed population arrays of different generation counts")
    n = counts.pop()
    out: list[dict[str, npt.NDArray[Any]]] = [{} for _ in range(n)]
    for key in keys:
        value = _decode(key, arrays, encodings)
        ends = np.cumsum(rows[key])
        if len(ends) and ends[-1] != len(value):
            raise SwarmtaiError(f"packed population array {key} does not hold its rows")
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
    grids: Mapping[str, float] | None = None,
) -> None:
    """Write a packed run's files, each atomically, the manifest last. ``grids``: the step of
    each population array rounded to a grid (module docstring)."""
    if len(populations) != len(best_genomes):
        raise SwarmtaiError("a packed run needs one best genome per generation")
    arrays, encodings = population_arrays(populations, grids)
    data = npz_bytes(arrays, zipfile.ZIP_LZMA)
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
        "encodings": encodings,
        "rounded_to_float32": sorted(
            k
            for k, v in populations[0].items()
            if k not in encodings and stored_dtype(k, np.asarray(v)) == np.float32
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
        or obj.get("format") not in READ_FORMATS
        or not isinstance(obj.get("encodings", {}), dict)
        or not isinstance(obj.get("generations"), int)
        or isinstance(obj.get("generations"), bool)
        or obj["generations"] < 0
    ):
        raise SwarmtaiError(f"corrupt {path}: not a packed-run manifest")
    return obj


def _xz_text(path: Path) -> str:
    try:
        return lzma.decompress(path.read_bytes()).decode("utf-8")
    except (OSError, lzma.LZMAError, UnicodeDecodeError, EOFError) as exc:
        raise SwarmtaiError(f"cannot read {path}: {type(exc).__name__}") from exc


def read_packed_population(run_dir: Path) -> list[dict[str, npt.NDArray[Any]]]:
    """Every generation's population arrays of a packed run."""
    encodings = read_manifest(run_dir).get("encodings", {})
    path = run_dir / POPULATION
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except (ValueError, zipfile.BadZipFile, EOFError, OSError, lzma.LZMAError) as exc:
        raise SwarmtaiError(f"cannot read {path}: not a valid packed population") from exc
    try:
        return split_population(arrays, encodings)
    except (KeyError, ValueError, TypeError, IndexError, AttributeError) as exc:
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
