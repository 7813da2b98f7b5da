"""The paper's task-specific behaviour characterisations (§3.2, §4.2): b_cm, b_cl and b_cmcl of
aggregation (Eq. 3-5), b_simple and b_extra of resource sharing (Eq. 7-8).

Each task computes its own from the records every run keeps (``Task.behaviours``: per trial, then
the element-wise mean over trials, as the paper merges them), so they are stored for every run
whatever its ``search.behaviour``; novelty compares them by the Euclidean distance (Eq. 1).
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
import numpy.typing as npt

from swarmtai.behaviours.base import Behaviour
from swarmtai.behaviours.values import Values
from swarmtai.world.params import SimParams
from swarmtai.world.result import SimResult


class TaskBehaviour(Behaviour):
    """One of a task's own characterisations, by name."""

    stored: ClassVar[bool] = True
    euclidean: ClassVar[bool] = True
    """Novelty may use the k-d search of :func:`swarmtai.search.novelty.novelty` (Euclidean)."""
    per_sample: ClassVar[bool] = False
    """One component per position sample (``sim.steps // sim.sample_every``), not a fixed
    number."""
    size: ClassVar[int] = 0
    """Components when not per sample."""

    def dimension(self, options: Any, params: SimParams, task: Any) -> int | None:
        samples = params.steps // params.sample_every
        return samples * self.size if self.per_sample else self.size

    def trials(self, task: Any, result: SimResult, params: SimParams, options: Any) -> Any:
        """The task's characterisation, its trials already merged by the mean (module
        docstring)."""
        return task.behaviours(result, params)[self.name]

    def merge(self, trials: Any, options: Any) -> Values:
        return np.asarray(trials, np.float64)

    def distances(self, queries: Values, points: Values, options: Any) -> npt.NDArray[np.float64]:
        """The Euclidean distance (Eq. 1)."""
        from scipy.spatial.distance import cdist  # ~0.6 s import: lazily

        return np.asarray(cdist(np.asarray(queries), np.asarray(points)), np.float64)


class CentreOfMass(TaskBehaviour):
    name = "cm"
    tasks = ("aggregation",)
    per_sample, size = True, 1
    source = "b_cm, Eq. 3 (§3.2)"
    packed_step = 2.0**-12
    """b_cm is a distance normalised to [0, 1] (Eq. 3): packed to 1/4096 (error at most 1.2e-4
    per sample, against a median spread of 0.08 per sample over a generation's individuals in a
    paper-size aggregation run) a 250-generation run fits the packed budget (docs/evolution.md,
    "Packed runs")."""


class Clusters(TaskBehaviour):
    name = "cl"
    tasks = ("aggregation",)
    per_sample, size = True, 1
    source = "b_cl, Eq. 4 (§3.2)"


class CentreAndClusters(TaskBehaviour):
    name = "cmcl"
    tasks = ("aggregation",)
    per_sample, size = True, 2
    source = "b_cmcl, Eq. 5 (§3.2)"


class Simple(TaskBehaviour):
    name = "simple"
    tasks = ("sharing",)
    size = 2
    source = "b_simple, Eq. 7 (§4.2)"


class Extra(TaskBehaviour):
    name = "extra"
    tasks = ("sharing",)
    size = 4
    source = "b_extra, Eq. 8 (§4.2)"
