"""`swarmtai sweep` on a local Ray instance (issue 6): runs complete, a restart repeats no
finished work, a longer budget extends the runs, a different configuration is refused."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from swarmtai.errors import SwarmtaiError
from swarmtai.sweep_plan import parse_seeds


def sweep(out: Path, *extra: str) -> subprocess.CompletedProcess:
    args = [sys.executable, "-m", "swarmtai.cli", "sweep", "--preset", "tiny-sharing"]
    args += ["--preset", "smoke-aggregation", "--seeds", "0-1", "--out", str(out), "--json", *extra]
    return subprocess.run(args, capture_output=True, text=True, env={**os.environ}, timeout=600)


def digests(folder: Path) -> dict[str, str]:
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file() and p.name not in ("run.rrd", ".swarmtai.lock")  # the lock holds a PID
    }


def test_parse_seeds() -> None:
    assert parse_seeds("0-3") == [0, 1, 2, 3]
    assert parse_seeds("5,1,2-3") == [1, 2, 3, 5]
    with pytest.raises(SwarmtaiError, match="--seeds"):
        parse_seeds("3-1")
    with pytest.raises(SwarmtaiError, match="--seeds"):
        parse_seeds("a")


def test_sweep_restart_and_extension(tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    first = sweep(out, "--generations", "2", "--progress-every", "1")
    assert first.returncode == 0, first.stderr
    # live progress on stderr: a line as each run ends, the counts, generations from 0
    progress = [line for line in first.stderr.splitlines() if line.startswith(("sweep ", "ran "))]
    assert sum(line.startswith("ran ") for line in progress) == 4
    assert "ran tiny-sharing-s1: 2 generations, best so far " in first.stderr
    assert progress[-1].startswith("sweep ")
    assert ": 4 done, 0 running, 0 left | ETA 0m00s" in progress[-1]
    assert all(" gen 2/" not in line for line in progress)  # the last generation is 1/1
    rows = json.loads(first.stdout)
    assert [(r["preset"], r["seed"], r["status"], r["generations"]) for r in rows] == [
        ("smoke-aggregation", 0, "ran", 2),
        ("smoke-aggregation", 1, "ran", 2),
        ("tiny-sharing", 0, "ran", 2),
        ("tiny-sharing", 1, "ran", 2),
    ]
    before = digests(out)
    assert {
        "tiny-sharing-s1/checkpoint.json",
        "smoke-aggregation-s0/population/gen-0001.npz",
    } <= set(before)
    again = sweep(out, "--generations", "2")
    assert again.returncode == 0, again.stderr
    assert {r["status"] for r in json.loads(again.stdout)} == {"skipped (complete)"}
    assert "ran " not in again.stderr
    assert ": 4 done, 0 running, 0 left" in again.stderr
    assert digests(out) == before  # no finished work was done again
    longer = sweep(out, "--generations", "3")
    assert longer.returncode == 0, longer.stderr
    rows = json.loads(longer.stdout)
    assert {(r["status"], r["generations"]) for r in rows} == {("resumed", 3)}
    after = digests(out)
    assert all(
        after[k] == v
        for k, v in before.items()
        if "generations.jsonl" not in k
        and "checkpoint" not in k
        and "config" not in k
        and ".swarmtai-run" not in k  # the marker holds the config's hash
        and "archive" not in k
    )
    different = sweep(out, "--generations", "3", "--set", "neat.add_node_rate=0.5")
    assert different.returncode == 2
    assert different.stderr.startswith("error: ")
    assert different.stderr.count("\n") == 1
    assert "holds a run with another configuration" in different.stderr


def test_sweep_with_a_bad_preset_fails_before_ray_starts(tmp_path: Path) -> None:
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "swarmtai.cli",
            "sweep",
            "--preset",
            "nope",
            "--seeds",
            "0",
            "--out",
            str(tmp_path / "x"),
        ],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2
    assert done.stderr.startswith("error: unknown preset 'nope'")
    assert not (tmp_path / "x").exists()


def test_stopped_sweeps_say_what_they_kept_and_restarts_say_resuming(tmp_path: Path) -> None:
    """Ctrl-C (SIGINT) and SIGTERM stop reproduce the same way: exit 128 + signal, one line
    with the finished and stopped runs and the command that continues; the restart says
    'resuming' and stops again on SIGTERM, with no crash report."""
    out = tmp_path / "rq"
    args = [sys.executable, "-m", "swarmtai.cli", "reproduce", "--study", "quick"]
    args += ["--presets", "tiny-sharing", "--seeds", "2", "--out", str(out)]
    checkpoints = [out / "runs" / f"tiny-sharing-s{s}" / "checkpoint.json" for s in (0, 1)]

    def stored() -> list[int]:
        return [json.loads(p.read_text())["generation"] if p.exists() else -1 for p in checkpoints]

    def stop(signum: int, beyond: list[int]) -> tuple[int, str]:
        """Start reproduce, wait until both runs have stored a generation past ``beyond``,
        send ``signum``; the exit code and stderr."""
        err_path = tmp_path / f"err-{signum}"
        with err_path.open("w") as err:
            process = subprocess.Popen(args, stderr=err, stdout=subprocess.DEVNULL)
            deadline = time.monotonic() + 300
            while time.monotonic() < deadline and not all(
                g > b for g, b in zip(stored(), beyond, strict=True)
            ):
                time.sleep(0.2)
            process.send_signal(signum)
            process.wait(timeout=120)
        return process.returncode, err_path.read_text()

    code, err = stop(signal.SIGINT, [-1, -1])
    assert code == 130, err
    kept = stored()
    assert max(kept) < 99, "the runs finished before they could be stopped"
    line = next(x for x in err.splitlines() if x.startswith("stopped by Ctrl-C: "))
    assert line == (
        f"stopped by Ctrl-C: 0 runs finished, 2 stopped after generations {kept[0]} and "
        f"{kept[1]} (kept), 0 not started; to continue, run the same command: swarmtai "
        f"reproduce --study quick --presets tiny-sharing --seeds 2 --out {out}"
    )
    code, err = stop(signal.SIGTERM, kept)
    assert code == 128 + signal.SIGTERM, err
    assert f"resuming: 0 done, 2 partial (stopped after generations {kept[0]} and {kept[1]})" in err
    assert "stopped by SIGTERM: 0 runs finished, 2 stopped after generations" in err
    assert "*** SIGTERM received" not in err
    assert "Traceback" not in err
    assert not (out / "report").exists()  # nothing is reported from a stopped study


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "swarmtai.cli", *args], capture_output=True, text=True, timeout=300
    )


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (
            ["sweep", "--preset", "tiny-sharing", "--preset", "tiny-sharing", "--seeds", "0"],
            "tiny-sharing seed 0 is asked for twice",
        ),
        (
            ["reproduce", "--presets", "tiny-sharing", "--presets", "tiny-sharing", "--seeds", "1"],
            "tiny-sharing seed 0 is asked for twice",
        ),
        (["reproduce", "--address", "not-a-host:xyz"], "--address must be auto, HOST:PORT"),
        (["sweep", "--preset", "tiny-sharing", "--seeds", "0", "--address", "h:0"], "port number"),
        (["reproduce", "--address", "127.0.0.1:1"], "no Ray head node answers at 127.0.0.1:1"),
    ],
)
def test_a_sweep_that_cannot_start_says_so_and_writes_nothing(
    tmp_path: Path, args: list[str], needle: str
) -> None:
    """A preset given twice (it aborted and left a lock), an address that is no address or where
    nothing answers (a traceback, or Ray's warnings and a wait): one error line, no folder."""
    out = tmp_path / "out"
    done = cli(*args, "--out", str(out))
    assert done.returncode == 2, done.stderr
    assert done.stderr.startswith("error: ")
    assert done.stderr.count("\n") == 1
    assert needle in done.stderr
    assert not out.exists()


def test_a_request_the_cluster_cannot_grant_is_refused(tmp_path: Path) -> None:
    """--cpus-per-run beyond the cluster's CPUs used to wait forever."""
    out = tmp_path / "out"
    done = cli(
        "sweep",
        "--preset",
        "tiny-sharing",
        "--seeds",
        "0",
        "--cpus-per-run",
        "100",
        "--out",
        str(out),
    )
    assert done.returncode == 2, done.stderr
    lines = [line for line in done.stderr.splitlines() if line.startswith("error: ")]
    assert lines == [
        f"error: --cpus-per-run 100 cannot be granted: the Ray cluster has {os.cpu_count()} CPUs "
        "in all, so no run would ever start"
    ]
    assert "Traceback" not in done.stderr
    assert not out.exists()
