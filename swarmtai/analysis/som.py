"""Kohonen self-organising maps of behaviour vectors (paper §3.4, Fig. 3-5, Table 1).

One map is trained on the behaviours of several methods together; each individual is then
mapped to its best-matching neuron, and each method's share of individuals per neuron (region)
is reported, as the paper's Table 1 does. Uses MiniSom.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from swarmtai.runs.read import Run


@dataclass
class BehaviourMap:
    """A trained map: ``weights`` (rows, cols, D) are the neurons' behaviour vectors."""

    weights: npt.NDArray[np.float64]
    som: object

    @property
    def shape(self) -> tuple[int, int]:
        return int(self.weights.shape[0]), int(self.weights.shape[1])

    def regions(self, behaviours: npt.NDArray[np.float64]) -> npt.NDArray[np.int64]:
        """(N,) index ``row * cols + col`` of each behaviour's best-matching neuron."""
        flat = self.weights.reshape(-1, self.weights.shape[-1])
        d = ((behaviours[:, None, :] - flat[None, :, :]) ** 2).sum(-1)
        return np.argmin(d, axis=1)

    def shares(self, behaviours: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """(rows * cols,) percentage of ``behaviours`` mapped to each neuron (sums to 100)."""
        counts = np.bincount(self.regions(behaviours), minlength=self.shape[0] * self.shape[1])
        return 100.0 * counts / counts.sum()


def pooled_behaviours(runs: Sequence[Run], behaviour: str) -> npt.NDArray[np.float64]:
    """(N, D) every individual of every generation of ``runs``."""
    per_run = [r.behaviours(behaviour) for r in runs]
    return np.concatenate([b.reshape(-1, b.shape[-1]) for b in per_run])


def train_map(
    samples: Mapping[str, npt.NDArray[np.float64]],
    shape: tuple[int, int] = (5, 5),
    iterations: int = 5000,
    seed: int = 0,
    sigma: float = 1.5,
    learning_rate: float = 0.5,
) -> BehaviourMap:
    """Train one map on the behaviour vectors of every method in ``samples`` (method ->
    (N, D)); initialised from the principal components of all of them, then trained on
    ``iterations`` vectors drawn by a seeded generator, each from a method chosen uniformly and
    a row of it chosen uniformly (:func:`training_order`), so every row of every method can be
    drawn and each method weighs the same, whatever its number of rows; the same data and seed
    give the same map."""
    from minisom import MiniSom

    data = np.concatenate(list(samples.values()))
    som = MiniSom(
        shape[0],
        shape[1],
        data.shape[1],
        sigma=sigma,
        learning_rate=learning_rate,
        random_seed=seed,
    )
    if data.shape[1] > 1 and data.shape[0] > 1 and np.ptp(data, axis=0).max() > 0:
        som.pca_weights_init(data)
    else:
        som.random_weights_init(data)
    order = training_order([len(v) for v in samples.values()], iterations, seed)
    # MiniSom's train visits its data in order (index t % len(data) at step t), so the drawn
    # order is the training sequence; its own train_random visits only the first `iterations`
    # rows of a larger set (arange(iterations) % len(data), shuffled)
    som.train(data[order], iterations, random_order=False)
    return BehaviourMap(np.asarray(som.get_weights(), np.float64), som)


def training_order(sizes: Sequence[int], iterations: int, seed: int) -> npt.NDArray[np.int64]:
    """(iterations,) row indices into the methods' rows concatenated (method k holds
    ``sizes[k]`` rows): each draw picks a method with rows uniformly, then one of its rows
    uniformly, from ``default_rng(seed)``."""
    sizes_array = np.asarray(sizes, np.int64)
    starts = np.concatenate([[0], np.cumsum(sizes_array)[:-1]])
    present = np.flatnonzero(sizes_array > 0)
    rng = np.random.default_rng(seed)
    method = present[rng.integers(0, len(present), iterations)]
    row = (rng.random(iterations) * sizes_array[method]).astype(np.int64)
    return np.asarray(starts[method] + np.minimum(row, sizes_array[method] - 1), np.int64)
