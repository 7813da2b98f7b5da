"""`swarmtai evolve` end to end: the run directory, load_run, the rerun recording, determinism,
and resuming after SIGKILL at every point of a generation's writes (README, "The run directory")."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from swarmtai.neat.genome import Genome
from swarmtai.runs import FAULT_ENV, load_run

SMOKE = ["--generations", "4", "--quiet"]


def swarmtai(
    *args: str, env: dict[str, str] | None = None, cwd: Path | None = None
) -> subprocess.CompletedProcess:
    full_env = {**os.environ, **(env or {})}
    return subprocess.run(
        [sys.executable, "-m", "swarmtai.cli", *args],
        capture_output=True,
        text=True,
        env=full_env,
        cwd=cwd,
    )


def contents(run_dir: Path, *, skip_recording: bool = True) -> dict[str, bytes]:
    """Every file of a run, generations.jsonl without its timings, run.rrd left out (and the
    lock file, which holds the PID of the last process that ran it)."""
    out = {}
    for path in sorted(run_dir.rglob("*")):
        if not path.is_file() or (skip_recording and path.name in ("run.rrd", ".swarmtai.lock")):
            continue
        data = path.read_bytes()
        if path.name == "generations.jsonl":
            records = [json.loads(line) for line in data.decode().splitlines()]
            for r in records:
                r.pop("seconds")
            data = json.dumps(records).encode()
        out[str(path.relative_to(run_dir))] = data
    return out


@pytest.fixture(scope="module")
def reference_run(tmp_path_factory) -> Path:
    """An uninterrupted 4-generation tiny-sharing run (PMCNS on b_simple)."""
    out = tmp_path_factory.mktemp("ref") / "run"
    done = swarmtai("evolve", "--preset", "tiny-sharing", "--out", str(out), *SMOKE)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith(f"run written to {out}: 4 generations")
    return out


def test_run_directory_is_complete(reference_run: Path) -> None:
    names = set(contents(reference_run, skip_recording=False))
    expected = {"config.toml", "generations.jsonl", "archive.npz", "checkpoint.json", "run.rrd"}
    expected |= {".swarmtai-run", ".swarmtai.lock"}  # the run marker and the lock file
    expected |= {f"population/gen-{g:04d}.npz" for g in range(4)}
    expected |= {f"best/gen-{g:04d}.json" for g in range(4)}
    assert names == expected


def test_load_run_reads_it_back(reference_run: Path) -> None:
    run = load_run(reference_run)
    assert run.config["preset"] == "tiny-sharing"
    assert run.config["search"]["mode"] == "pmcns"
    assert run.generations == 4
    table = run.table()
    assert table["generation"].tolist() == [0, 1, 2, 3]
    assert np.all(np.diff(table["best_so_far"]) >= 0)
    assert np.array_equal(table["best_so_far"], np.maximum.accumulate(table["post_fitness"]))
    assert table["mc"][0] == 0.0
    assert np.all(np.diff(table["mc"]) >= 0)
    assert table["evaluations"].tolist() == [12, 24, 36, 48]
    assert {"seconds_simulation", "seconds_neat", "seconds_novelty", "seconds_total"} <= set(table)
    first = run.population(0)
    assert set(first) == {"fitness", "score", "complexity", "behaviour_simple", "behaviour_extra"}
    assert first["behaviour_extra"].shape == (12, 4)
    assert table["best_fitness"][0] == first["fitness"].max()
    assert run.behaviours("simple").shape == (4, 12, 2)
    assert run.archive["behaviours"].shape == (table["archive_size"][-1], 2)
    assert isinstance(run.best_genome(), Genome)
    assert run.best_genome(0).complexity == table["best_complexity"][0]


def test_recording_holds_the_logged_entities(reference_run: Path) -> None:
    from rerun.chunk import RrdReader

    chunks = RrdReader(str(reference_run / "run.rrd")).stream().to_chunks()
    entities = {str(c.entity_path) for c in chunks}
    assert {
        "/fitness/best",
        "/fitness/mean",
        "/fitness/post",
        "/fitness/best_so_far",
        "/fitness/mc",
        "/search/archive_size",
        "/search/species",
        "/behaviour/population",
        "/trajectories/paths",
        "/trajectories/arena",
        "/trajectories/station",
    } <= entities
    assert logged_generations(reference_run / "run.rrd") == [0, 1, 2, 3]


def logged_generations(path: Path, entity: str = "/fitness/best") -> list[int]:
    """The generations at which ``entity`` was logged in a recording."""
    from rerun.chunk import RrdReader

    out: list[int] = []
    for chunk in RrdReader(str(path)).stream().to_chunks():
        if str(chunk.entity_path) == entity and not chunk.is_static:
            out += chunk.to_record_batch().column("generation").to_pylist()
    return sorted(out)


def test_aggregation_novelty_run_through_the_cli(tmp_path: Path) -> None:
    out = tmp_path / "agg"
    done = swarmtai(
        "evolve", "--preset", "smoke-aggregation", "--out", str(out), "--generations", "2"
    )
    assert done.returncode == 0, done.stderr
    assert "gen 1/1 " in done.stderr  # the progress line counts from 0, as the files do
    assert "gen 2/" not in done.stderr
    run = load_run(out)
    assert run.behaviours("cmcl").shape == (2, 12, 6)  # 150 steps: 3 samples of cm and of cl
    assert run.archive["behaviours"].shape[1] == 6
    assert all(r["mc"] is None for r in run.records)


def test_same_seed_same_run(reference_run: Path, tmp_path: Path) -> None:
    again = tmp_path / "again"
    done = swarmtai("evolve", "--preset", "tiny-sharing", "--out", str(again), *SMOKE)
    assert done.returncode == 0, done.stderr
    assert contents(again) == contents(reference_run)
    other = tmp_path / "other"
    swarmtai("evolve", "--preset", "tiny-sharing", "--out", str(other), "--seed", "1", *SMOKE)
    assert (
        contents(other)["population/gen-0003.npz"]
        != contents(reference_run)["population/gen-0003.npz"]
    )


@pytest.mark.parametrize(
    "fault",
    ["0:population", "1:archive", "1:record", "2:checkpoint", "2:checkpoint-torn", "3:best"],
)
def test_resume_after_sigkill_equals_the_uninterrupted_run(
    reference_run: Path, tmp_path: Path, fault: str
) -> None:
    out = tmp_path / "killed"
    died = swarmtai(
        "evolve", "--preset", "tiny-sharing", "--out", str(out), *SMOKE, env={FAULT_ENV: fault}
    )
    assert died.returncode == -signal.SIGKILL
    resumed = swarmtai("evolve", "--resume", str(out), "--quiet")
    assert resumed.returncode == 0, resumed.stderr
    assert contents(out) == contents(reference_run)
    # the recording is rebuilt with the history, then continued
    assert logged_generations(out / "run.rrd") == [0, 1, 2, 3]


def test_ctrl_c_stops_cleanly_and_resumes(tmp_path: Path) -> None:
    out = tmp_path / "int"
    args = [
        sys.executable,
        "-m",
        "swarmtai.cli",
        "evolve",
        "--preset",
        "tiny-sharing",
        "--out",
        str(out),
    ]
    proc = subprocess.Popen(
        [*args, "--generations", "400", "--quiet"], stderr=subprocess.PIPE, text=True
    )
    deadline = time.time() + 120
    while not (out / "checkpoint.json").exists() and time.time() < deadline:
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130
    assert "continue with: swarmtai evolve --resume" in err
    assert "Traceback" not in err
    done = json.loads((out / "checkpoint.json").read_text())["generation"]
    assert len(load_run(out).records) == done + 1


def _digest(folder: Path) -> dict[str, str]:
    return {
        str(p): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--preset", "nope"], "unknown preset 'nope'"),
        (
            ["--preset", "tiny-sharing", "--set", "neat.add_nod_rate=1"],
            "unknown key neat.add_nod_rate",
        ),
        (["--preset", "tiny-sharing", "--set", "rho=1"], "section.key=value"),
        (["--preset", "tiny-sharing", "--set", "search.rho=7"], "search.rho must lie in"),
        (["--preset", "tiny-sharing", "--generations", "0"], "--generations"),
        ([], "give either --preset NAME or --resume RUN_DIR"),
    ],
)
def test_bad_input_writes_nothing(tmp_path: Path, args: list[str], message: str) -> None:
    out = tmp_path / "never"
    done = swarmtai("evolve", *args, "--out", str(out), cwd=tmp_path)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1
    assert done.stderr.startswith("error: ")
    assert message in done.stderr
    assert not out.exists()
    assert not (tmp_path / "runs").exists()


def test_existing_run_is_never_overwritten(reference_run: Path) -> None:
    before = _digest(reference_run)
    done = swarmtai("evolve", "--preset", "tiny-sharing", "--out", str(reference_run), *SMOKE)
    assert done.returncode == 2
    assert "--resume" in done.stderr
    assert _digest(reference_run) == before


@pytest.mark.parametrize("damage", ["truncate", "garbage", "wrong-format", "missing-key"])
def test_corrupt_checkpoint_is_an_error_and_destroys_nothing(
    reference_run: Path, tmp_path: Path, damage: str
) -> None:
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(reference_run, copy)
    ckpt = copy / "checkpoint.json"
    text = ckpt.read_text()
    broken = {
        "truncate": text[: len(text) // 2],
        "garbage": "\x00\x01 not json",
        "wrong-format": json.dumps({"format": "other/1"}),
        "missing-key": json.dumps({k: v for k, v in json.loads(text).items() if k != "population"}),
    }[damage]
    ckpt.write_text(broken)
    # resuming needs a run that is not complete yet
    # (as a sweep extends a budget: config and marker together)
    from swarmtai.runs import write_run_config

    write_run_config(
        copy, (copy / "config.toml").read_text().replace("generations = 4", "generations = 6")
    )
    before = _digest(copy)
    done = swarmtai("evolve", "--resume", str(copy), "--quiet")
    assert done.returncode == 2
    assert done.stderr.startswith("error: corrupt checkpoint")
    assert done.stderr.count("\n") == 1
    assert _digest(copy) == before


def test_resuming_a_complete_run_says_so(reference_run: Path) -> None:
    done = swarmtai("evolve", "--resume", str(reference_run))
    assert done.returncode == 0
    assert "is complete" in done.stdout
