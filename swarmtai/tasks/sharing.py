"""The resource sharing task (paper §4): 5 robots share one charging station.

Fitness F_s (Eq. 6) and the behaviour characterisations b_simple (Eq. 7) and b_extra (Eq. 8),
computed from the per-trial accumulators the simulator keeps in float64.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import numpy.typing as npt

from swarmtai.tasks.base import SpecTask
from swarmtai.world import result as rec
from swarmtai.world.layout import SHARING, WorldSpec
from swarmtai.world.params import SimParams
from swarmtai.world.result import SimResult


def _per_alive_step(result: SimResult, column: int) -> npt.NDArray[np.float64]:
    """Mean over the A steps with at least one robot alive of an alive-robot mean; 0 if A = 0."""
    alive_steps = result.stats[..., rec.ALIVE_STEPS]
    total = result.stats[..., column]
    return np.divide(total, alive_steps, out=np.zeros_like(total), where=alive_steps > 0)


@dataclass(frozen=True)
class Sharing(SpecTask):
    """Resource sharing (§4.1): 5 robots; inputs obstacle[8], robot[8], station[8], energy,
    charging; 3 outputs; energy and the charging station."""

    n_robots: int = SHARING.robots
    behaviour_names: tuple[str, ...] = ("simple", "extra")

    label: ClassVar[str] = "resource sharing"
    fit_preset: ClassVar[str] = "sharing-fit"
    phase_preset: ClassVar[str] = "sharing-pmcns"
    som_behaviours: ClassVar[tuple[str, ...]] = ("extra", "simple")  # Fig. 9 and 12
    run_levels: ClassVar[tuple[float, ...]] = (0.2, 0.4, 0.6, 0.8)  # Table 3
    generic_baseline: ClassVar[str] = "simple"
    # the quick study's sharing runs, two at a time on 2 cores: 1.8-3.2 s a generation over 100
    seconds_per_robot_step: ClassVar[float] = 3.0e-7
    exploration: ClassVar[tuple[str, str, str] | None] = (  # Fig. 8 and 10
        "simple",
        "survivors / N",
        "mean energy / Emax",
    )

    @property
    def spec(self) -> WorldSpec:
        """The world the simulators run for this task (swarmtai.world.layout.SHARING)."""
        return SHARING.with_robots(self.n_robots)

    def trial_fitness(self, result: SimResult, params: SimParams) -> npt.NDArray[np.float64]:
        """F_s = 0.9 |a_T|/N + 0.1 sum_t sum_i e_{i,t} / (T N e_max), Eq. 6 (§4.2). (G, T)."""
        n = result.death_step.shape[-1]
        steps = params.steps
        energy = result.stats[..., rec.ENERGY_SUM] / (steps * n * params.energy_max)
        return 0.9 * result.survivors / n + 0.1 * energy

    def behaviours(
        self, result: SimResult, params: SimParams
    ) -> dict[str, npt.NDArray[np.float64]]:
        """b_simple (Eq. 7) and b_extra (Eq. 8), element-wise means over trials (§4.2)."""
        n = result.death_step.shape[-1]
        survivors = result.survivors / n
        energy = _per_alive_step(result, rec.ALIVE_ENERGY) / params.energy_max
        speed = _per_alive_step(result, rec.ALIVE_SPEED)
        distance = _per_alive_step(result, rec.ALIVE_DISTANCE) / params.d_max
        simple = np.stack([survivors, energy], axis=-1).mean(axis=1)
        extra = np.stack([survivors, energy, speed, distance], axis=-1).mean(axis=1)
        return {"simple": simple, "extra": extra}
