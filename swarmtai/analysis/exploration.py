"""The explored behaviour space as a 2-D histogram (paper Fig. 8: survivors x mean energy)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from swarmtai.runs.read import Run


def exploration_histogram(
    runs: Sequence[Run],
    behaviour: str = "simple",
    bins: int = 20,
    value_range: tuple[tuple[float, float], tuple[float, float]] = ((0.0, 1.0), (0.0, 1.0)),
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Counts of every evaluated individual of every generation of ``runs`` over the first two
    components of ``behaviour`` (b_simple: survivors/N, mean energy/Emax).

    Returns (counts (bins, bins) indexed [x-bin, y-bin], x edges, y edges). Values on the upper
    edge fall into the last bin, as in numpy.histogram2d.
    """
    points = np.concatenate([r.behaviours(behaviour)[..., :2].reshape(-1, 2) for r in runs])
    counts, x_edges, y_edges = np.histogram2d(
        points[:, 0], points[:, 1], bins=bins, range=value_range
    )
    return counts, x_edges, y_edges
