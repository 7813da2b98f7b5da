"""One genome evaluated on a task: its fitness, its trials, and its behaviours under the task's
own measures (the paper's, §3.4.1 and §4.2) or under every measure registered for the task (the
generic ones of Gomes & Christensen, GECCO 2013, too).

This is what ``swarmtai evaluate`` prints and :func:`swarmtai.api.evaluate` returns. The trials
start from seeded random placements (the evolution's own placement rule, ``random_poses``) or
from one given start shared by every trial; ``sim`` overrides are checked as ``evolve --set``
checks them, and a batch that cannot fit in memory is refused before it is simulated.

Each generic measure that needs the simulator's state accumulators is computed from its own
simulation of the same trials; the simulation is deterministic, so its trajectories are the
task measures' (a measure of 10 trials costs one more batch of 10 worlds).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from swarmtai.errors import SwarmtaiError
from swarmtai.fileio import write_atomic
from swarmtai.neat.genome import Genome
from swarmtai.world.params import SimParams
from swarmtai.world.result import SimResult, Trace

MEASURES = ("task", "all")
"""Which behaviour measures an evaluation reports: the task's own, or every registered one."""

BehaviourValue = list[float] | dict[int, float]
"""A vector behaviour, or a state count (state key -> count)."""


@dataclass(frozen=True)
class GenomeEvaluation:
    """One genome's evaluation on ``task`` over ``trials`` trials."""

    task: str
    robots: int
    trials: int
    fitness: float
    """The trials combined by the harmonic mean (§3.2)."""
    trial_fitness: list[float]
    behaviours: dict[str, BehaviourValue]
    """Measure name -> its value: a vector, or a state count's ``{key: count}``."""
    complexity: int
    survivors: list[int] | None = None
    """Per trial, the robots alive at the end (tasks with energy only)."""
    result: SimResult | None = field(default=None, repr=False, compare=False)
    """The task measures' simulation (with its trace when one was asked for)."""

    def to_dict(self) -> dict[str, Any]:
        """The JSON-ready form (``evaluate --json``): state keys become strings."""
        out: dict[str, Any] = {
            "task": self.task,
            "robots": self.robots,
            "fitness": self.fitness,
            "trial_fitness": self.trial_fitness,
            "behaviour": {
                name: ({str(k): c for k, c in v.items()} if isinstance(v, dict) else v)
                for name, v in self.behaviours.items()
            },
            "complexity": self.complexity,
        }
        if self.survivors is not None:
            out["survivors"] = self.survivors
        return out

    def lines(self) -> list[str]:
        """The text report ``swarmtai evaluate`` prints."""
        trials = f"{self.trials} trial{'s' if self.trials != 1 else ''}"
        out = [f"{self.task}: fitness {self.fitness:.6f} over {trials}"]
        out.append("trial fitness: " + " ".join(f"{f:.4f}" for f in self.trial_fitness))
        if self.survivors is not None:
            out.append("survivors: " + " ".join(str(s) for s in self.survivors))
        for name, value in self.behaviours.items():
            if isinstance(value, dict):
                top = sorted(value.items(), key=lambda kc: -kc[1])[:3]
                named = [("dead" if k == -1 else str(k), c) for k, c in top]
                shown = " ".join(f"{k}:{c:.3f}" for k, c in named) + (" ..." * (len(value) > 3))
                out.append(f"b_{name} ({len(value)} states): {shown}")
            else:
                more = " ..." if len(value) > 6 else ""
                shown = " ".join(f"{v:.3f}" for v in value[:6]) + more
                out.append(f"b_{name} ({len(value)}): {shown}")
        out.append(f"complexity: {self.complexity}")
        return out

    def _repr_html_(self) -> str:
        """A notebook's table of the report's lines."""
        import html

        rows = "".join(f"<tr><td>{html.escape(line)}</td></tr>" for line in self.lines())
        return f"<table>{rows}</table>"


def sim_params(overrides: Sequence[str] = (), steps: int | None = None) -> SimParams:
    """The model values of an evaluation: the paper's defaults with ``sim.KEY=VALUE``
    overrides and ``steps`` applied, checked as ``evolve --set`` checks them."""
    from swarmtai.config import apply_overrides
    from swarmtai.typed import section_from_dict

    data = apply_overrides({}, overrides, {"sim.steps": steps}, sections=("sim",))
    return section_from_dict(SimParams, data.get("sim", {}), "sim")


