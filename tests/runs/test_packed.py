"""Packed runs (swarmtai.runs.packed, swarmtai.runs.compact; docs/evolution.md, "Packed runs"):
packed run reads back, a stopped run packed, moved and finished elsewhere ending as a run never
stopped, and a damaged packed run refused untouched."""

from __future__ import annotations

import json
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
    PACKED_FORMAT,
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
    """Two generations of 2 and 300 rows (more distinct values than a table holds):
    concatenated with their row counts, fitness and integers exact, other floats rounded to
    float32 (0.1 -> 0.10000000149011612)."""
    rng = np.random.default_rng(1)
    gens = [
        {
            "fitness": np.array([0.1, 0.2]),
            "score": np.array([0.1, 1.0]),
            "complexity": np.array([3, 4]),
        },
        {
            "fitness": rng.uniform(0, 1, 300),
            "score": rng.uniform(0, 1, 300),
            "complexity": np.arange(300),
        },
    ]
    packed, encodings = population_arrays(gens)
    assert encodings == {}
    assert packed["fitness.rows"].tolist() == [2, 300]
    assert packed["fitness"].dtype == np.float64
    assert packed["score"].dtype == np.float32
    back = split_population(packed)
    assert back[0]["fitness"].tolist() == [0.1, 0.2]
    assert np.array_equal(back[1]["fitness"], gens[1]["fitness"])
    assert back[0]["score"].tolist() == [0.10000000149011612, 1.0]
    assert back[1]["complexity"].tolist() == list(range(300))
    again, _ = population_arrays(back)
    assert split_population(again)[0]["score"].tolist() == back[0]["score"].tolist()


def test_population_arrays_table_join_and_grid_by_hand() -> None:
    """Generations of 100 and 50 rows. The fitness with 2 distinct values is a table (exact);
    b_cl with 3 (-0.0 among them) a table exact to the bit; b_cmcl, b_cm beside b_cl, their join;
    b_cm rounded to its grid of 0.25 (a grid before a table: once rounded it has 5 distinct
    values) and differenced along its rows. Rounding twice is rounding once: packed again, the
    same arrays."""
    rng = np.random.default_rng(0)
    gens = []
    for rows in (100, 50):
        cm = rng.uniform(0.0, 1.0, (rows, 3))
        cl = rng.choice([1 / 7, 2 / 7, -0.0], (rows, 2))
        gens.append(
            {
                "fitness": np.where(np.arange(rows) % 2 == 0, 0.1, 0.2),
                "behaviour_cm": cm,
                "behaviour_cl": cl,
                "behaviour_cmcl": np.concatenate([cm, cl], axis=1),
            }
        )
    packed, encodings = population_arrays(gens, {"behaviour_cm": 0.25})
    assert encodings == {
        "behaviour_cl": {"table": True},
        "behaviour_cm": {"grid": 0.25},
        "behaviour_cmcl": {"joined": ["behaviour_cm", "behaviour_cl"]},
        "fitness": {"table": True},
    }
    assert "behaviour_cmcl" not in packed
    assert packed["behaviour_cmcl.rows"].tolist() == [100, 50]
    assert packed["fitness"][:4].tolist() == [0, 1, 0, 1]
    assert packed["fitness.table"].tolist() == [0.1, 0.2]
    assert packed["behaviour_cl"].dtype == np.uint8
    assert packed["behaviour_cl.table"].size == 3
    cm = np.concatenate([g["behaviour_cm"] for g in gens])
    codes = np.round(cm / 0.25).astype(int)
    assert packed["behaviour_cm"].dtype == np.int8
    assert packed["behaviour_cm"].tolist() == np.diff(codes, axis=1, prepend=0).tolist()
    back = split_population(packed, encodings)
    for g, b in zip(gens, back, strict=True):
        assert b["fitness"].tolist() == g["fitness"].tolist()
        assert np.array_equal(b["behaviour_cl"].view(np.int64), g["behaviour_cl"].view(np.int64))
        assert np.abs(b["behaviour_cm"] - g["behaviour_cm"]).max() <= 0.125
        assert np.array_equal(b["behaviour_cm"], np.round(g["behaviour_cm"] * 4) / 4)
        assert np.array_equal(
            b["behaviour_cmcl"], np.concatenate([b["behaviour_cm"], b["behaviour_cl"]], axis=1)
        )
    again, same = population_arrays(back, {"behaviour_cm": 0.25})
    assert same == encodings
    assert sorted(again) == sorted(packed)
    assert all(np.array_equal(again[k], packed[k]) for k in packed)


