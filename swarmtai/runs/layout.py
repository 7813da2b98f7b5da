"""The run directory's layout (the README): its files, their names and formats, and the
``.npz`` files they are written in. Self-describing, append-only, no pickle.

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

import io
import lzma
import re
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from swarmtai.errors import SwarmtaiError
from swarmtai.fileio import write_atomic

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


def npz_bytes(arrays: dict[str, npt.NDArray[Any]], compression: int = zipfile.ZIP_STORED) -> bytes:
    """A .npz with fixed timestamps (np.savez stamps the current time), so identical arrays give
    identical bytes: uncompressed (every generation of a running run) or, with
    ``compression=zipfile.ZIP_LZMA``, LZMA-compressed members (a packed run; ``np.load`` reads
    both)."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression) as zf:
        for name in sorted(arrays):
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = compression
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
