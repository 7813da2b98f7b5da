"""The sensor-effector state of a robot, sampled during a simulation: what the authors' generic
behaviour measures are built from (Gomes & Christensen, GECCO 2013; docs/extensions.md).

Every ``every`` steps (after steps ``every - 1``, ``2 every - 1``, ...), each robot's state is a
vector in [-1, 1] built from the inputs its network read in that step and the outputs it gave:

- each ring of 8 sector readings reduced to 4 quadrants, each the minimum (the nearest object)
  of three neighbouring sectors: front ``min(s7, s0, s1)``, left ``min(s1, s2, s3)``, back
  ``min(s3, s4, s5)``, right ``min(s5, s6, s7)`` (diagonal sectors feed two quadrants);
- every single-value input as it is (aggregation: the count sensor; sharing: energy, charging);
- the two wheels as ``v / vmax`` (0 when the stop output stops the robot) and the stop flag
  (+1 when stopped, -1 otherwise).

Aggregation: 4 + 4 + 1 + 3 = 12 values; sharing: 4 + 4 + 4 + 2 + 3 = 17. A dead robot's vector
is :func:`dead_vector` (every quadrant +1, nothing seen; every other input -1; wheels 0; stop -1).

Two accumulators the simulators keep, per trial, when a :class:`StateSampling` asks for them:

- ``state_keys`` (``bins`` > 0): each robot's state discretised into ``bins`` levels and packed
  into one integer key per robot and sample, ``-1`` for a dead robot (the combined state count);
- ``state_windows`` (``windows`` > 0): the swarm's summed state vector over each of ``windows``
  equal runs of samples (the sampled average state); divided by robots x samples per window it
  is the swarm's mean state in that window.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from swarmtai.world.layout import SECTORS, STOP_THRESHOLD, WorldSpec

EFFECTORS = 3
"""Left wheel, right wheel, stop flag: the last three values of every state vector."""
KEY_LIMIT = 2**63
"""A state key is an int64: the ``bins ** size`` keys 0..bins^size - 1 must stay below this."""


def max_bins(size: int) -> int:
    """The most discretisation levels whose keys of ``size``-value states fit an int64: 13 for
    sharing's 17 values (13^17 = 8.7e18 < 2^63 = 9.2e18, 14^17 = 3.1e19 is not), 38 for
    aggregation's 12."""
    bins = 2
    while (bins + 1) ** size < KEY_LIMIT:
        bins += 1
    return bins


@dataclass(frozen=True)
class StateSampling:
    """Which state accumulators a simulation keeps (module docstring). ``every``: steps between
    samples; ``bins``: levels of the state keys (0: no keys); ``windows``: time windows of the
    averaged state (0: none; it must divide the number of samples)."""

    every: int = 5
    bins: int = 0
    windows: int = 0

    def __post_init__(self) -> None:
        if self.every < 1:
            raise ValueError(f"state sampling needs every >= 1, not {self.every}")
        if self.bins != 0 and self.bins < 2:
            raise ValueError(f"state bins must be 0 or at least 2, not {self.bins}")
        if self.windows < 0:
            raise ValueError(f"state windows must be >= 0, not {self.windows}")

    def samples(self, steps: int) -> int:
        """How many states a trial of ``steps`` steps samples."""
        return steps // self.every

    def cuts(self) -> npt.NDArray[np.float64]:
        """(bins - 1,) the level boundaries: a value ``v`` has level ``#{c : v >= c}``, which is
        ``floor((v + 1) / 2 (bins - 1) + 1/2)``, rounding half up (as Java's ``Math.round`` in
        the original code), without a rounding step that could differ between simulators."""
        k = np.arange(1, self.bins)
        return (2.0 * k - 1.0) / (self.bins - 1) - 1.0


def rings(spec: WorldSpec) -> tuple[int, ...]:
    """The first input of every ring of sector readings, in input order."""
    out, start = [], 0
    for slot in spec.inputs:
        if slot.width == SECTORS:
            out.append(start)
        start += slot.width
    return tuple(out)


def singles(spec: WorldSpec) -> tuple[int, ...]:
    """Every single-value input, in input order."""
    out, start = [], 0
    for slot in spec.inputs:
        if slot.width == 1:
            out.append(start)
        start += slot.width
    return tuple(out)


def vector_size(spec: WorldSpec) -> int:
    """Values of the state vector: 12 (aggregation), 17 (sharing)."""
    return 4 * len(rings(spec)) + len(singles(spec)) + EFFECTORS


QUADRANTS = ((7, 0, 1), (1, 2, 3), (3, 4, 5), (5, 6, 7))
"""The sectors each quadrant is the minimum of: front, left, back, right."""


