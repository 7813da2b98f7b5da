"""Sampled average state (Gomes & Christensen, GECCO 2013; docs/extensions.md): the swarm's mean
sensor-effector state in each of W equal time windows, the windows concatenated.

- **Per trial.** Every ``every`` steps, the mean over the N robots of their state vectors
  (:mod:`swarmtai.world.states`; a dead robot's is the dead vector); each window's value is the
  mean of those over its samples (the simulator keeps the window sums); the W windows in time
  order give 12 W values (aggregation) or 17 W (sharing). No discretisation, no filter.
- **Trials merged** by the element-wise mean.
- **Distance:** ``sum_i |a_i - b_i| / (2 L)``, the Manhattan distance normalised by the vector's
  length L, in [0, 1] (``GenericCentroidNovelty``).

The number of samples ``steps // every`` must be a multiple of ``windows`` (the original appends
a short window otherwise, and divides by zero when W exceeds it). Defaults: ``every`` 5 steps
(the value of the author's later code) and ``windows`` 10 (found in neither the paper nor the
code; docs/extensions.md says why 10).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import numpy.typing as npt

from swarmtai.behaviours.base import Behaviour
from swarmtai.behaviours.values import Values
from swarmtai.errors import SwarmtaiError
from swarmtai.world.params import SimParams
from swarmtai.world.result import SimResult
from swarmtai.world.states import StateSampling, vector_size


@dataclass(frozen=True)
class AverageStateOptions:
    """``search.behaviour_options`` of ``average-state``."""

    every: int = 5
    """Steps between two samples of the robots' states."""
    windows: int = 10
    """Time windows (W) of a trial."""

    def __post_init__(self) -> None:
        if not 1 <= self.every <= 100_000:
            raise SwarmtaiError(f"search.behaviour_options.every must be >= 1, got {self.every}")
        if not 1 <= self.windows <= 10_000:
            raise SwarmtaiError(
                f"search.behaviour_options.windows must be in 1..10000, got {self.windows}"
            )


def window_means(windows: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """(G, T, W, V) windows -> (G, T, W V), concatenated in time order."""
    return windows.reshape(*windows.shape[:2], -1)


class AverageState(Behaviour):
    """``average-state``: the sampled average state (module docstring)."""

    name: ClassVar[str] = "average-state"
    Options: ClassVar[type] = AverageStateOptions
    source: ClassVar[str] = "sampled average state (Gomes & Christensen, GECCO 2013)"

    def sampling(self, options: Any) -> StateSampling:
        return StateSampling(every=options.every, windows=options.windows)

    def check(self, options: Any, params: SimParams) -> None:
        samples = params.steps // options.every
        if samples == 0 or samples % options.windows:
            raise SwarmtaiError(
                f"average-state needs the samples of a trial ({params.steps} steps // every "
                f"{options.every} = {samples}) to be a multiple of windows = {options.windows}"
            )

    def dimension(self, options: Any, params: SimParams, task: Any) -> int | None:
        """12 W (aggregation) or 17 W (sharing)."""
        return int(vector_size(task.spec)) * int(options.windows)

    def trials(self, task: Any, result: SimResult, params: SimParams, options: Any) -> Any:
        """(G, T, W V): the window sums over robots and samples, divided by both."""
        if result.state_windows is None:
            raise ValueError("average-state needs a simulator that keeps the state windows")
        n_r = result.death_step.shape[-1]
        per_window = (params.steps // options.every) // options.windows
        return window_means(result.state_windows / (n_r * per_window))

    def merge(self, trials: Any, options: Any) -> Values:
        return np.asarray(trials, np.float64).mean(axis=1)

    def distances(self, queries: Values, points: Values, options: Any) -> npt.NDArray[np.float64]:
        """``sum |a - b| / (2 L)``."""
        from scipy.spatial.distance import cdist  # ~0.6 s import: lazily

        q = np.asarray(queries, np.float64)
        d = cdist(q, np.asarray(points, np.float64), metric="cityblock")
        return np.asarray(d / (2.0 * q.shape[1]), np.float64)
