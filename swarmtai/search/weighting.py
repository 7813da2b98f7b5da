"""Weighted behaviour components (paper §6.1: weights on the components of a behaviour
characterisation, "modified during evolution, either manually or automatically").

Novelty's distances are taken between weighted vectors ``x_j * w_j * s_j``:

- ``w`` -- ``search.behaviour_weights``, one manual weight per component (empty: all 1);
- ``s`` -- ``search.behaviour_scaling``: ``none`` (all 1) or ``archive-spread``, the automatic
  rule: each generation, ``s_j = 1 / (max_j - min_j)`` over the population and the archive
  together, so every component spans the same unit range whatever its natural scale (a
  component that is easy to vary, such as b_extra's speed, no longer dominates the distance:
  the paper's §6.1 concern). A component with no spread keeps ``s_j = 1`` (it adds nothing to
  any distance).

The behaviours stored in the run (population files, archive) are never weighted; only the
distances are.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

SCALINGS = ("none", "archive-spread")


def spread_scale(points: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """(D,) ``1 / (max - min)`` of each component over ``points`` (N, D); 1 where it is 0."""
    if points.shape[0] == 0:
        return np.ones(points.shape[1])
    spread = points.max(axis=0) - points.min(axis=0)
    return np.where(spread > 0, 1.0 / np.where(spread > 0, spread, 1.0), 1.0)


def component_weights(
    population: npt.NDArray[np.float64],
    archive: npt.NDArray[np.float64],
    weights: tuple[float, ...],
    scaling: str,
) -> npt.NDArray[np.float64] | None:
    """(D,) the factors ``w_j s_j`` the distances use this generation; None when both are off
    (no weights, no scaling: the vectors are used as they are)."""
    if not weights and scaling == "none":
        return None
    dimension = population.shape[1]
    factor = np.ones(dimension) if not weights else np.asarray(weights, np.float64)
    if factor.shape != (dimension,):
        raise ValueError(f"{len(weights)} behaviour weights for a {dimension}-component behaviour")
    if scaling == "archive-spread":
        factor = factor * spread_scale(np.concatenate([population, archive]))
    elif scaling != "none":
        raise ValueError(f"unknown behaviour scaling {scaling!r}")
    return factor
