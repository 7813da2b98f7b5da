"""The one place that initialises Taichi (``ti.init``).

``init(arch)`` is idempotent for one architecture; asking for another in the same process is an
error, because re-initialising Taichi recompiles every kernel (docs/performance.md).
"""

from __future__ import annotations

import contextlib
import io
import os

from swarmtai.errors import SwarmtaiError
from swarmtai.interrupt import deferred_interrupt

ARCHS = ("cpu", "cuda", "vulkan")
_current: str | None = None


def init(arch: str = "cpu") -> None:
    """Initialise Taichi on ``arch`` (cpu, cuda or vulkan) once per process."""
    global _current
    if arch not in ARCHS:
        raise SwarmtaiError(f"unknown arch '{arch}' (choose from {', '.join(ARCHS)})")
    if _current == arch:
        return
    if _current is not None:
        raise SwarmtaiError(f"taichi is already running on {_current}; cannot switch to {arch}")
    os.environ.setdefault("ENABLE_TAICHI_HEADER_PRINT", "0")
    import taichi as ti

    try:
        # ti.init prints "[Taichi] Starting on arch=..." unconditionally: keep stdout clean
        # for --json output.
        with contextlib.redirect_stdout(io.StringIO()), deferred_interrupt():
            ti.init(
                arch=getattr(ti, arch),
                enable_fallback=False,
                offline_cache=True,
                log_level=ti.ERROR,  # its warnings (e.g. "libcuda.so not found") are noise here
                # no fast-math: the compiler may not reorder a float sum, so every code path
                # that adds the same terms in the same order gets the same floats
                # (kernels.network; docs/performance.md)
                fast_math=False,
            )
    except Exception as exc:  # Taichi raises plain RuntimeErrors for missing devices
        raise SwarmtaiError(f"cannot start taichi on {arch}: {exc}") from exc
    _current = arch


def current() -> str | None:
    """The architecture Taichi runs on, or None before :func:`init`."""
    return _current
