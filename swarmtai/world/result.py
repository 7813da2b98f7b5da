"""What one batched simulation returns: everything fitness and behaviours need (docs/model.md).

Shapes use G genomes, T trials, R robots, S behaviour samples (steps // sample_every).
Both simulators (Taichi and the NumPy reference) return this same structure.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

STAT_NAMES = (
    "energy_sum",
    "alive_steps",
    "alive_energy_sum",
    "alive_speed_sum",
    "alive_station_distance_sum",
)
"""Per-trial float64 accumulators of the sharing task (docs/model.md), over steps t = 1..T:

- ``energy_sum``: sum over t and robots of e_{i,t}, dead robots counting 0 (F_s, Eq. 6);
- ``alive_steps``: A, the number of steps that end with at least one robot alive;
- ``alive_energy_sum``: sum over those steps of the alive robots' mean energy (Eq. 7);
- ``alive_speed_sum``: sum over those steps of the alive robots' mean |(vl+vr)/2| / vmax
  (Eq. 8; normalised in the simulator, by the vmax its wheel speeds were computed with);
- ``alive_station_distance_sum``: same for the distance to the station (Eq. 8).
"""
ENERGY_SUM, ALIVE_STEPS, ALIVE_ENERGY, ALIVE_SPEED, ALIVE_DISTANCE = range(len(STAT_NAMES))


@dataclass(frozen=True)
class Trace:
    """Per-step arrays of a traced simulation (the ``--trace`` file of the README).

    Step 0 of ``pose`` and ``energy`` is the start state; entry ``t`` of ``inputs``, ``outputs``
    and ``charging`` belongs to step ``t + 1``. Dead robots neither sense nor think: their inputs
    and outputs are NaN.
    """

    pose: npt.NDArray[np.float32]
    """(G, T, steps + 1, R, 3) x, y, heading."""
    energy: npt.NDArray[np.float64]
    """(G, T, steps + 1, R)."""
    inputs: npt.NDArray[np.float32]
    """(G, T, steps, R, n_inputs) sensor readings fed to the network."""
    outputs: npt.NDArray[np.float32]
    """(G, T, steps, R, n_outputs) network outputs."""
    charging: npt.NDArray[np.int8]
    """(G, T, steps, R) 1 where the robot charged during the step."""


@dataclass(frozen=True)
class SimResult:
    """Per-trial records of a batch (see the module docstring for shapes)."""

    final_pose: npt.NDArray[np.float64]
    """(G, T, R, 3) pose after the last step."""
    final_energy: npt.NDArray[np.float64]
    """(G, T, R) energy after the last step (sharing; Emax in aggregation)."""
    death_step: npt.NDArray[np.int32]
    """(G, T, R) the step after which the robot's energy reached 0, or -1 if it survived."""
    samples: npt.NDArray[np.float64]
    """(G, T, S, R, 2) positions after steps sample_every, 2*sample_every, ..."""
    stats: npt.NDArray[np.float64]
    """(G, T, len(STAT_NAMES)) the sharing accumulators (zeros in aggregation)."""
    trace: Trace | None = None
    state_keys: npt.NDArray[np.int64] | None = None
    """(G, T, E, R) each robot's state key at each of E samples, -1 dead
    (:mod:`swarmtai.world.states`; None unless asked for)."""
    state_windows: npt.NDArray[np.float64] | None = None
    """(G, T, W, V) the swarm's summed state vectors in each of W time windows
    (:mod:`swarmtai.world.states`; None unless asked for)."""

    @property
    def survivors(self) -> npt.NDArray[np.int64]:
        """(G, T) robots alive at the end of each trial."""
        return (self.death_step < 0).sum(axis=-1)
