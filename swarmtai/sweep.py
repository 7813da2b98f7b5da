"""``swarmtai sweep``: many runs (presets x seeds) as Ray tasks.

Every run is an ordinary run directory, ``OUT/PRESET-sSEED``. A sweep that is started again
skips the runs that are complete, resumes those that were interrupted and starts the rest, so
restarting a sweep after a crash, a Ctrl-C or a lost node repeats no finished generation. Ray
runs locally by default, or on a cluster when an address is given. Ray is an optional extra:
``pip install 'swarmtai[cluster]'``.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from swarmtai.errors import StoppedError, SwarmtaiError
from swarmtai.progress import SweepProgress, duration
from swarmtai.resources import STARTUP_SECONDS
from swarmtai.sweep_plan import (
    RunSpec,
    kept_summary,
    plan,
    prior_seconds_per_generation,
    resuming_line,
    status,
)
from swarmtai.text import plural


@dataclass(frozen=True)
class Resources:
    """Where and on what a sweep's runs run: a Ray cluster (None: a local Ray instance), the
    CPUs (also Taichi's threads) and GPUs each run asks for, and the Taichi backend."""

    address: str | None = None
    cpus_per_run: float = 1.0
    gpus_per_run: float = 0.0
    arch: str = "cpu"


Board = dict[str, tuple[int, int, float | None, tuple[float, int]]]


class ProgressBoard:
    """Collects the runs' generations while a sweep runs (a Ray actor in the sweep; a plain
    object in tests): run name -> (first generation computed here, latest, best so far, and
    the (seconds, count) of the generations after the first, as the run timed them)."""

    def __init__(self) -> None:
        self.runs: Board = {}

    def report(
        self, name: str, generation: int, best_so_far: float | None, seconds: float = 0.0
    ) -> None:
        if name not in self.runs:
            self.runs[name] = (generation, generation, best_so_far, (0.0, 0))
            return
        first, _, _, (total, count) = self.runs[name]
        self.runs[name] = (first, generation, best_so_far, (total + seconds, count + 1))

    def snapshot(self) -> Board:
        return dict(self.runs)


class BoardObserver:
    """An evolution observer that reports each finished generation to the sweep's board."""

    wants_trajectories = False

    def __init__(self, board: Any, name: str) -> None:
        self.board, self.name = board, name

    def start(self, info: Any) -> None:
        pass

    def generation(self, data: Any) -> None:
        r = data.record
        report = getattr(self.board.report, "remote", self.board.report)
        # the generation's phases so far: its files, written after the observers, are left out
        seconds = sum(float(v) for k, v in r["seconds"].items() if k != "total")
        report(self.name, int(r["generation"]), r["best_so_far"], seconds)

    def finish(self, summary: Any) -> None:
        pass

    def close(self) -> None:
        pass


def run_one(
    config_data: dict[str, Any], run_dir: str, state: str, arch: str, board: Any = None
) -> dict[str, Any]:
    """Run, resume or skip one run (inside a Ray worker); return its summary row. Each finished
    generation is reported to ``board`` (the sweep's progress), when given. ``state`` is the
    sweep's plan; the run's folder is read again first, so that when Ray retries the task (its
    worker or node was lost) the run resumes from the last checkpoint its first attempt wrote
    instead of starting again."""
    from swarmtai.config import Config
    from swarmtai.evolve import evolve_run, write_config
    from swarmtai.observers import make_observers
    from swarmtai.runs.lifecycle import OpenRun, new_run, resumed_run
    from swarmtai.runs.read import read_records

    config = Config.from_dict(config_data)
    path = Path(run_dir)
    started = time.perf_counter()
    planned = state
    if state != "done":  # Ray retries a run whose node was lost: it goes on from the disk
        state = status(path, config.run.generations)

    def go(run: OpenRun) -> None:
        observers = make_observers(config, path, progress=False)
        if board is not None:
            observers.append(BoardObserver(board, path.name))
        evolve_run(run, arch=arch, observers=observers)

    if state == "new":  # overwrite: a run that never finished a generation, only its files
        with new_run(path, config, overwrite=True) as run:
            go(run)
    elif state == "resume":
        with resumed_run(path) as run:
            write_config(path, config)  # the same configuration, possibly a longer budget
            go(OpenRun(path, config, run.checkpoint))
    records = read_records(path)
    return {
        "preset": config.preset,
        "seed": config.run.seed,
        "run_dir": str(path),
        "status": (
            {"done": "skipped (complete)", "resume": "resumed", "new": "ran"}[state]
            if state == planned or planned == "done"
            else "resumed (retried after a lost worker)"
        ),
        "generations": len(records),
        "best_so_far": records[-1]["best_so_far"] if records else None,
        "seconds": time.perf_counter() - started,
    }


def sweep(
    presets: Sequence[str],
    seeds: Sequence[int],
    out: Path,
    *,
    order: Sequence[tuple[str, int]] | None = None,
    overrides: Sequence[str] = (),
    shortcuts: dict[str, Any] | None = None,
    resources: Resources = Resources(),
    progress_stream: TextIO | None = None,
    progress_every: float = 30.0,
    on_ended: Callable[[Path], None] | None = None,
) -> list[dict[str, Any]]:
    """Fan the runs out as Ray tasks and wait for all of them; return one row per run: every
    preset with every seed, seed-major, or the (preset, seed) runs of ``order`` in its order
    (``presets`` and ``seeds`` are then ignored). While they run, a progress line
    (:mod:`swarmtai.progress`) goes to ``progress_stream`` every ``progress_every`` seconds and
    whenever a run ends. ``on_ended`` is called on the driver with each run's folder as soon as
    its worker returns (its lock released), before the sweep waits for the next one."""
    from swarmtai.config import build_config

    try:
        import ray
    except ImportError:
        raise SwarmtaiError(
            "sweeps need Ray: pip install 'swarmtai[cluster]' (or pip install ray)"
        ) from None
    shortcuts = {k: v for k, v in (shortcuts or {}).items() if v is not None}
    # everything that can be wrong is found here, before Ray starts; seed-major order, so an
    # interrupted sweep has about as many runs of every preset
    from swarmtai.runs.layout import run_dir_name

    pairs = [(p, s) for s in seeds for p in presets] if order is None else list(order)
    twice = sorted({f"{p} seed {s}" for p, s in pairs if pairs.count((p, s)) > 1})
    if twice:
        raise SwarmtaiError(
            f"{twice[0]} is asked for twice (a preset given twice?); give each preset once"
        )
    if resources.address is not None:
        check_address(resources.address)
    specs = [RunSpec(p, s, out / run_dir_name(p, s)) for p, s in pairs]
    configs = [build_config(x.preset, overrides, {**shortcuts, "run.seed": x.seed}) for x in specs]
    states = [plan(x, c) for x, c in zip(specs, configs, strict=True)]
    threads = max(1, int(resources.cpus_per_run))
    env = {"TI_CPU_MAX_NUM_THREADS": str(threads), "ENABLE_TAICHI_HEADER_PRINT": "0"}
    budgets = [c.run.generations for c in configs]
    if progress_stream is not None and any(state != "new" for state in states):
        progress_stream.write(resuming_line(specs, budgets) + "\n")
        progress_stream.flush()
    if all(state == "done" for state in states):  # nothing to compute: no Ray to start
        rows = [
            run_one(c.to_dict(), str(x.run_dir.resolve()), "done", resources.arch)
            for x, c in zip(specs, configs, strict=True)
        ]
        if progress_stream is not None:
            names = [(x.run_dir.name, g) for x, g in zip(specs, budgets, strict=True)]
            complete = SweepProgress.start(names, 0.0)
            for row in rows:
                name = Path(row["run_dir"]).name
                complete.finish(name, row["generations"] - 1, row["best_so_far"])
            progress_stream.write(complete.line(0.0) + "\n")
            progress_stream.flush()
        return sorted(rows, key=lambda r: (r["preset"], r["seed"]))
    neutral = tempfile.mkdtemp(prefix="swarmtai-ray-")
    # Ray's driver prints its notes (a task retried after a lost node, ...) on sys.stdout: they
    # go to stderr with the progress, so that stdout holds only the sweep's table or JSON
    with StopSignals() as signals, contextlib.redirect_stdout(sys.stderr):
        try:
            _start_ray(ray, resources, env, neutral)
            signals.install()  # again: ray.init puts its own crash handler on SIGTERM
            check_grantable(ray.cluster_resources(), resources)
            task = ray.remote(
                num_cpus=resources.cpus_per_run, num_gpus=resources.gpus_per_run, max_retries=2
            )(run_one)
            board = _board(ray)
            futures = {
                task.remote(c.to_dict(), str(x.run_dir.resolve()), state, resources.arch, board): x
                for x, c, state in zip(specs, configs, states, strict=True)
            }
            slots = int(ray.cluster_resources().get("CPU", 1.0) // resources.cpus_per_run)
            progress = SweepProgress.start(
                [(x.run_dir.name, g) for x, g in zip(specs, budgets, strict=True)],
                time.monotonic(),
                seconds_per_generation=prior_seconds_per_generation(specs, configs, states),
                startup=STARTUP_SECONDS,  # each run's imports and compiling, for the ETA
                slots=max(1, min(slots, sum(state != "done" for state in states))),
            )
            rows = _wait(ray, futures, board, progress, progress_stream, progress_every, on_ended)
        except KeyboardInterrupt:
            signals.caught = signals.caught or signal.SIGINT
        except ray.exceptions.RayError as exc:
            if not signals.caught:  # a worker killed by the same Ctrl-C is not a failure
                last = str(exc).strip().splitlines()[-1]
                raise SwarmtaiError(f"a run of the sweep failed: {last}") from exc
        finally:
            ray.shutdown()
            shutil.rmtree(neutral, ignore_errors=True)
    if signals.caught:
        raise StoppedError(kept_summary(specs, budgets), signals.caught)
    return sorted(rows, key=lambda r: (r["preset"], r["seed"]))


def check_address(address: str) -> None:
    """A Ray address a sweep can use: ``auto``, ``local``, ``ray://HOST:PORT`` (Ray Client), or
    ``HOST:PORT`` of a head node that answers (tried for 5 s, so a wrong address is an error
    at once rather than Ray's warnings and a wait)."""
    import socket

    if address in ("auto", "local"):
        return
    target = address.removeprefix("ray://")
    host, _, port = target.rpartition(":")
    if not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise SwarmtaiError(
            f"--address must be auto, HOST:PORT or ray://HOST:PORT with a port number, "
            f"got {address!r}"
        )
    if address.startswith("ray://"):
        return
    try:
        with socket.create_connection((host, int(port)), timeout=5):
            pass
    except OSError as exc:
        raise SwarmtaiError(
            f"no Ray head node answers at {address} ({exc.strerror or exc}); start one there "
            "with `ray start --head`, or leave --address out for a local Ray instance"
        ) from None


def check_grantable(available: dict[str, float], resources: Resources) -> None:
    """A run's request must fit the cluster, or Ray would wait for it forever."""
    for name, asked, flag in (
        ("CPU", resources.cpus_per_run, "--cpus-per-run"),
        ("GPU", resources.gpus_per_run, "--gpus-per-run"),
    ):
        have = float(available.get(name, 0.0))
        if asked > have:
            raise SwarmtaiError(
                f"{flag} {asked:g} cannot be granted: the Ray cluster has {have:g} {name}s "
                f"in all, so no run would ever start"
            )


def _start_ray(ray: Any, resources: Resources, env: dict[str, str], neutral: str) -> None:
    """``ray.init``, locally or on the cluster at ``resources.address``, from an empty folder.

    Ray's local workers start in the folder current at ray.init and put it first on sys.path:
    started from a clone of the repository, its ./swarmtai would shadow the installed package.
    An empty folder of our own keeps them on the installed one."""
    here = os.getcwd()
    os.chdir(neutral)
    try:
        if resources.address is None:
            ray.init(include_dashboard=False, log_to_driver=False, runtime_env={"env_vars": env})
        else:
            ray.init(address=resources.address, log_to_driver=False, runtime_env={"env_vars": env})
    finally:
        os.chdir(here)


class StopSignals:
    """While a sweep runs, SIGINT (Ctrl-C) and SIGTERM both stop it the same way: the handler
    records the signal and raises KeyboardInterrupt in the driver, which shuts Ray down and
    says what was kept (:class:`~swarmtai.errors.StoppedError`). Ray's own SIGTERM handler, which
    prints a crash report, is replaced; the previous handlers come back on exit."""

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self) -> None:
        self.caught = 0
        self.previous: dict[int, Any] = {}

    def _handle(self, signum: int, frame: Any) -> None:
        if not self.caught:
            self.caught = signum
            raise KeyboardInterrupt

    def install(self) -> None:
        for signum in self.SIGNALS:
            previous = signal.signal(signum, self._handle)
            self.previous.setdefault(signum, previous)

    def __enter__(self) -> StopSignals:
        self.install()
        return self

    def __exit__(self, *exc: object) -> None:
        for signum, previous in self.previous.items():
            signal.signal(signum, previous)


def _board(ray: Any) -> Any:
    """The progress board, an actor on the driver's own node (a node the sweep can lose must not
    hold it: the runs of a lost node are retried elsewhere, and the board must outlive them),
    restarted empty should it fail anyway."""
    from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

    here = NodeAffinitySchedulingStrategy(ray.get_runtime_context().get_node_id(), soft=True)
    actor = ray.remote(num_cpus=0, max_restarts=-1, scheduling_strategy=here)(ProgressBoard)
    return actor.remote()


def _wait(
    ray: Any,
    futures: dict[Any, RunSpec],
    board: Any,
    progress: SweepProgress,
    stream: TextIO | None,
    every: float,
    on_ended: Callable[[Path], None] | None = None,
) -> list[dict[str, Any]]:
    """Collect the runs' rows as they end, printing the progress line on the way and handing
    each ended run's folder to ``on_ended``."""
    rows: list[dict[str, Any]] = []
    pending = list(futures)
    last = time.monotonic()
    while pending:
        ready, pending = ray.wait(pending, num_returns=1, timeout=min(every, 5.0))
        try:
            snapshot = ray.get(board.snapshot.remote(), timeout=30)
        except (ray.exceptions.RayActorError, ray.exceptions.GetTimeoutError):
            snapshot = {}  # the board is restarting: the runs' rows still come; progress waits
        for name, (first, generation, best, timed) in snapshot.items():
            progress.report(name, generation, best, first, timed)
        ended = False  # a run that computed something ended: worth a line
        for future in ready:
            row = ray.get(future)
            rows.append(row)
            if on_ended is not None:
                on_ended(Path(row["run_dir"]))
            progress.finish(Path(row["run_dir"]).name, row["generations"] - 1, row["best_so_far"])
            if stream is not None and row["status"] != "skipped (complete)":
                ended = True
                best = row["best_so_far"]
                stream.write(
                    f"{row['status']} {Path(row['run_dir']).name}: "
                    f"{plural(row['generations'], 'generation')}, best so far "
                    f"{'-' if best is None else f'{best:.4f}'} "
                    f"({duration(row['seconds'])})\n"
                )
        now = time.monotonic()
        if stream is not None and pending and (ended or now - last >= every):
            stream.write(progress.line(now) + "\n")
            stream.flush()
            last = now
    if stream is not None:
        stream.write(progress.line(time.monotonic()) + "\n")
        stream.flush()
    return rows


def format_rows(rows: Sequence[dict[str, Any]]) -> str:
    """The summary table printed at the end of a sweep."""
    width = max([len(r["preset"]) for r in rows] + [6])
    head = f"{'status':<18}  {'gens':>4}  {'best so far':>11}  {'time':>7}"
    lines = [f"{'preset':<{width}}  {'seed':>4}  {head}"]
    for r in rows:
        best = "-" if r["best_so_far"] is None else f"{r['best_so_far']:.4f}"
        lines.append(
            f"{r['preset']:<{width}}  {r['seed']:>4}  {r['status']:<18}  {r['generations']:>4}  "
            f"{best:>11}  {r['seconds']:>6.1f}s"
        )
    return "\n".join(lines)
