"""The paper's two tasks: aggregation (§3) and resource sharing (§4).

- :mod:`~swarmtai.tasks.base` -- the task protocol and the harmonic mean over trials;
- :mod:`~swarmtai.tasks.aggregation` -- F_a, b_cm, b_cl, b_cmcl;
- :mod:`~swarmtai.tasks.sharing` -- F_s, b_simple, b_extra;
- :mod:`~swarmtai.tasks.placement` -- random start placement and poses files.
- :mod:`~swarmtai.tasks.handmade` -- a hand-made sharing controller built from rules.
"""

from __future__ import annotations

from swarmtai.errors import SwarmtaiError
from swarmtai.neat.genome import Genome
from swarmtai.tasks.aggregation import Aggregation
from swarmtai.tasks.base import Task, harmonic_mean
from swarmtai.tasks.sharing import Sharing
from swarmtai.world.layout import MAX_ROBOTS

TASKS: dict[str, type[Aggregation] | type[Sharing]] = {
    "aggregation": Aggregation,
    "sharing": Sharing,
}


SCALING_TASK = "sharing"
"""The task ``bench scaling`` measures unless told otherwise: the heavier world (the energy
model and the station's ring)."""


def get_task(name: str, robots: int | None = None) -> Task:
    """The task called ``name``, with ``robots`` robots per arena (default: the paper's 7 for
    aggregation, 5 for sharing); unknown names and sizes below 2 are user errors."""
    if name not in TASKS:
        raise SwarmtaiError(f"unknown task '{name}' (choose from {', '.join(sorted(TASKS))})")
    if robots is None or robots == 0:
        return TASKS[name]()
    if not 2 <= robots <= MAX_ROBOTS:
        raise SwarmtaiError(f"robots per arena must be 2..{MAX_ROBOTS}, got {robots}")
    return TASKS[name](n_robots=robots)


def check_genome(task: Task, genome: Genome, where: object) -> None:
    """A user error unless ``genome``'s input and output counts are the task's."""
    if genome.n_inputs != task.n_inputs or genome.n_outputs != task.n_outputs:
        raise SwarmtaiError(
            f"{where}: the {task.name} task needs {task.n_inputs} inputs and {task.n_outputs} "
            f"outputs, the genome has {genome.n_inputs} and {genome.n_outputs}"
        )


__all__ = [
    "SCALING_TASK",
    "TASKS",
    "Aggregation",
    "Sharing",
    "Task",
    "check_genome",
    "get_task",
    "harmonic_mean",
]
