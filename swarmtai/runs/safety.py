"""Safety of the run directory: recognising a run (its marker), removing only the files a run
wrote and only in a run directory, and the lock that keeps two processes off one run."""

from __future__ import annotations

import contextlib
import errno
import hashlib
import json
import os
from pathlib import Path
from typing import Any

from swarmtai.errors import SwarmtaiError
from swarmtai.fileio import check_out_path, write_text_atomic
from swarmtai.runs.layout import (
    ARCHIVE,
    CHECKPOINT,
    CONFIG,
    GENERATION_FILE,
    GENERATIONS,
    LOCK,
    MARKER,
    RECORDING,
    RUN_FORMAT,
)
from swarmtai.runs.packed import PACKED_FILES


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
