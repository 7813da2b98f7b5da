"""The aggregation task (paper §3): 7 robots must form a single cluster.

Fitness F_a (Eq. 2) and the behaviour characterisations b_cm (Eq. 3), b_cl (Eq. 4) and
b_cmcl (Eq. 5), computed from the positions the simulator samples every 5 s.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import numpy.typing as npt

from swarmtai.tasks.base import SpecTask
from swarmtai.world.layout import AGGREGATION, WorldSpec
from swarmtai.world.params import SimParams
from swarmtai.world.result import SimResult


def centre_distances(positions: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """(..., R, 2) positions -> (..., R) distances of the robots to their centre of mass."""
    centre = positions.mean(axis=-2, keepdims=True)
    return np.linalg.norm(positions - centre, axis=-1)


def cluster_counts(positions: npt.NDArray[np.float64], distance: float) -> npt.NDArray[np.int64]:
    """(..., R, 2) -> (...) number of clusters: single linkage, robots closer than ``distance``.

    Two robots belong to the same cluster if they are closer than their sensor range (§3.2,
    Eq. 4). Connected components come from the transitive closure of the adjacency matrix
    (repeated boolean squaring); a robot starts a new cluster when no lower-index robot reaches it.
    """
    delta = positions[..., :, None, :] - positions[..., None, :, :]
    reach = np.einsum("...k,...k->...", delta, delta) < distance * distance
    n = positions.shape[-2]
    steps = 1
    while steps < n:
        reach = np.matmul(reach.astype(np.int32), reach.astype(np.int32)) > 0
        steps *= 2
    lower = np.tril(np.ones((n, n), bool), k=-1)
    return (~np.any(reach & lower, axis=-1)).sum(axis=-1)


@dataclass(frozen=True)
class Aggregation(SpecTask):
    """Aggregation (§3.1): 7 robots; inputs obstacle[8], robot[8], count; 3 outputs."""

    n_robots: int = AGGREGATION.robots
    behaviour_names: tuple[str, ...] = ("cm", "cl", "cmcl")

    label: ClassVar[str] = "aggregation"
    fit_preset: ClassVar[str] = "aggregation-fit"
    phase_preset: ClassVar[str] = "aggregation-ns-cmcl"
    som_behaviours: ClassVar[tuple[str, ...]] = ("cm",)  # Fig. 3
    run_levels: ClassVar[tuple[float, ...]] = (0.6, 0.7, 0.8, 0.85)  # Table 2
    generic_baseline: ClassVar[str] = "cmcl"
    # the quick study's size (100 x 5 + 50 trials of 2500 steps), two runs at a time on 2 cores:
    # 1.7-2.1 s a generation over the first 8
    seconds_per_robot_step: ClassVar[float] = 2.0e-7
    exploration: ClassVar[tuple[str, str, str] | None] = None

    @property
    def spec(self) -> WorldSpec:
        """The world the simulators run for this task (swarmtai.world.layout.AGGREGATION)."""
        return AGGREGATION.with_robots(self.n_robots)

    def trial_fitness(self, result: SimResult, params: SimParams) -> npt.NDArray[np.float64]:
        """F_a = (1/N) sum_i (1 - |R_T - r_{i,T}| / d_max), Eq. 2 (§3.2). (G, T)."""
        final = result.final_pose[..., :2]
        return np.mean(1.0 - centre_distances(final) / params.d_max, axis=-1)

    def behaviours(
        self, result: SimResult, params: SimParams
    ) -> dict[str, npt.NDArray[np.float64]]:
        """b_cm (Eq. 3), b_cl (Eq. 4), b_cmcl (Eq. 5), element-wise means over trials (§3.2)."""
        samples = result.samples  # (G, T, S, R, 2)
        cm = centre_distances(samples).mean(axis=-1) / params.d_max
        cl = cluster_counts(samples, params.cluster_distance) / samples.shape[-2]
        cm, cl = cm.mean(axis=1), cl.mean(axis=1)
        return {"cm": cm, "cl": cl, "cmcl": np.concatenate([cm, cl], axis=-1)}
