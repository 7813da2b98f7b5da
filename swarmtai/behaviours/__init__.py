"""Behaviour measures: the characterisations novelty search compares (paper §2, Eq. 1).

- :mod:`~swarmtai.behaviours.base` -- what a measure declares (:class:`Behaviour`);
- :mod:`~swarmtai.behaviours.values` -- dense vectors and sparse counts, and how files store them;
- :mod:`~swarmtai.behaviours.paper` -- the paper's b_cm, b_cl, b_cmcl (§3.2), b_simple, b_extra
  (§4.2);
- :mod:`~swarmtai.behaviours.state_count` -- combined state count (GECCO 2013);
- :mod:`~swarmtai.behaviours.average_state` -- sampled average state (GECCO 2013).

:data:`BEHAVIOURS` is the registry: a new measure is its module, one line here and its tests.
"""

from __future__ import annotations

from swarmtai.behaviours.average_state import AverageState
from swarmtai.behaviours.base import Behaviour
from swarmtai.behaviours.paper import CentreAndClusters, CentreOfMass, Clusters, Extra, Simple
from swarmtai.behaviours.state_count import StateCount
from swarmtai.errors import SwarmtaiError

BEHAVIOURS: dict[str, Behaviour] = {
    b.name: b
    for b in (
        CentreOfMass(),
        Clusters(),
        CentreAndClusters(),
        Simple(),
        Extra(),
        StateCount(),
        AverageState(),
    )
}


def behaviours_for(task: str) -> tuple[str, ...]:
    """The measures defined for ``task``, in registry order."""
    return tuple(n for n, b in BEHAVIOURS.items() if b.tasks is None or task in b.tasks)


def get_behaviour(name: str, task: str) -> Behaviour:
    """The measure ``name`` for ``task``; a user error if there is none."""
    allowed = behaviours_for(task)
    if name not in allowed:
        raise SwarmtaiError(
            f"search.behaviour must be one of {', '.join(allowed)} for the {task} task, "
            f"got {name!r}"
        )
    return BEHAVIOURS[name]


__all__ = ["BEHAVIOURS", "Behaviour", "behaviours_for", "get_behaviour"]
