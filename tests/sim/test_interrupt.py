"""A Ctrl-C while the Taichi simulator runs a batch arrives when the batch is done, never inside
Taichi's own Python layer: there an interrupt half-builds the kernel's argument pack, whose
``__del__`` then prints a traceback as the process exits (seen on ``swarmtai evolve``)."""

from __future__ import annotations

import gc
import signal
import sys
import traceback
from collections.abc import Callable
from pathlib import Path
from types import FrameType
from typing import Any

import numpy as np
import pytest
import taichi

from swarmtai.neat.phenotype import compile_genome
from swarmtai.sim.taichi_sim import TaichiSimulator
from swarmtai.tasks import get_task
from swarmtai.tasks.placement import random_poses
from swarmtai.world.params import SimParams
from tests.genomes import random_complex
from tests.sim.test_layouts import assert_same

TAICHI = str(Path(taichi.__file__).parent)


def traced(run: Callable[[], Any], at: int | None) -> tuple[Any, int]:
    """Run ``run`` counting the lines executed in Taichi's Python code; with ``at``, raise a
    SIGINT on that line. Returns the result and the count."""
    lines = 0

    def local(frame: FrameType, event: str, arg: Any) -> Any:
        nonlocal lines
        if event == "line":
            if lines == at:
                signal.raise_signal(signal.SIGINT)
            lines += 1
        return local

    def calls(frame: FrameType, event: str, arg: Any) -> Any:
        return local if frame.f_code.co_filename.startswith(TAICHI) else None

    sys.settrace(calls)
    try:
        return run(), lines
    finally:
        sys.settrace(None)


@pytest.mark.parametrize("device_arrays", [False, True])
def test_a_ctrl_c_inside_taichi_waits_for_the_batch(
    taichi_cpu: str, monkeypatch: pytest.MonkeyPatch, device_arrays: bool
) -> None:
    task = get_task("sharing")
    rng = np.random.default_rng(3)
    phenotypes = [compile_genome(random_complex(task.n_inputs, rng)) for _ in range(2)]
    poses = random_poses(2, 5, SimParams(), rng, energy=True)
    sim = TaichiSimulator(task, device_arrays=device_arrays)

    def run() -> Any:
        return sim.run(phenotypes, poses, steps=60, trace=True)

    expected = run()  # compiled: what follows is the Python of every later batch
    _, lines = traced(run, at=None)
    assert lines > 100  # the pack, the ndarrays, the reads: the lines an interrupt can meet
    unraisable: list[Any] = []
    monkeypatch.setattr(sys, "unraisablehook", unraisable.append)
    for at in np.linspace(0, lines - 1, 12).astype(int):
        with pytest.raises(KeyboardInterrupt) as info:
            traced(run, at=int(at))
        frames = traceback.extract_tb(info.tb)
        assert frames[-1].filename.endswith("swarmtai/interrupt.py"), (at, frames[-1])
        assert not any(f.filename.startswith(TAICHI) for f in frames)
        gc.collect()  # a half-built pack's __del__ would run here
        assert unraisable == []
        assert_same(expected, run())  # the simulator is whole
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
