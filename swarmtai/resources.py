"""Refuse work that cannot fit, before allocating anything.

A batch's memory is estimated from worlds (genomes x trials) x robots x steps: the per-world
state and, when traced, the full trace. A run's checkpoint holds every genome as JSON, so its
size grows with the population. What does not fit is a one-line error that says how much it
needs, instead of a run that takes the machine's memory or hangs placing millions of trials.
"""

from __future__ import annotations

from typing import Any

from swarmtai.errors import SwarmtaiError

STATE_BYTES_PER_ROBOT = 128
"""Pose, energy, death step, scratch, grid slots and statistics of one robot of one world."""
NODE_BYTES = 8
"""Two float32 slots (this step and the previous one) per network node per robot."""
TRACE_BYTES_PER_INPUT = 8
"""A traced input or output: float32 in the kernel and in the float32 copy returned."""
PLACEMENT_BYTES_PER_ROBOT = 48
"""A start pose in float64 (x, y, theta), plus its float32 copy for the kernel."""
CHECKPOINT_BYTES_PER_GENE = 120
"""About what one connection or node gene takes in the checkpoint's JSON."""
MAX_CHECKPOINT_BYTES = 256 * 2**20


def available_memory() -> int:
    """Bytes of memory available now (MemAvailable of /proc/meminfo), or 8 GiB if unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return 8 * 2**30


def batch_bytes(
    worlds: int,
    robots: int,
    steps: int,
    *,
    nodes: int,
    inputs: int,
    trace: bool = False,
    trace_copies: int = 1,
) -> int:
    """Estimated bytes of simulating ``worlds`` worlds of ``robots`` robots for ``steps``;
    with ``trace``, the trace held ``trace_copies`` times (a replay also builds the
    recording's columns from it)."""
    per_robot = STATE_BYTES_PER_ROBOT + NODE_BYTES * nodes + PLACEMENT_BYTES_PER_ROBOT
    total = worlds * robots * per_robot
    if trace:
        per_step = 3 * 4 + 8 + 1 + TRACE_BYTES_PER_INPUT * (inputs + 3)
        total += worlds * robots * (steps + 1) * per_step * trace_copies
    return total


def _gib(n: float) -> str:
    return f"{n / 2**30:.1f} GiB"


def check_batch(
    worlds: int,
    robots: int,
    steps: int,
    *,
    nodes: int,
    inputs: int,
    trace: bool = False,
    trace_copies: int = 1,
) -> None:
    """Raise a SwarmtaiError when the batch would need more memory than is available."""
    need = batch_bytes(
        worlds, robots, steps, nodes=nodes, inputs=inputs, trace=trace, trace_copies=trace_copies
    )
    have = available_memory()
    if need > have:
        what = f"{worlds} worlds x {robots} robots" + (f" x {steps} traced steps" * trace)
        raise SwarmtaiError(
            f"{what} needs about {_gib(need)} of memory, but {_gib(have)} is available; "
            "use fewer genomes, trials, robots or steps"
        )


def check_resources(config: Any) -> None:
    """Refuse a run whose batches or checkpoint cannot fit (before anything is written)."""
    from swarmtai.tasks import get_task

    task = get_task(config.run.task, config.run.robots)
    nodes = task.n_inputs + task.n_outputs + 64  # networks grow; room for 64 hidden nodes
    genes = task.n_inputs * task.n_outputs + nodes
    worlds = config.neat.population * config.run.trials
    check_batch(worlds, task.n_robots, config.sim.steps, nodes=nodes, inputs=task.n_inputs)
    check_batch(config.run.post_trials, task.n_robots, 1, nodes=nodes, inputs=task.n_inputs)
    checkpoint = config.neat.population * genes * CHECKPOINT_BYTES_PER_GENE
    if checkpoint > MAX_CHECKPOINT_BYTES:
        raise SwarmtaiError(
            f"a population of {config.neat.population} makes checkpoints of about "
            f"{checkpoint / 2**20:.0f} MiB each (at most {MAX_CHECKPOINT_BYTES // 2**20} MiB); "
            "use a smaller neat.population"
        )


def estimate_seconds(config: Any) -> float:
    """A rough time for the whole run on one core: every generation's evaluations and
    post-evaluation trials, robot-steps x the task's ``seconds_per_robot_step``."""
    from swarmtai.tasks import get_task

    task = get_task(config.run.task, config.run.robots)
    worlds = config.neat.population * config.run.trials + config.run.post_trials
    steps = config.run.generations * worlds * config.sim.steps * task.n_robots
    return steps * task.seconds_per_robot_step
