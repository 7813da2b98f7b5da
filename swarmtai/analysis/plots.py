"""Matplotlib figures of the paper's kinds (they take data, return a Figure)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import numpy.typing as npt

from swarmtai.analysis.fitness import best_so_far, highest_fitness
from swarmtai.analysis.som import BehaviourMap
from swarmtai.runs import Run


def _pyplot():
    """pyplot, imported on first use (matplotlib chooses Agg by itself on a headless machine
    and the inline backend in a notebook)."""
    import matplotlib.pyplot as plt

    return plt


def fitness_trajectories(groups: Mapping[str, Sequence[Run]], title: str = ""):
    """Mean best-so-far post-evaluated fitness per generation, with the standard error band
    (paper Fig. 2, 6, 11)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for method, runs in groups.items():
        curves = best_so_far(runs)
        mean = np.nanmean(curves, axis=0)
        n = np.sum(~np.isnan(curves), axis=0)
        se = np.nanstd(curves, axis=0) / np.sqrt(np.maximum(n, 1))
        x = np.arange(curves.shape[1])
        ax.plot(x, mean, label=f"{method} ({len(runs)} runs)")
        ax.fill_between(x, mean - se, mean + se, alpha=0.2)
    ax.set_xlabel("generation")
    ax.set_ylabel("best fitness so far (post-evaluated)")
    ax.set_title(title or "Fitness trajectories")
    ax.legend(loc="lower right")
    fig.tight_layout()
    return fig


def highest_fitness_boxplot(groups: Mapping[str, Sequence[Run]], title: str = ""):
    """Box plots of each run's highest post-evaluated fitness, per method."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    data = [highest_fitness(runs) for runs in groups.values()]
    ax.boxplot(data, tick_labels=list(groups))
    ax.set_ylabel("highest fitness (post-evaluated)")
    ax.set_title(title or "Highest fitness per run")
    fig.tight_layout()
    return fig


def exploration_map(
    counts: npt.NDArray[np.float64],
    x_edges: npt.NDArray[np.float64],
    y_edges: npt.NDArray[np.float64],
    title: str = "",
    xlabel: str = "survivors / N",
    ylabel: str = "mean energy / Emax",
):
    """A 2-D histogram of the explored behaviour space, log-scaled counts (paper Fig. 8)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(4.8, 4.0))
    image = ax.pcolormesh(x_edges, y_edges, np.log10(1.0 + counts.T), cmap="Greys")
    fig.colorbar(image, ax=ax, label="log10(1 + individuals)")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title or "Explored behaviour space")
    fig.tight_layout()
    return fig


def som_map(behaviour_map: BehaviourMap, shares: npt.NDArray[np.float64], title: str = ""):
    """The Kohonen map as the paper draws it: each neuron a cell with its behaviour vector as a
    small line plot (bars for vectors of up to 4 values), shaded by the share of individuals
    mapped to it (paper Fig. 3-5)."""
    plt = _pyplot()
    rows, cols = behaviour_map.shape
    fig, axes = plt.subplots(rows, cols, figsize=(1.3 * cols, 1.1 * rows), squeeze=False)
    top = max(float(shares.max()), 1e-9)
    for r in range(rows):
        for c in range(cols):
            ax = axes[r][c]
            share = shares[r * cols + c]
            ax.set_facecolor((1 - 0.6 * share / top,) * 3)
            vector = behaviour_map.weights[r, c]
            if vector.size <= 4:  # b_simple, b_extra: one bar per component
                ax.bar(np.arange(vector.size), vector, color="black", width=0.6)
            else:  # b_cm, b_cl, b_cmcl: the vector over time
                ax.plot(vector, color="black", linewidth=0.8)
            ax.set_ylim(-0.05, 1.05)
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_title(f"{share:.1f}%", fontsize=7, pad=1)
    fig.suptitle(title or "Kohonen map of behaviours")
    fig.tight_layout()
    return fig
