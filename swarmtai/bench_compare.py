"""``swarmtai bench compare``: the simulator of several checkouts, timed side by side.

Timings on a shared machine drift by tens of percent within minutes, so two ``swarmtai bench
sim`` runs a minute apart cannot tell a 10 % change from noise. This runs each checkout's own
``swarmtai bench sim --json`` -- its public face, whatever its kernels, front end or held steps
-- in turn, round after round, at the same batch size, so that every checkout sees the same
machine, and reports per task and population the median rate of each and the median of the
paired ratios to the first (round by round: ``rate_i / rate_first``). A checkout is a folder
holding a swarmtai source tree (for another commit: ``git worktree add /tmp/before HEAD~1``);
each runs in this interpreter with its own tree first on the path, so it must need nothing this
environment lacks, and its ``bench sim`` must print ``--json``.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from swarmtai.errors import SwarmtaiError

RATE = "taichi_robot_steps_per_s"
"""The key of ``bench sim --json`` compared: a population's Taichi robot-steps per second
(``moving_`` and the like before it name the population)."""


@dataclass(frozen=True)
class BenchSize:
    """The batch each checkout times (``bench sim``'s options of the same names)."""

    genomes: int = 200
    trials: int = 10
    steps: int = 1000
    population: Path | None = None
    arch: str = "cpu"


def bench_args(size: BenchSize, task: str) -> list[str]:
    """The ``swarmtai bench sim`` arguments of one timing: one timed batch, the NumPy reference
    at its smallest (it is not compared)."""
    args = ["bench", "sim", "--json", "--task", task, "--arch", size.arch]
    args += ["--genomes", str(size.genomes), "--trials", str(size.trials)]
    args += ["--steps", str(size.steps), "--repeats", "1"]
    args += ["--reference-worlds", "1", "--reference-steps", "1"]
    if size.population is not None:
        args += ["--population", str(size.population.resolve())]
    return args


def check_checkout(root: Path) -> Path:
    """``root`` resolved, if it holds a swarmtai source tree; a user error otherwise."""
    if not (root / "swarmtai" / "__init__.py").is_file():
        raise SwarmtaiError(f"{root} is not a swarmtai checkout (no swarmtai/__init__.py)")
    return root.resolve()


def run_checkout(root: Path, args: Sequence[str]) -> dict[str, Any]:
    """``swarmtai ARGS`` of the checkout at ``root`` (its tree first on the path, run from it),
    as the JSON it prints."""
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(root), os.environ.get("PYTHONPATH", "")]),
    }
    done = subprocess.run(
        [sys.executable, "-m", "swarmtai", *args],
        cwd=root,
        env=env,
        capture_output=True,
        text=True,
    )
    lines = done.stdout.strip().splitlines()
    if done.returncode != 0 or not lines:
        why = (done.stderr.strip().splitlines() or ["no output"])[-1]
        raise SwarmtaiError(f"{root}: swarmtai {' '.join(args[:2])} failed: {why}")
    try:
        result = json.loads(lines[-1])
    except ValueError as exc:
        raise SwarmtaiError(f"{root}: swarmtai {' '.join(args[:2])} printed no JSON") from exc
    if not isinstance(result, dict):
        raise SwarmtaiError(f"{root}: swarmtai {' '.join(args[:2])} printed no JSON object")
    return result


def rates_of(result: dict[str, Any], task: str) -> dict[str, float]:
    """Population name -> robot-steps per second in one ``bench sim --json`` result
    (``random`` for the unprefixed key)."""
    block = result.get(task)
    if not isinstance(block, dict):
        raise SwarmtaiError(f"bench sim printed no {task} timings")
    return {
        (key[: -len(RATE)].rstrip("_") or "random"): float(value)
        for key, value in block.items()
        if key.endswith(RATE) and isinstance(value, int | float)
    }


@dataclass(frozen=True)
class Comparison:
    """One task and population: each checkout's median rate and, for every checkout after
    the first, the median of its paired ratios to the first."""

    task: str
    population: str
    rates: tuple[float, ...]
    ratios: tuple[float, ...]


def compare(
    roots: Sequence[Path],
    size: BenchSize,
    *,
    tasks: Sequence[str],
    rounds: int,
    run: Callable[[Path, Sequence[str]], dict[str, Any]] = run_checkout,
) -> list[Comparison]:
    """Time every checkout, in turn, ``rounds`` times per task (module docstring)."""
    checkouts = [check_checkout(r) for r in roots]
    out = []
    for task in tasks:
        per_round: list[list[dict[str, float]]] = []
        for _ in range(rounds):
            per_round.append([rates_of(run(c, bench_args(size, task)), task) for c in checkouts])
        populations = sorted(set.intersection(*(set(r) for r in per_round[0])))
        for population in populations:
            series = [[r[i][population] for r in per_round] for i in range(len(checkouts))]
            ratios = tuple(
                statistics.median(b / a for a, b in zip(series[0], s, strict=True))
                for s in series[1:]
            )
            rates = tuple(statistics.median(s) for s in series)
            out.append(Comparison(task, population, rates, ratios))
    return out


def format_comparison(rows: Sequence[Comparison], roots: Sequence[Path]) -> str:
    """One line per task and population: the rates (million robot-steps per second) and the
    ratios to the first checkout."""
    lines = ["checkouts: " + " | ".join(str(r) for r in roots)]
    for row in rows:
        rates = " | ".join(f"{r / 1e6:.2f}" for r in row.rates)
        ratios = " ".join(f"{r:.2f}" for r in row.ratios) or "-"
        lines.append(f"{row.task} {row.population}: M robot-steps/s {rates}; x first: {ratios}")
    return "\n".join(lines)
