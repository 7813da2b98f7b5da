"""Quality-diversity measures from the population files (swarmtai/analysis/quality.py): a grid
of best fitness per cell, QD-score and coverage by hand, pooling, and the report's table and
heat maps."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from swarmtai.analysis.quality import (
    QualityDiversity,
    best_per_cell,
    cell_index,
    method_measures,
    pooled_grid,
)
from swarmtai.runs import load_run
from tests.analysis.synthetic import make_run


def test_cells_and_the_best_of_each() -> None:
    """bins 2: (0.1, 0.1) and (0.4, 0.2) share cell (0, 0), the fitter 0.7 kept; (1.0, 0.9)
    lies on the upper edge: cell (1, 1); (0.6, 0.3) cell (1, 0)."""
    points = np.array([[0.1, 0.1], [0.4, 0.2], [1.0, 0.9], [0.6, 0.3]])
    assert cell_index(points, 2).tolist() == [[0, 0], [0, 0], [1, 1], [1, 0]]
    grid = best_per_cell(points, np.array([0.3, 0.7, 0.2, 0.05]), 2)
    assert np.isnan(grid[0, 1])
    assert grid[[0, 1, 1], [0, 0, 1]].tolist() == [0.7, 0.05, 0.2]
    qd = QualityDiversity.of(grid)
    assert qd.qd_score == pytest.approx(0.95)
    assert qd.coverage == 0.75


def test_pooling_keeps_each_cells_best() -> None:
    a = np.array([[0.2, np.nan], [np.nan, np.nan]])
    b = np.array([[0.1, 0.4], [np.nan, np.nan]])
    pooled = pooled_grid([a, b])
    assert pooled[0].tolist() == [0.2, 0.4]
    assert np.isnan(pooled[1]).all()
    assert QualityDiversity.of(pooled).coverage == 0.5


def test_a_runs_measures_count_every_individual_of_every_generation(tmp_path: Path) -> None:
    """Two generations of two individuals: b_simple (0.05, 0.05) fit 0.1, (0.95, 0.95) fit 0.9;
    then (0.05, 0.07) fit 0.3 (the same cell, fitter) and (0.55, 0.15) fit 0.5. Cells (0, 0) 0.3,
    (9, 9) 0.9, (5, 1) 0.5: QD-score 1.7, coverage 3 / 100."""
    simple = np.array([[[0.05, 0.05], [0.95, 0.95]], [[0.05, 0.07], [0.55, 0.15]]])
    make_run(
        tmp_path / "r",
        best_so_far=[0.9, 0.9],
        fitness=[[0.1, 0.9], [0.3, 0.5]],
        complexity=[[1, 1], [1, 1]],
        behaviour={"simple": simple},
    )
    measures, grid = method_measures([load_run(tmp_path / "r")], "simple")
    assert measures[0].qd_score == pytest.approx(1.7)
    assert measures[0].coverage == 0.03
    assert grid[0, 0] == 0.3
    assert grid[5, 1] == 0.5


def test_the_report_holds_the_qd_table_and_a_heat_map_per_method(tmp_path: Path) -> None:
    from swarmtai.analysis.report import write_report

    rng = np.random.default_rng(0)
    for method, seed in (("fitness", 0), ("fitness", 1), ("novelty", 0), ("novelty", 1)):
        spread = 0.2 if method == "fitness" else 1.0  # novelty reaches more cells
        simple = rng.random((3, 6, 2)) * spread
        make_run(
            tmp_path / "runs" / f"{method}-{seed}",
            mode=method,
            best_so_far=[0.1, 0.2, 0.3],
            fitness=rng.random((3, 6)).tolist(),
            complexity=[[1] * 6] * 3,
            behaviour={"simple": simple},
        )
    out = tmp_path / "report"
    write_report(tmp_path / "runs", out)
    names = {p.name for p in out.iterdir()}
    assert {"sharing-elites-Fit.png", "sharing-elites-NS-simple.png", "sharing-qd.csv"} <= names
    rows = [line.split(",") for line in (out / "sharing-qd.csv").read_text().splitlines()]
    assert rows[0][:4] == ["method", "runs", "QD-score (median)", "coverage (median)"]
    coverage = {row[0]: float(row[3]) for row in rows[1:]}
    assert coverage["NS-simple"] > coverage["Fit"]
    assert coverage["Fit"] <= 0.04  # at most the 2 x 2 cells below 0.2
    assert "Quality diversity over b_simple" in (out / "report.md").read_text()
