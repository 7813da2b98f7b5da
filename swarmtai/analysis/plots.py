"""Matplotlib figures of the paper's kinds (they take data, return a Figure)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from swarmtai.analysis.fitness import best_so_far, highest_fitness
from swarmtai.analysis.som import BehaviourMap
from swarmtai.runs.read import Run
from swarmtai.text import plural


def _pyplot():
    """pyplot, imported on first use (matplotlib chooses Agg by itself on a headless machine
    and the inline backend in a notebook)."""
    import matplotlib.pyplot as plt

    return plt


METHOD_COLOURS = {
    "Fit": "tab:red",
    "Random": "tab:gray",
    "NS-cm": "tab:cyan",
    "NS-cl": "tab:olive",
    "NS-cmcl": "tab:blue",
    "NS-simple": "tab:blue",
    "NS-extra": "tab:cyan",
    "PMCNS-simple": "tab:green",
    "PMCNS-extra": "tab:olive",
    "Scal-simple": "tab:purple",
    "Scal-extra": "tab:pink",
}
"""One colour per method in every figure (a method not listed takes the next of the rest)."""
_SPARE = ("tab:orange", "tab:brown", "black", "gold", "navy", "teal")


def method_colour(method: str, methods: Sequence[str]) -> str:
    """The colour of ``method``: its own, or a spare one chosen by its place among the
    unlisted ``methods``, so that a figure's methods never share a colour."""
    if method in METHOD_COLOURS:
        return METHOD_COLOURS[method]
    unlisted = [m for m in methods if m not in METHOD_COLOURS]
    return _SPARE[unlisted.index(method) % len(_SPARE)] if method in unlisted else _SPARE[0]


def fitness_trajectories(groups: Mapping[str, Sequence[Run]], title: str = ""):
    """Every run's best-so-far post-evaluated fitness per generation (thin lines) under its
    method's mean and standard-error band (paper Fig. 2, 6, 11)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    methods = list(groups)
    for method, runs in groups.items():
        colour = method_colour(method, methods)
        curves = best_so_far(runs)
        mean = np.nanmean(curves, axis=0)
        n = np.sum(~np.isnan(curves), axis=0)
        se = np.nanstd(curves, axis=0) / np.sqrt(np.maximum(n, 1))
        x = np.arange(curves.shape[1])
        for curve in curves:
            ax.plot(x, curve, color=colour, linewidth=0.5, alpha=0.35)
        ax.plot(
            x, mean, color=colour, linewidth=1.8, label=f"{method} ({plural(len(runs), 'run')})"
        )
        ax.fill_between(x, mean - se, mean + se, color=colour, alpha=0.2)
    ax.set_xlabel("generation")
    ax.set_ylabel("best so far (post-evaluated fitness)")
    ax.set_title(title or "Fitness trajectories")
    ax.legend(loc="lower right")
    fig.tight_layout()
    return fig


def highest_fitness_boxplot(groups: Mapping[str, Sequence[Run]], title: str = ""):
    """Box plots of each run's highest post-evaluated fitness, per method, with every run a
    point (spread sideways evenly, no randomness)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    data = [highest_fitness(runs) for runs in groups.values()]
    ax.boxplot(data, tick_labels=list(groups), showfliers=False)
    methods = list(groups)
    for i, (method, values) in enumerate(zip(methods, data, strict=True), start=1):
        offsets = np.linspace(-0.15, 0.15, len(values)) if len(values) > 1 else np.zeros(1)
        ax.scatter(
            i + offsets, values, s=14, color=method_colour(method, methods), zorder=3, alpha=0.8
        )
    ax.set_ylabel("highest post-evaluated fitness per run")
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
    peak: float | None = None,
):
    """A 2-D histogram of the explored behaviour space, log-scaled counts (paper Fig. 8). Maps
    drawn with one ``peak`` (the largest count over all of them) share one colour scale."""
    top = float(counts.max()) if peak is None else float(peak)
    values = np.log10(1.0 + counts.T)
    shading = {"cmap": "Greys", "vmin": 0.0, "vmax": max(np.log10(1.0 + top), 1e-9)}
    labels = (xlabel, ylabel, title or "Explored behaviour space", "log10(1 + individuals)")
    return _grid_figure(x_edges, y_edges, values, shading, *labels)


