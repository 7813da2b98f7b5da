"""Tables 2-3 in both readings, by hand on constructed runs (swarmtai.analysis.complexity):
among each generation's best individual, among all individuals, and our first-reach column."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from swarmtai.analysis.collection import load_runs
from swarmtai.analysis.complexity import complexity_table, first_reach_per_run
from swarmtai.analysis.report_tables import task_tables
from tests.analysis.synthetic import make_run

LEVELS = [0.2, 0.4, 0.6, 0.8]


@pytest.fixture
def two_runs(tmp_path: Path) -> Path:
    """Run A, (fitness, complexity) per individual; the generation's best in brackets:
    g0 (0.25, 120) [(0.30, 110)] (0.10, 100); g1 [(0.45, 130)] (0.21, 105) (0.20, 108);
    g2 (0.50, 125) (0.42, 115) [(0.61, 140)].
    Run B: g0 [(0.10, 90)] x3; g1 [(0.20, 100)] (0.15, 95) (0.05, 80);
    g2 [(0.40, 120)] (0.10, 85) (0.10, 85)."""
    make_run(
        tmp_path / "a",
        best_so_far=[0.3, 0.45, 0.61],
        fitness=[[0.25, 0.30, 0.10], [0.45, 0.21, 0.20], [0.50, 0.42, 0.61]],
        complexity=[[120, 110, 100], [130, 105, 108], [125, 115, 140]],
    )
    make_run(
        tmp_path / "b",
        best_so_far=[0.1, 0.2, 0.4],
        fitness=[[0.10, 0.10, 0.10], [0.20, 0.15, 0.05], [0.40, 0.10, 0.10]],
        complexity=[[90, 90, 90], [100, 95, 80], [120, 85, 85]],
    )
    return tmp_path


def rows(runs_dir: Path, reading: str) -> list[tuple[int, float, float, float]]:
    table = complexity_table(load_runs(runs_dir)["Fit"], LEVELS, reading)
    return [
        (r.runs_reaching, r.mean_generation, r.mean_complexity, r.mean_first_reach) for r in table
    ]


def test_over_each_generations_best(two_runs: Path) -> None:
    """Level 0.2: A's bests reaching it are 110 (g0), 130 (g1), 140 (g2) -> 110 at g0; B's
    100 (g1), 120 (g2) -> 100 at g1: generation 0.5, complexity 105. Level 0.4: A 130 at g1, B
    120 at g2 -> 1.5, 125. Level 0.6: A alone, 140 at g2. Level 0.8: nobody."""
    got = rows(two_runs, "best")
    assert got[:3] == [(2, 0.5, 105.0, 0.5), (2, 1.5, 125.0, 1.5), (1, 2.0, 140.0, 2.0)]
    assert got[3][0] == 0
    assert all(np.isnan(v) for v in got[3][1:])


def test_over_all_individuals(two_runs: Path) -> None:
    """Level 0.2: A's least complex reaching it is 105 (g1: fitness 0.21, not the generation's
    best), B's 100 (g1) -> generation 1, complexity 102.5. Level 0.4: A 115 (g2: 0.42), B 120
    (g2) -> 2, 117.5. Level 0.6: 140 at g2. The first-reach column is the same in both."""
    got = rows(two_runs, "all")
    assert got[:3] == [(2, 1.0, 102.5, 0.5), (2, 2.0, 117.5, 1.5), (1, 2.0, 140.0, 2.0)]


def test_first_reach_is_the_first_generation_whose_best_reaches_the_level(two_runs: Path) -> None:
    """A's bests 0.30, 0.45, 0.61 first reach 0.2 / 0.4 / 0.6 at 0 / 1 / 2; B's 0.1, 0.2, 0.4
    at 1 / 2 / never."""
    firsts = first_reach_per_run(load_runs(two_runs)["Fit"], LEVELS)
    assert sorted(firsts[0.2]) == [0, 1]
    assert sorted(firsts[0.4]) == [1, 2]
    assert firsts[0.6] == [2]
    assert firsts[0.8] == []


def test_the_report_shows_both_readings_with_the_first_reach_as_ours(two_runs: Path) -> None:
    tables = task_tables(load_runs(two_runs), "sharing")
    best, everyone = tables["complexity"], tables["complexity-all"]
    assert best[0] == [
        "fitness level",
        "Fit runs",
        "Fit generation",
        "Fit complexity",
        "Fit first reach (ours)",
    ]
    assert best[1] == [0.2, 2, 0.5, 105.0, 0.5]  # Table 3's levels start at 0.2
    assert everyone[0] == ["fitness level", "Fit runs", "Fit generation", "Fit complexity"]
    assert everyone[1] == [0.2, 2, 1.0, 102.5]
    assert tables["complexity-tests"][0][0] == "reading"  # its tests in both readings
