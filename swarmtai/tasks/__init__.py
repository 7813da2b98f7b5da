"""The paper's two tasks: aggregation (§3) and resource sharing (§4).

- :mod:`~swarmtai.tasks.base` -- the task protocol and the harmonic mean over trials;
- :mod:`~swarmtai.tasks.aggregation` -- F_a, b_cm, b_cl, b_cmcl;
- :mod:`~swarmtai.tasks.sharing` -- F_s, b_simple, b_extra;
- :mod:`~swarmtai.tasks.placement` -- random start placement and poses files.
"""

from __future__ import annotations

from swarmtai.errors import SwarmtaiError
from swarmtai.tasks.aggregation import Aggregation
from swarmtai.tasks.base import Task, harmonic_mean
from swarmtai.tasks.sharing import Sharing

TASKS: dict[str, type[Aggregation] | type[Sharing]] = {
    "aggregation": Aggregation,
    "sharing": Sharing,
}


def get_task(name: str) -> Task:
    """The task called ``name`` with the paper's swarm size; unknown names are a user error."""
    try:
        return TASKS[name]()
    except KeyError:
        raise SwarmtaiError(
            f"unknown task '{name}' (choose from {', '.join(sorted(TASKS))})"
        ) from None


__all__ = ["TASKS", "Aggregation", "Sharing", "Task", "get_task", "harmonic_mean"]
