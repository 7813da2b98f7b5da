"""Every registered behaviour measure as a run's novelty characterisation: its values scored,
archived and stored in the population files (dense vectors of the declared dimension, or sparse
counts), and a run SIGKILLed mid-generation resuming to the uninterrupted run's files."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from swarmtai import api
from swarmtai.behaviours import BEHAVIOURS
from swarmtai.behaviours.values import SparseCounts
from swarmtai.runs import FAULT_ENV
from tests.search.golden import digests

PRESET = {"aggregation": "smoke-aggregation", "sharing": "tiny-sharing"}
"""Each task's smallest preset (12 genomes x 2 trials x 150 steps)."""
CASES = [(name, (behaviour.tasks or tuple(PRESET))[0]) for name, behaviour in BEHAVIOURS.items()]
"""Each measure on the first task it is defined for."""


def settings(name: str) -> list[str]:
    return [
        "search.mode=novelty",
        f"search.behaviour={name}",
        "log.rerun=false",
        "run.generations=3",
    ]


@pytest.mark.parametrize(("name", "task"), CASES, ids=[n for n, _ in CASES])
def test_a_measure_scores_archives_stores_and_resumes(
    name: str, task: str, tmp_path: Path, taichi_cpu
) -> None:
    whole = api.evolve(PRESET[task], tmp_path / "whole", overrides=settings(name))
    behaviour = BEHAVIOURS[name]
    for g in range(3):
        values = whole.behaviour_values(name, g)
        assert isinstance(values, SparseCounts) == behaviour.sparse
        if not behaviour.sparse:
            assert values.shape[0] == 12
            assert np.all(np.isfinite(values))
        scores = whole.population(g)["score"]
        assert scores.shape == (12,)
        assert np.all(np.isfinite(scores))
        assert np.all(scores >= 0.0)  # novelty: a mean distance
    archived = whole.archive
    assert len(archived["generation"]) == whole.records[-1]["archive_size"]
    killed = tmp_path / "killed"
    died = subprocess.run(
        [sys.executable, "-m", "swarmtai", "evolve", "--preset", PRESET[task], "--quiet"]
        + [a for s in settings(name) for a in ("--set", s)]
        + ["--out", str(killed)],
        capture_output=True,
        text=True,
        env={**os.environ, FAULT_ENV: "1:archive"},
    )
    assert died.returncode == -signal.SIGKILL, died.stderr
    api.evolve(PRESET[task], killed, resume=True)
    assert digests(killed) == digests(tmp_path / "whole")
