"""A sweep's plan and what its run directories hold: the runs (preset, seed, folder), the seeds
given on the command line, what the sweep does with each run (new, resume, done) and the lines
it prints about them on starting and on stopping (:mod:`swarmtai.sweep` runs them).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from swarmtai.errors import SwarmtaiError
from swarmtai.text import plural


@dataclass(frozen=True)
class RunSpec:
    preset: str
    seed: int
    run_dir: Path


MAX_SEEDS = 10_000
"""The most seeds one sweep takes: every run is planned (its folder checked) before Ray
starts, so a range of billions would fill the memory before the first run."""


def parse_seeds(text: str) -> list[int]:
    """``0-29``, ``3``, ``0,2,5-7`` -> sorted unique seeds."""
    seeds: set[int] = set()
    try:
        for part in text.split(","):
            part = part.strip()
            if "-" in part:
                lo, hi = (int(x) for x in part.split("-", 1))
                if lo > hi or lo < 0:
                    raise ValueError
                if hi - lo + 1 + len(seeds) > MAX_SEEDS:
                    raise SwarmtaiError(
                        f"--seeds {text} asks for {hi - lo + 1 + len(seeds)} seeds; a sweep "
                        f"takes at most {MAX_SEEDS} (the paper ran 30 per configuration)"
                    )
                seeds.update(range(lo, hi + 1))
            else:
                value = int(part)
                if value < 0:
                    raise ValueError
                seeds.add(value)
    except ValueError:
        raise SwarmtaiError(f"--seeds must look like 0-29 or 0,3,5-7, got '{text}'") from None
    return sorted(seeds)


def status(run_dir: Path, generations: int) -> str:
    """``done`` (complete), ``resume`` (has a checkpoint) or ``new``. A directory that exists,
    is not empty and is not a swarmtai run is an error: the sweep never touches it."""
    from swarmtai.fileio import check_out_path
    from swarmtai.runs.checkpoint import read_checkpoint
    from swarmtai.runs.layout import LOCK
    from swarmtai.runs.safety import is_run_dir

    check_out_path(run_dir)
    if not run_dir.exists() or not [p for p in run_dir.iterdir() if p.name != LOCK]:
        return "new"
    if not is_run_dir(run_dir):
        raise SwarmtaiError(
            f"{run_dir} exists and is not a swarmtai run directory; the sweep touches nothing "
            "(move it away or use another --out)"
        )
    checkpoint = read_checkpoint(run_dir)
    if checkpoint is None:
        return "new"
    return "done" if checkpoint.next_generation >= generations else "resume"


def plan(spec: RunSpec, config: Any) -> str:
    """What the sweep does with one run: ``new``, ``resume`` or ``done``. A run directory that
    holds another configuration (anything but a longer budget, or the preset's one-line
    description, which says nothing about the run) is an error."""
    import dataclasses

    from swarmtai.resources import check_resources
    from swarmtai.runs.lifecycle import validate_resume
    from swarmtai.runs.safety import RunLock

    check_resources(config)
    state = status(spec.run_dir, config.run.generations)
    if spec.run_dir.is_dir():
        with RunLock(spec.run_dir):  # only to learn that no other process holds it
            pass
    if state != "new":
        stored, _ = validate_resume(spec.run_dir)
        budget = dataclasses.replace(stored.run, generations=config.run.generations)
        same = dataclasses.replace(stored, run=budget, description=config.description)
        if same != config:
            raise SwarmtaiError(
                f"{spec.run_dir} holds a run with another configuration; "
                "move it away or use another --out"
            )
    return state


def stored_generations(spec: RunSpec) -> int:
    """How many generations the run directory holds (its checkpoint's), 0 for none."""
    from swarmtai.runs.checkpoint import read_checkpoint

    checkpoint = read_checkpoint(spec.run_dir) if spec.run_dir.is_dir() else None
    return 0 if checkpoint is None else int(checkpoint.next_generation)


def listing(values: Sequence[int], most: int = 6) -> str:
    """``149``, ``149 and 139``, ``149, 139 and 12``, or the first ``most`` and a count."""
    text = [str(v) for v in values]
    if len(text) > most:
        return ", ".join(text[:most]) + f" and {len(text) - most} more"
    return text[0] if len(text) == 1 else ", ".join(text[:-1]) + " and " + text[-1]


def counts(specs: Sequence[RunSpec], budgets: Sequence[int]) -> tuple[int, list[int], int]:
    """Finished runs, the last finished generation of each partial run, runs not started."""
    stored = [stored_generations(x) for x in specs]
    done = sum(g >= b for g, b in zip(stored, budgets, strict=True))
    partial = [g - 1 for g, b in zip(stored, budgets, strict=True) if 0 < g < b]
    return done, partial, sum(g == 0 for g in stored)


def resuming_line(specs: Sequence[RunSpec], budgets: Sequence[int]) -> str:
    """``resuming: 2 done, 2 partial (stopped after generations 149 and 139), 36 not
    started``."""
    done, partial, new = counts(specs, budgets)
    plural = "s" if len(partial) > 1 else ""
    at = f" (stopped after generation{plural} {listing(partial)})" if partial else ""
    return f"resuming: {done} done, {len(partial)} partial{at}, {new} not started"


def kept_summary(specs: Sequence[RunSpec], budgets: Sequence[int]) -> str:
    """What a stopped sweep kept: ``2 runs finished, 2 stopped after generations 149 and 139
    (kept), 36 not started``; every stored generation is kept and a restart continues it."""
    done, partial, new = counts(specs, budgets)
    parts = [f"{plural(done, 'run')} finished"]
    if partial:
        parts.append(
            f"{len(partial)} stopped after generation{'s' if len(partial) > 1 else ''} "
            f"{listing(partial)} (kept)"
        )
    parts.append(f"{new} not started")
    return ", ".join(parts)


def prior_seconds_per_generation(
    specs: Sequence[RunSpec], configs: Sequence[Any], states: Sequence[str]
) -> float | None:
    """What a sweep's ETA starts from: the stored time of a generation, or, with nothing
    stored, the estimate of the runs left (:func:`swarmtai.resources.generation_seconds`,
    averaged over them); None when nothing is left."""
    from swarmtai.resources import generation_seconds

    stored = stored_seconds_per_generation(specs)
    if stored is not None:
        return stored
    left = [generation_seconds(c) for c, state in zip(configs, states, strict=True)]
    left = [e for e, state in zip(left, states, strict=True) if state != "done"]
    return sum(left) / len(left) if left else None


def stored_seconds_per_generation(specs: Sequence[RunSpec]) -> float | None:
    """The mean time of the generations already stored in the runs (generation 0, which holds
    the kernels' compilation, left out): what a restarted sweep's first ETA is computed from."""
    from swarmtai.runs.read import read_records

    seconds = [
        float(r["seconds"]["total"])
        for x in specs
        if stored_generations(x) > 0
        for r in read_records(x.run_dir)
        if int(r["generation"]) > 0
    ]
    return sum(seconds) / len(seconds) if seconds else None