def evaluate_genome(
    genome: Genome,
    task_name: str,
    *,
    trials: int = 10,
    seed: int = 0,
    start: npt.NDArray[np.float64] | None = None,
    params: SimParams | None = None,
    robots: int | None = None,
    measures: Literal["task", "all"] = "task",
    trace: bool = False,
    arch: str = "cpu",
    where: object = "genome",
) -> GenomeEvaluation:
    """Simulate ``genome`` on ``task_name`` in ``trials`` trials and report it (module
    docstring). ``start`` (R, 3) fixes every trial's start; ``params`` the model values
    (:func:`sim_params`); ``robots`` the swarm size; ``measures`` ``"task"`` or ``"all"``;
    ``where`` names the genome in errors. Bad input is a :class:`SwarmtaiError`."""
    from swarmtai.errors import SwarmtaiError
    from swarmtai.evaluation import evaluate
    from swarmtai.resources import check_batch
    from swarmtai.sim.taichi_sim import TaichiSimulator
    from swarmtai.tasks import check_genome, get_task
    from swarmtai.tasks.placement import check_poses, random_poses

    if measures not in MEASURES:
        raise SwarmtaiError(f"measures must be one of {', '.join(MEASURES)}, got {measures!r}")
    if not 1 <= trials <= 100_000:
        raise SwarmtaiError(f"trials must be in 1..100000, got {trials}")
    task = get_task(task_name, robots)
    check_genome(task, genome, where)
    params = SimParams() if params is None else params
    check_batch(
        trials, task.n_robots, params.steps, nodes=len(genome.nodes), inputs=task.n_inputs,
        trace=trace,
    )  # fmt: skip
    if start is not None:
        try:
            start = np.asarray(start, np.float64)
        except (TypeError, ValueError):
            raise SwarmtaiError("start: expected (robots, 3) numbers") from None
        check_poses(start, task.n_robots, params)
        poses = np.repeat(start[None], trials, axis=0)
    else:
        rng = np.random.default_rng(seed)
        poses = random_poses(trials, task.n_robots, params, rng, energy=task.energy)
    ev = evaluate(task, TaichiSimulator(task, params, arch=arch), [genome], poses, trace=trace)
    behaviours: dict[str, BehaviourValue] = {
        name: [float(v) for v in b[0]] for name, b in ev.behaviours.items()
    }
    if measures == "all":
        behaviours.update(_generic(task, genome, poses, params, arch, exclude=behaviours))
    return GenomeEvaluation(
        task=task.name,
        robots=task.n_robots,
        trials=trials,
        fitness=float(ev.fitness[0]),
        trial_fitness=[float(f) for f in ev.trial_fitness[0]],
        behaviours=behaviours,
        complexity=genome.complexity,
        survivors=[int(s) for s in ev.result.survivors[0]] if task.energy else None,
        result=ev.result,
    )


def _generic(
    task: Any,
    genome: Genome,
    poses: npt.NDArray[np.float64],
    params: SimParams,
    arch: str,
    exclude: Mapping[str, object],
) -> dict[str, BehaviourValue]:
    """Every registered measure of ``task`` not in ``exclude``, with its default options, each
    from a simulation with the state accumulators it asks for."""
    from swarmtai.behaviours import BEHAVIOURS, behaviours_for
    from swarmtai.behaviours.values import SparseCounts
    from swarmtai.neat.phenotype import compile_genome
    from swarmtai.sim.taichi_sim import TaichiSimulator

    out: dict[str, BehaviourValue] = {}
    batch = [compile_genome(genome)]
    for name in behaviours_for(task.name):
        if name in exclude:
            continue
        measure = BEHAVIOURS[name]
        options = measure.options({})
        measure.check(options, params)
        measure.check_task(options, task)
        simulator = TaichiSimulator(task, params, arch=arch, states=measure.sampling(options))
        values = measure.describe(task, simulator.run(batch, poses), params, options)
        if isinstance(values, SparseCounts):
            out[name] = values.row(0)
        else:
            out[name] = [float(v) for v in np.asarray(values, np.float64)[0]]
    return out


def write_trace(path: Path, trace: Trace) -> None:
    """Write the trace of the first genome's trials atomically, as ``evaluate --trace`` does
    (its arrays and shapes: the README, ``evaluate``)."""
    arrays = {
        "pose": trace.pose[0],
        "energy": trace.energy[0],
        "inputs": trace.inputs[0],
        "outputs": trace.outputs[0],
        "charging": trace.charging[0],
    }
    try:
        write_atomic(path, lambda fh: np.savez_compressed(fh, **arrays))
    except OSError as exc:
        raise SwarmtaiError(f"cannot write trace {path}: {exc.strerror}") from exc
