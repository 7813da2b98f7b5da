"""Packed runs (swarmtai.runs.packed, swarmtai.runs.compact; docs/evolution.md, "Packed runs"):
packed run reads back, a stopped run packed, moved and finished elsewhere ending as a run never
stopped, and a damaged packed run refused untouched."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from swarmtai.errors import SwarmtaiError
from swarmtai.neat.genome_json import genome_to_dict
from swarmtai.runs import FAULT_ENV, load_run, read_checkpoint
from swarmtai.runs.compact import run_dirs_below
from swarmtai.runs.packed import (
    BEST,
    MANIFEST,
    POPULATION,
    is_packed,
    population_arrays,
    read_manifest,
    split_population,
)
from tests.test_evolve import contents, swarmtai

TINY = ["--preset", "tiny-sharing", "--generations", "5", "--quiet"]


def copy_run(source: Path, target: Path) -> Path:
    """A run as a fresh clone has it: without the lock file (never committed)."""
    shutil.copytree(source, target, ignore=shutil.ignore_patterns(".swarmtai.lock"))
    return target


@pytest.fixture(scope="module")
def loose_run(tmp_path_factory) -> Path:
    """An uninterrupted 5-generation tiny-sharing run (PMCNS on b_simple), loose."""
    out = tmp_path_factory.mktemp("loose") / "run"
    done = swarmtai("evolve", *TINY, "--out", str(out))
    assert done.returncode == 0, done.stderr
    return out


@pytest.fixture(scope="module")
def packed_run(loose_run: Path, tmp_path_factory) -> Path:
    out = copy_run(loose_run, tmp_path_factory.mktemp("packed") / "run")
    done = swarmtai("pack", str(out))
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("packed 1 run (")
    return out


def test_population_arrays_round_trip_by_hand() -> None:
    """Two generations of 2 and 3 rows: concatenated with their row counts, fitness and
    integers exact, other floats rounded to float32 (0.1 -> 0.10000000149011612)."""
    gens = [
        {
            "fitness": np.array([0.1, 0.2]),
            "score": np.array([0.1, 1.0]),
            "complexity": np.array([3, 4]),
        },
        {
            "fitness": np.array([0.3, 0.4, 0.5]),
            "score": np.array([2.0, 3.0, 0.1]),
            "complexity": np.array([5, 6, 7]),
        },
    ]
    packed = population_arrays(gens)
    assert packed["fitness.rows"].tolist() == [2, 3]
    assert packed["fitness"].dtype == np.float64
    assert packed["score"].dtype == np.float32
    back = split_population(packed)
    assert [g["fitness"].tolist() for g in back] == [[0.1, 0.2], [0.3, 0.4, 0.5]]
    assert back[0]["score"].tolist() == [0.10000000149011612, 1.0]
    assert back[1]["complexity"].tolist() == [5, 6, 7]
    assert (
        split_population(population_arrays(back))[0]["score"].tolist() == back[0]["score"].tolist()
    )


def test_a_packed_run_holds_what_readers_need(loose_run: Path, packed_run: Path) -> None:
    assert is_packed(packed_run)
    assert not is_packed(loose_run)
    names = {p.name for p in packed_run.iterdir()}
    assert names == {
        "config.toml",
        ".swarmtai-run",
        "generations.jsonl",
        "archive.npz",
        "population.npz",
        "best.jsonl.xz",
        "checkpoint.json.xz",
        "packed.json",
        ".swarmtai.lock",
    }  # no population/, best/, checkpoint.json or run.rrd
    assert read_manifest(packed_run)["generations"] == 5
    loose, packed = load_run(loose_run), load_run(packed_run)
    assert packed.records == loose.records
    assert read_checkpoint(packed_run) == read_checkpoint(loose_run)
    for g in range(5):
        a, b = loose.population(g), packed.population(g)
        assert sorted(a) == sorted(b)
        assert np.array_equal(a["fitness"], b["fitness"])  # exact: the tables' thresholds
        assert np.array_equal(a["complexity"], b["complexity"])
        for key in ("score", "behaviour_simple", "behaviour_extra"):
            assert np.array_equal(a[key].astype(np.float32), b[key])
        assert genome_to_dict(loose.best_genome(g)) == genome_to_dict(packed.best_genome(g))
    for key in loose.archive:
        assert np.array_equal(loose.archive[key], packed.archive[key])
    assert (
        sum(p.stat().st_size for p in packed_run.iterdir())
        < sum(p.stat().st_size for p in loose_run.rglob("*") if p.is_file()) / 4
    )


def test_replay_best_reads_a_packed_run(packed_run: Path, tmp_path: Path) -> None:
    done = swarmtai(
        "replay", str(packed_run), "--best", "--steps", "20", "--rrd", str(tmp_path / "b.rrd")
    )
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "b.rrd").stat().st_size > 0


def test_a_stopped_run_packed_moved_and_finished_ends_as_one_never_stopped(
    loose_run: Path, packed_run: Path, tmp_path: Path
) -> None:
    stopped = tmp_path / "stopped"
    killed = swarmtai("evolve", *TINY, "--out", str(stopped), env={FAULT_ENV: "2:checkpoint"})
    assert killed.returncode == -9  # killed after generation 2's record, before its checkpoint
    assert swarmtai("pack", str(stopped)).returncode == 0
    assert read_manifest(stopped)["generations"] == 2  # generation 2's torn record discarded
    assert len(load_run(stopped).records) == 2
    moved = copy_run(stopped, tmp_path / "elsewhere" / "run")
    shutil.rmtree(stopped)
    done = swarmtai("evolve", "--resume", str(moved), "--quiet")
    assert done.returncode == 0, done.stderr
    assert not is_packed(moved)  # a run goes on loose
    assert swarmtai("pack", str(moved)).returncode == 0
    assert contents(moved) == contents(packed_run)  # byte for byte, timings aside
    again = copy_run(loose_run, tmp_path / "loose-copy")
    assert contents(again) != contents(moved)  # the comparison sees the layout


def test_a_damaged_packed_run_is_refused_untouched(packed_run: Path, tmp_path: Path) -> None:
    for name, damage in (
        (POPULATION, b"not a zip"),
        (BEST, b"\xfd7zXZ\x00 torn"),
        (MANIFEST, b"{"),
    ):
        run = copy_run(packed_run, tmp_path / name)
        (run / name).write_bytes(damage)
        before = contents(run)
        done = swarmtai("evolve", "--resume", str(run), "--quiet")
        assert done.returncode == 2
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1
        assert lines[0].startswith("error: ")
        assert "Traceback" not in done.stderr
        assert contents(run) == before


def test_pack_refuses_what_is_not_a_run(tmp_path: Path) -> None:
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("mine")
    done = swarmtai("pack", str(tmp_path / "mine"))
    assert done.returncode == 2
    assert done.stderr == f"error: {tmp_path / 'mine'} holds no swarmtai run directory\n"
    assert (tmp_path / "mine" / "notes.txt").read_text() == "mine"
    with pytest.raises(SwarmtaiError, match="not a folder"):
        run_dirs_below(tmp_path / "missing")
