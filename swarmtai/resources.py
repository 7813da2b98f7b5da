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
    recorded: int = 0,
) -> None:
    """Raise a SwarmtaiError when the batch, and the ``recorded`` bytes of its samples and
    behaviours (:func:`recorded_bytes`), would need more memory than is available."""
    need = recorded + batch_bytes(
        worlds, robots, steps, nodes=nodes, inputs=inputs, trace=trace, trace_copies=trace_copies
    )
    have = available_memory()
    if need > have:
        what = f"{worlds} worlds x {robots} robots" + (f" x {steps} traced steps" * trace)
        if recorded:
            what += f" x {steps} steps, with their samples and behaviours,"
        raise SwarmtaiError(
            f"{what} needs about {_gib(need)} of memory, but {_gib(have)} is available; "
            "use fewer genomes, trials, robots or steps (or sample less often)"
        )


def recorded_bytes(config: Any, task: Any) -> int:
    """Estimated bytes of what a generation records beside the robots' state, for a run of
    ``config`` on ``task``: the position samples (float32 on the simulator, float64 once read),
    the state keys and window sums its behaviour measure asks the simulator for (held there
    and once read), and its behaviour vectors, per trial and in an archive of the expected
    size after the last generation (float64)."""
    from swarmtai.behaviours import BEHAVIOURS
    from swarmtai.world.layout import world_spec
    from swarmtai.world.states import vector_size

    worlds = config.neat.population * config.run.trials
    robots, steps = task.n_robots, config.sim.steps
    total = worlds * (steps // config.sim.sample_every) * robots * 2 * (4 + 8)
    measure = BEHAVIOURS[config.search.behaviour]
    options = measure.options(config.search.behaviour_options)
    sampling = measure.sampling(options)
    if sampling is not None:
        samples = sampling.samples(steps)
        if sampling.bins:
            total += worlds * samples * robots * 8 * 2
        total += worlds * sampling.windows * vector_size(world_spec(task)) * 8 * 2
    dimension = measure.dimension(options, config.sim, task)
    if dimension is not None:
        archive = config.neat.population * (
            1 + config.search.archive_probability * config.run.generations
        )
        total += int((worlds + archive) * dimension * 8)
    return total


def check_resources(config: Any) -> None:
    """Refuse a run whose batches or checkpoint cannot fit (before anything is written)."""
    from swarmtai.tasks import get_task

    task = get_task(config.run.task, config.run.robots)
    nodes = task.n_inputs + task.n_outputs + 64  # networks grow; room for 64 hidden nodes
    genes = task.n_inputs * task.n_outputs + nodes
    worlds = config.neat.population * config.run.trials
    check_batch(
        worlds,
        task.n_robots,
        config.sim.steps,
        nodes=nodes,
        inputs=task.n_inputs,
        recorded=recorded_bytes(config, task),
    )
    check_batch(config.run.post_trials, task.n_robots, 1, nodes=nodes, inputs=task.n_inputs)
    checkpoint = config.neat.population * genes * CHECKPOINT_BYTES_PER_GENE
    if checkpoint > MAX_CHECKPOINT_BYTES:
        raise SwarmtaiError(
            f"a population of {config.neat.population} makes checkpoints of about "
            f"{checkpoint / 2**20:.0f} MiB each (at most {MAX_CHECKPOINT_BYTES // 2**20} MiB); "
            "use a smaller neat.population"
        )


STARTUP_SECONDS = 8.0
"""What a run spends before its first generation's simulation: Python's imports and Taichi's
compiling of the step kernels on a CPU (6-9 s for tiny-sharing, whose generations take well
under a second, on this project's 2-core development machine)."""


def generation_seconds(config: Any) -> float:
    """A rough time for one generation on one core: its evaluations and post-evaluation
    trials, robot-steps x the task's ``seconds_per_robot_step``."""
    from swarmtai.tasks import get_task

    task = get_task(config.run.task, config.run.robots)
    worlds = config.neat.population * config.run.trials + config.run.post_trials
    return worlds * config.sim.steps * task.n_robots * task.seconds_per_robot_step


def estimate_seconds(config: Any) -> float:
    """A rough time for the whole run on one core: :data:`STARTUP_SECONDS`, then every
    generation's :func:`generation_seconds`."""
    return STARTUP_SECONDS + config.run.generations * generation_seconds(config)
