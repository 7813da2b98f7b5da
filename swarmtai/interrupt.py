"""Ctrl-C held back over work that must not be cut in the middle.

Python delivers a SIGINT as a ``KeyboardInterrupt`` at whichever bytecode its main thread runs
next. Two places must not be cut there:

- writing a generation's files (swarmtai.evolve): a run always stops between two complete
  generations;
- Taichi's own Python layer (swarmtai.sim.taichi_sim): an interrupt inside the constructor of
  a kernel's argument pack or an ndarray leaves a half-built object whose ``__del__`` then
  prints "Exception ignored ... Traceback" as the process exits. Nothing is lost by holding
  the signal there: a running kernel is C++ code, and Python could not deliver it before the
  kernel returned anyway.

:func:`deferred_interrupt` records the signal while its block runs and delivers it when the
block ends, to whatever handler was in place before (the default one raises
``KeyboardInterrupt``; an outer :func:`deferred_interrupt` records it in turn; a sweep's handler
stops the sweep). It does nothing outside the main thread, where Python delivers no signal.
As a decorator (``@deferred_interrupt()``) it holds the signal over each call of a function.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator
from types import FrameType


@contextlib.contextmanager
def deferred_interrupt() -> Iterator[None]:
    """Hold back SIGINT while the block runs, then hand it to the handler it would have met."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[FrameType | None] = []
    previous = signal.signal(signal.SIGINT, lambda signum, frame: caught.append(frame))
    try:
        yield
    finally:
        # a handler installed outside Python reads as None: the default action then stands
        signal.signal(signal.SIGINT, signal.SIG_DFL if previous is None else previous)
    if caught:
        if callable(previous):
            previous(signal.SIGINT, caught[0])
        else:  # SIG_IGN or SIG_DFL: the signal meets the action it would have met
            signal.raise_signal(signal.SIGINT)


__all__ = ["deferred_interrupt"]