def _grid_figure(
    x_edges: npt.NDArray[np.float64],
    y_edges: npt.NDArray[np.float64],
    values: Any,
    shading: dict[str, Any],
    xlabel: str,
    ylabel: str,
    title: str,
    bar: str,
):
    """A grid of ``values`` (indexed [y, x]) over the edges, with its colour bar."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(4.8, 4.0))
    image = ax.pcolormesh(x_edges, y_edges, values, **shading)
    fig.colorbar(image, ax=ax, label=bar)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    fig.tight_layout()
    return fig


def elite_map(
    grid: npt.NDArray[np.float64],
    title: str = "",
    xlabel: str = "survivors / N",
    ylabel: str = "mean energy / Emax",
):
    """The best fitness found in each cell of a grid over [0, 1]^2 (indexed [x-bin, y-bin];
    empty cells blank), on the fitness scale 0-1 for every method (a MAP-Elites heat map)."""
    edges = np.linspace(0.0, 1.0, grid.shape[0] + 1)
    shading = {"cmap": "viridis", "vmin": 0.0, "vmax": 1.0}
    labels = (xlabel, ylabel, title or "Best fitness per cell", "best fitness in the cell")
    return _grid_figure(edges, edges, np.ma.masked_invalid(grid.T), shading, *labels)


COMPONENTS = {
    "simple": ("survivors", "energy"),
    "extra": ("survivors", "energy", "speed", "distance"),
}
"""Names of the components of b_simple (Eq. 7) and b_extra (Eq. 8), for the map's bars."""
CURVES = {
    "cm": "mean distance to the centre of mass",
    "cl": "number of clusters / N",
    "cmcl": "b_cm, then b_cl",
}
"""What the curves of b_cm, b_cl (Eq. 3-4) and b_cmcl (Eq. 5) show, over the trial."""


def som_map(
    behaviour_map: BehaviourMap,
    shares: npt.NDArray[np.float64],
    title: str = "",
    *,
    behaviour: str = "",
    vmax: float | None = None,
):
    """The Kohonen map as the paper draws it: each neuron a cell with its behaviour vector --
    bars, one per component, for b_simple and b_extra; a curve over the trial for b_cm, b_cl
    and b_cmcl -- on a background shaded by the share of individuals mapped to it (paper
    Fig. 3-5, 9, 12). ``vmax`` fixes the top of the shading scale, so that the maps of several
    methods share one scale; the colour bar gives it."""
    plt = _pyplot()
    from matplotlib import colormaps
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import ListedColormap, Normalize

    rows, cols = behaviour_map.shape
    fig, axes = plt.subplots(
        rows, cols, figsize=(1.4 * cols + 1.2, 1.2 * rows + 0.9), squeeze=False
    )
    norm = Normalize(0.0, max(vmax if vmax is not None else float(shares.max()), 1e-9))
    cmap = ListedColormap(colormaps["Greys"](np.linspace(0.0, 0.75, 256)))  # bars stay visible
    names = COMPONENTS.get(behaviour)
    for r in range(rows):
        for c in range(cols):
            ax = axes[r][c]
            share = shares[r * cols + c]
            ax.set_facecolor(cmap(norm(share)))
            vector = behaviour_map.weights[r, c]
            if vector.size <= 4:  # b_simple, b_extra: one bar per component
                colours = ["tab:blue", "tab:orange", "tab:green", "tab:red"][: vector.size]
                ax.bar(np.arange(vector.size), vector, color=colours, width=0.7)
            else:  # b_cm, b_cl, b_cmcl: the vector over time
                ax.plot(vector, color="tab:blue", linewidth=0.9)
            ax.set_ylim(0.0, 1.0)
            ax.set_xticks([])
            ax.set_yticks([0.0, 1.0] if c == 0 else [])
            ax.tick_params(labelsize=6)
            ax.set_title(f"{share:.1f}%", fontsize=7, pad=1)
    if names:
        handles = [
            plt.Rectangle((0, 0), 1, 1, color=colour)
            for colour in ["tab:blue", "tab:orange", "tab:green", "tab:red"][: len(names)]
        ]
        fig.legend(handles, names, loc="lower center", ncol=len(names), fontsize=7)
    elif behaviour in CURVES:
        fig.text(
            0.5,
            0.01,
            f"each cell: {CURVES[behaviour]} over the trial (0-1)",
            ha="center",
            fontsize=7,
        )
    fig.colorbar(
        ScalarMappable(norm=norm, cmap=cmap),
        ax=axes,
        fraction=0.04,
        label="individuals mapped to the neuron (%)",
    )
    fig.suptitle(title or "Kohonen map of behaviours", fontsize=9)
    return fig


def pvalue_curves(
    curves: Mapping[str, npt.NDArray[np.float64]], title: str = "", alphas=(0.05, 0.01)
):
    """Per-generation Mann-Whitney p-values of the best-so-far fitness for pairs of methods
    (label -> (G,) p-values), on a log scale with the paper's significance levels (§3.3)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for label, p_values in curves.items():
        ax.plot(np.arange(len(p_values)), np.maximum(p_values, 1e-12), label=label)
    for alpha in alphas:  # labelled at the right end, clear of the legend at the lower left
        ax.axhline(alpha, color="grey", linestyle="--", linewidth=0.8)
        ax.text(
            1.0,
            alpha,
            f"p = {alpha:g} ",
            va="bottom",
            ha="right",
            fontsize=7,
            color="grey",
            transform=ax.get_yaxis_transform(),
        )
    ax.set_yscale("log")
    ax.set_xlabel("generation")
    ax.set_ylabel("Mann-Whitney p (best so far, post-evaluated)")
    ax.set_title(title or "Per-generation tests")
    if curves:
        ax.legend(loc="lower left", fontsize=7)
    fig.tight_layout()
    return fig
