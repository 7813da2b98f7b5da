"""Every registered search strategy through `swarmtai evolve`: its scores, archive, record and
checkpoint in the run files, and a run SIGKILLed mid-generation resuming to the uninterrupted
one's files."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from swarmtai.config import build_config
from swarmtai.reproduce import VARIANT_PRESETS
from swarmtai.runs import FAULT_ENV, load_run, read_checkpoint
from swarmtai.search.strategies import STRATEGIES
from tests.search.golden import digests

SMALL = ["--generations", "3", "--population", "12", "--quiet", "--set", "log.rerun=false"]
SMALL += ["--set", "sim.steps=300", "--set", "sim.energy_max=120.0"]


def evolve(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "swarmtai.cli", "evolve", *args],
        capture_output=True,
        text=True,
        env={**os.environ, **(env or {})},
    )


@pytest.mark.parametrize("mode", list(STRATEGIES))
def test_a_strategy_runs_stores_and_resumes(mode: str, tmp_path: Path) -> None:
    start = ["--preset", "tiny-sharing", "--set", f"search.mode={mode}", *SMALL]
    whole, killed = tmp_path / "whole", tmp_path / "killed"
    done = evolve(*start, "--out", str(whole))
    assert done.returncode == 0, done.stderr
    run = load_run(whole)
    strategy = STRATEGIES[mode]
    fresh = build_config("tiny-sharing", [f"search.mode={mode}"]).search.strategy(3)
    assert set(fresh.record()) <= set(run.records[0])
    checkpoint = read_checkpoint(whole)
    assert checkpoint is not None
    assert strategy.check_state(checkpoint.strategy, fresh.options) is None
    assert checkpoint.archive_size == run.records[-1]["archive_size"]
    if strategy.uses_behaviour:
        assert checkpoint.archive_size == len(run.archive["generation"])
        assert ("fitness" in run.archive) == strategy.keeps_fitness
    else:
        assert checkpoint.archive_size == 0
    scores = run.population(2)["score"]
    assert scores.shape == (12,)
    assert np.all(np.isfinite(scores))
    died = evolve(*start, "--out", str(killed), env={FAULT_ENV: "1:archive"})
    assert died.returncode == -signal.SIGKILL
    resumed = evolve("--resume", str(killed), "--quiet")
    assert resumed.returncode == 0, resumed.stderr
    assert digests(killed) == digests(whole)
    assert json.loads((killed / "checkpoint.json").read_text())["format"].endswith("/2")


SMALL_SIZE = {
    # 150 steps sample 3 positions: b_cmcl's last distance and last cluster count are 2 and 5
    "aggregation-map-elites": ["--set", "search.map_elites_x=2", "--set", "search.map_elites_y=5"],
}


@pytest.mark.parametrize("preset", VARIANT_PRESETS)
def test_the_variant_presets_run_from_the_command_line(preset: str, tmp_path) -> None:
    """Each variant's preset, at a small size, through `swarmtai evolve`: its record fields and
    its options in config.toml."""
    out = tmp_path / preset
    small = [
        "evolve",
        "--preset",
        preset,
        "--out",
        str(out),
        "--quiet",
        *SMALL_SIZE.get(preset, []),
    ]
    small += ["--generations", "2", "--population", "12", "--trials", "2"]
    small += ["--set", "sim.steps=150", "--set", "run.post_trials=2", "--set", "log.rerun=false"]
    done = subprocess.run(
        [sys.executable, "-m", "swarmtai.cli", *small],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    run = load_run(out)
    assert len(run.records) == 2
    overrides = SMALL_SIZE.get(preset, [])[1::2]  # the --set values
    config = build_config(preset, overrides, {"run.generations": 2, "neat.population": 12})
    assert run.config["search"] == json.loads(json.dumps(config.to_dict()["search"]))
    assert set(config.search.strategy(2).record()) <= set(run.records[-1])
