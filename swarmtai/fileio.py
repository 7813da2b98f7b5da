"""Files in and out: atomic writes (readers see the old file or the new one, never half of
one), bounded reads of the user's input files, checks of output paths, and ``tomllib`` on every
supported Python (the standard library's from 3.11, ``tomli`` before)."""

from __future__ import annotations

import functools
import os
import stat
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import IO

from swarmtai.errors import SwarmtaiError

if sys.version_info >= (3, 11):
    import tomllib as tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib  # noqa: F401 (re-exported: the readers take it from here)

MAX_INPUT_BYTES = 256 * 2**20
"""Input files (genomes, poses) larger than this are refused rather than read."""


@functools.lru_cache(maxsize=1)
def _umask() -> int:
    """The process's umask (read once: os.umask can only be read by setting it)."""
    current = os.umask(0o022)
    os.umask(current)
    return current


def read_input_bytes(path: Path, what: str, error: type[SwarmtaiError] = SwarmtaiError) -> bytes:
    """The bytes of a user's input file; anything else (missing, a folder, a pipe or device,
    too large) is ``error`` with one line naming the file."""
    try:
        info = path.stat()
    except OSError as exc:
        raise error(f"cannot read {what} {path}: {exc.strerror}") from exc
    if not stat.S_ISREG(info.st_mode):
        raise error(f"{what} {path} is not a regular file")
    if info.st_size > MAX_INPUT_BYTES:
        raise error(f"{what} {path} is larger than {MAX_INPUT_BYTES // 2**20} MiB")
    try:
        return path.read_bytes()
    except OSError as exc:
        raise error(f"cannot read {what} {path}: {exc.strerror}") from exc


def read_input_text(path: Path, what: str, error: type[SwarmtaiError] = SwarmtaiError) -> str:
    """The UTF-8 text of a user's input file; anything else (missing, a folder, a pipe or
    device, too large, undecodable) is ``error`` with one line naming the file."""
    try:
        return read_input_bytes(path, what, error).decode("utf-8")
    except UnicodeDecodeError:
        raise error(f"{what} {path} is not UTF-8 text") from None


def write_atomic(path: Path, write: Callable[[IO[bytes]], object]) -> None:
    """Call ``write`` on a temporary file beside ``path``, fsync it and rename it over ``path``.
    The file gets the permissions a plain ``open`` would give it (0666 less the umask)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, 0o666 & ~_umask())
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_text_atomic(path: Path, text: str) -> None:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    write_atomic(path, lambda fh: fh.write(text.encode("utf-8")))


def check_out_path(path: Path) -> None:
    """An output folder (a run's, a study's, a report's) must not be /, the home directory, a
    file, or below a file."""
    resolved = path.resolve()
    if resolved == Path(resolved.anchor) or resolved == Path.home().resolve():
        raise SwarmtaiError(f"--out {path} is {resolved}; give a folder of its own for the run")
    if path.exists() and not path.is_dir():
        raise SwarmtaiError(f"--out {path} is a file, not a folder")
    for parent in resolved.parents:
        if parent.exists() and not parent.is_dir():
            raise SwarmtaiError(f"--out {path} lies below {parent}, which is a file")


def check_output_file(path: Path, option: str) -> None:
    """An output file's path must not be a folder, and its folder must exist."""
    if path.is_dir():
        raise SwarmtaiError(f"{option} {path} is a folder; give a file name")
    if not path.parent.is_dir():
        raise SwarmtaiError(f"{option} {path}: the folder {path.parent} does not exist")
