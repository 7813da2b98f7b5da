"""A real Ray cluster losing a node (issue 33): a head and a second node started with
``ray start`` on 127.0.0.1 (one CPU each), a sweep across both, and the second node's processes
killed while one of its runs is half-way. The sweep finishes every run; the lost run goes on
from its last checkpoint on the head (its first generations are not computed again: their
records keep their timings); and its files are those of an uninterrupted run."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import psutil
import pytest

from tests.test_evolve import contents

pytest.importorskip("ray")

GENERATIONS = 30
SWEEP = ["--preset", "tiny-sharing", "--seeds", "0-2", "--generations", str(GENERATIONS),
         "--population", "48"]  # fmt: skip
ENV = {**os.environ, "RAY_USAGE_STATS_ENABLED": "0", "TI_CPU_MAX_NUM_THREADS": "1"}


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _ray(*args: str, log: Path) -> subprocess.Popen:
    """``ray start ... --block`` in a session of its own, so that the node's raylet and every
    worker it starts can be killed together."""
    ray = Path(sys.executable).with_name("ray")
    return subprocess.Popen(
        [str(ray), "start", "--block", "--node-ip-address=127.0.0.1", "--num-cpus=1", *args],
        stdout=log.open("w"),
        stderr=subprocess.STDOUT,
        env=ENV,
        start_new_session=True,
    )


def _kill_tree(proc: subprocess.Popen) -> None:
    """SIGKILL a node: its process and every descendant (raylet, workers, stores)."""
    try:
        family = [proc.pid, *(c.pid for c in psutil.Process(proc.pid).children(recursive=True))]
    except psutil.NoSuchProcess:
        family = [proc.pid]
    for pid in family:
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGKILL)
    proc.wait(timeout=30)


def _cpus(address: str) -> float:
    probe = (
        f"import ray; ray.init(address='{address}'); print(ray.cluster_resources().get('CPU', 0))"
    )
    done = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, env=ENV, timeout=60
    )
    return float(done.stdout.strip().splitlines()[-1]) if done.returncode == 0 else 0.0


def _records(run_dir: Path) -> list[str]:
    path = run_dir / "generations.jsonl"
    return path.read_text().splitlines() if path.is_file() else []


def _durable(run_dir: Path) -> list[str]:
    """The records a kill cannot take back: those up to the checkpoint's generation, read
    first (a generation's record is written before its checkpoint, so one written but not yet
    checkpointed is rightly computed again after a kill; under load that window is wide)."""
    try:
        last = json.loads((run_dir / "checkpoint.json").read_text())["generation"]
    except (OSError, ValueError, KeyError):
        return []
    return _records(run_dir)[: last + 1]


def _holder(run_dir: Path) -> int | None:
    """The PID in the run's lock file (the process that runs it), if any."""
    try:
        return int((run_dir / ".swarmtai.lock").read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return None


@pytest.fixture
def cluster(tmp_path: Path):
    temp = tempfile.mkdtemp(prefix="rt-", dir="/tmp")  # short: Ray's socket paths must fit
    port = _free_port()
    address = f"127.0.0.1:{port}"
    head = _ray("--head", f"--port={port}", "--include-dashboard=false", f"--temp-dir={temp}",
                log=tmp_path / "head.log")  # fmt: skip
    node = None
    try:
        deadline = time.monotonic() + 90
        while _cpus(address) < 1 and time.monotonic() < deadline:
            time.sleep(1)
        node = _ray(f"--address={address}", log=tmp_path / "node.log")
        while _cpus(address) < 2 and time.monotonic() < deadline:
            time.sleep(1)
        assert _cpus(address) == 2, (tmp_path / "head.log").read_text()[-2000:]
        yield address, node
    finally:
        if node is not None:
            _kill_tree(node)
        _kill_tree(head)


def test_a_sweep_survives_losing_a_node(cluster, tmp_path: Path) -> None:
    address, node = cluster
    out = tmp_path / "sweep"
    sweep = subprocess.Popen(
        [sys.executable, "-m", "swarmtai.cli", "sweep", *SWEEP, "--out", str(out), "--address",
         address, "--cpus-per-run", "1", "--progress-every", "2", "--json"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV,
    )  # fmt: skip
    node_pids = lambda: {  # noqa: E731
        p.pid for p in psutil.Process(node.pid).children(recursive=True)
    }
    victim, before = None, []
    deadline = time.monotonic() + 240
    while victim is None and time.monotonic() < deadline and sweep.poll() is None:
        for run_dir in sorted(out.glob("tiny-sharing-s*")):
            records = _durable(run_dir)
            if _holder(run_dir) in node_pids() and 3 <= len(records) < GENERATIONS - 5:
                victim, before = run_dir, records
                _kill_tree(node)  # the second node dies, half-way through this run
                break
        time.sleep(0.1)
    assert victim is not None, "no run was seen half-way on the second node"
    stdout, stderr = sweep.communicate(timeout=300)
    assert sweep.returncode == 0, stderr[-3000:]
    rows = {Path(r["run_dir"]).name: r for r in json.loads(stdout)}
    for run_dir in sorted(out.glob("tiny-sharing-s*")):
        assert len(_records(run_dir)) == GENERATIONS, run_dir
    # the lost run went on from its checkpoint: the generations it had finished were kept as
    # they were written (their timings too), not computed again
    after = _records(victim)
    assert after[: len(before)] == before
    assert rows[victim.name]["status"] == "resumed (retried after a lost worker)"
    assert "Task run_one failed. There are 2 retries remaining" in stderr  # Ray says so
    assert f"resumed (retried after a lost worker) {victim.name}: {GENERATIONS} gen" in stderr
    assert rows[victim.name]["generations"] == GENERATIONS
    # and the lost run equals an uninterrupted one, file for file (timings aside)
    reference = tmp_path / "reference"
    seed = victim.name.rsplit("-s", 1)[1]
    done = subprocess.run(
        [sys.executable, "-m", "swarmtai.cli", "evolve", "--preset", "tiny-sharing", "--seed",
         seed, "--generations", str(GENERATIONS), "--population", "48", "--out", str(reference),
         "--quiet"],
        capture_output=True, text=True, env=ENV, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    assert contents(victim) == contents(reference)