def reduce_sectors(sectors: npt.NDArray[np.float32]) -> npt.NDArray[np.float32]:
    """(..., 8) sector readings -> (..., 4) quadrants (module docstring)."""
    return np.stack([sectors[..., list(q)].min(axis=-1) for q in QUADRANTS], axis=-1)


def dead_vector(spec: WorldSpec) -> npt.NDArray[np.float32]:
    """The state of a dead robot: +1 per quadrant, -1 per single input, wheels 0, stop -1."""
    return np.array(
        [1.0] * (4 * len(rings(spec))) + [-1.0] * len(singles(spec)) + [0.0, 0.0, -1.0],
        np.float32,
    )


def state_vectors(
    spec: WorldSpec,
    inputs: npt.NDArray[np.floating],
    outputs: npt.NDArray[np.floating],
    alive: npt.NDArray[np.bool_],
) -> npt.NDArray[np.float32]:
    """(..., V) float32 state vectors from a step's (..., n_inputs) inputs and (..., 3)
    outputs; ``alive`` (...) False rows get :func:`dead_vector`."""
    x = np.asarray(inputs, np.float32)
    o = np.asarray(outputs, np.float32)
    parts = [reduce_sectors(x[..., s : s + SECTORS]) for s in rings(spec)]
    parts.append(x[..., list(singles(spec))])
    stopped = o[..., 2] > STOP_THRESHOLD
    two, one = np.float32(2.0), np.float32(1.0)
    wheels = np.where(stopped[..., None], np.float32(0.0), two * o[..., :2] - one)
    parts.append(wheels.astype(np.float32))
    parts.append(np.where(stopped, one, -one)[..., None].astype(np.float32))
    vector = np.concatenate(parts, axis=-1)
    return np.where(np.asarray(alive)[..., None], vector, dead_vector(spec)).astype(np.float32)


def levels(vectors: npt.NDArray[np.float32], bins: int) -> npt.NDArray[np.int64]:
    """(..., V) -> (..., V) the level of every value (:meth:`StateSampling.cuts`)."""
    cuts = StateSampling(bins=bins).cuts()
    return (np.asarray(vectors, np.float64)[..., None] >= cuts).sum(axis=-1).astype(np.int64)


def state_keys(
    vectors: npt.NDArray[np.float32], alive: npt.NDArray[np.bool_], bins: int
) -> npt.NDArray[np.int64]:
    """(..., V) -> (...) one key per state: its levels as the digits of a base-``bins`` number
    (value ``j`` the ``j``-th digit), exact and collision-free (the original hashed the levels,
    where two patterns could merge); -1 for a dead robot (one "dead" state). ``bins`` must be
    at most :func:`max_bins` of V (the configuration refuses more)."""
    if bins > max_bins(vectors.shape[-1]):
        raise ValueError(f"{bins} levels of {vectors.shape[-1]} values overflow an int64 key")
    digits = levels(vectors, bins)
    weights = np.int64(bins) ** np.arange(digits.shape[-1], dtype=np.int64)
    return np.where(np.asarray(alive), digits @ weights, np.int64(-1))


def from_trace(
    spec: WorldSpec,
    inputs: npt.NDArray[np.floating],
    outputs: npt.NDArray[np.floating],
    energy: npt.NDArray[np.floating],
    sampling: StateSampling,
) -> tuple[npt.NDArray[np.int64] | None, npt.NDArray[np.float64] | None]:
    """The two accumulators from a full trace: (..., steps, R, n_inputs) inputs, (..., steps,
    R, 3) outputs and (..., steps + 1, R) energies (a robot is alive after step t when its
    energy after it is above 0, revivals included). Returns (..., E, R) keys and (..., W, V)
    window sums, or None for the accumulators ``sampling`` does not ask for (the simulators'
    definition, in NumPy)."""
    steps = inputs.shape[-3]
    n_samples = sampling.samples(steps)
    at = np.arange(1, n_samples + 1) * sampling.every - 1
    x, o = inputs[..., at, :, :], outputs[..., at, :, :]
    alive = np.asarray(energy)[..., at + 1, :] > 0
    vectors = state_vectors(spec, np.nan_to_num(x), np.nan_to_num(o), alive)
    keys = state_keys(vectors, alive, sampling.bins) if sampling.bins else None
    windows = None
    if sampling.windows:
        w = sampling.windows
        per = vectors.astype(np.float64).sum(axis=-2)  # (..., E, V) summed over the robots
        windows = per.reshape(*per.shape[:-2], w, n_samples // w, per.shape[-1]).sum(axis=-2)
    return keys, windows