def test_a_run_packed_in_format_1_is_read_and_packed_again_as_2(
    loose_run: Path, packed_run: Path, tmp_path: Path
) -> None:
    """A /1 run (every float but the fitness to float32, no encodings) reads as before, and
    ``swarmtai pack`` rewrites it in the current format."""
    old = copy_run(packed_run, tmp_path / "old")
    gens = [load_run(loose_run).population(g) for g in range(5)]
    arrays = {}
    for key in sorted(gens[0]):
        joined = np.concatenate([g[key] for g in gens])
        rounded = joined.dtype == np.float64 and key != "fitness"
        arrays[key] = joined.astype(np.float32) if rounded else joined
        arrays[key + ".rows"] = np.array([len(g[key]) for g in gens], np.int64)
    np.savez_compressed(old / POPULATION, **arrays)
    manifest = {"format": "swarmtai-packed-run/1", "generations": 5, "rounded_to_float32": []}
    (old / MANIFEST).write_text(json.dumps(manifest))
    assert read_manifest(old)["format"] == "swarmtai-packed-run/1"
    first = load_run(old)
    assert np.array_equal(first.population(4)["fitness"], gens[4]["fitness"])
    assert np.array_equal(first.population(4)["score"], gens[4]["score"].astype(np.float32))
    read_as_1 = [first.population(g) for g in range(5)]
    assert swarmtai("pack", str(old)).returncode == 0
    assert read_manifest(old)["format"] == PACKED_FORMAT
    converted = load_run(old)
    for g in range(5):  # the values /1 held, now in /2's encodings
        assert sorted(converted.population(g)) == sorted(read_as_1[g])
        for key, value in read_as_1[g].items():
            assert np.array_equal(converted.population(g)[key], value)
    mine, theirs = contents(old), contents(packed_run)
    assert {k: v for k, v in mine.items() if k not in (POPULATION, MANIFEST)} == {
        k: v for k, v in theirs.items() if k not in (POPULATION, MANIFEST)
    }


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
    encodings = read_manifest(packed_run)["encodings"]
    loose, packed = load_run(loose_run), load_run(packed_run)
    assert packed.records == loose.records
    assert read_checkpoint(packed_run) == read_checkpoint(loose_run)
    for g in range(5):
        a, b = loose.population(g), packed.population(g)
        assert sorted(a) == sorted(b)
        assert np.array_equal(a["fitness"], b["fitness"])  # exact: the tables' thresholds
        assert np.array_equal(a["complexity"], b["complexity"])
        for key in ("score", "behaviour_simple", "behaviour_extra"):
            if key in encodings:  # a tiny run's few distinct values: a table, exact
                assert encodings[key] == {"table": True}
                assert np.array_equal(a[key], b[key])
            else:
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


def test_an_aggregation_run_stopped_packed_and_finished_ends_as_one_never_stopped(
    tmp_path: Path,
) -> None:
    """The same on aggregation, whose packed population uses every encoding: b_cm on its grid,
    b_cl a table, b_cmcl their join (the grid's rounding is idempotent)."""
    smoke = ["--preset", "smoke-aggregation", "--generations", "5", "--quiet"]
    whole = tmp_path / "whole"
    assert swarmtai("evolve", *smoke, "--out", str(whole)).returncode == 0
    assert swarmtai("pack", str(whole)).returncode == 0
    assert read_manifest(whole)["encodings"] == {
        "behaviour_cl": {"table": True},
        "behaviour_cm": {"grid": 2.0**-12},
        "behaviour_cmcl": {"joined": ["behaviour_cm", "behaviour_cl"]},
        "fitness": {"table": True},  # 60 individuals: at most 60 distinct values
        "score": {"table": True},
    }
    stopped = tmp_path / "stopped"
    killed = swarmtai("evolve", *smoke, "--out", str(stopped), env={FAULT_ENV: "2:checkpoint"})
    assert killed.returncode == -9
    assert swarmtai("pack", str(stopped)).returncode == 0
    moved = copy_run(stopped, tmp_path / "elsewhere")
    assert swarmtai("evolve", "--resume", str(moved), "--quiet").returncode == 0
    assert swarmtai("pack", str(moved)).returncode == 0
    assert contents(moved) == contents(whole)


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
