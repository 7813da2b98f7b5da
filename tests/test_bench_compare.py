"""``swarmtai bench compare`` (swarmtai.bench_compare): the paired medians by hand on made-up
timings, a checkout that is not one refused in one line, and a real comparison of this tree with
itself through each one's ``bench sim --json``."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pytest

from swarmtai.bench_compare import BenchSize, bench_args, compare, rates_of
from swarmtai.errors import SwarmtaiError

ROOT = Path(__file__).resolve().parents[1]


def test_paired_medians_by_hand(tmp_path: Path) -> None:
    """Rounds of A: 100, 200, 400; of B: 150, 100, 400 (random), B's ratios 1.5, 0.5, 1.0:
    median rates 200 and 150, median ratio 1.0 (not 150 / 200)."""
    a, b = tmp_path / "a", tmp_path / "b"
    for root in (a, b):
        (root / "swarmtai").mkdir(parents=True)
        (root / "swarmtai" / "__init__.py").write_text("")
    timings = {a: iter([100.0, 200.0, 400.0]), b: iter([150.0, 100.0, 400.0])}
    calls: list[tuple[Path, tuple[str, ...]]] = []

    def run(root: Path, args: Sequence[str]) -> dict[str, Any]:
        calls.append((root, tuple(args)))
        rate = next(timings[root])
        return {
            "sharing": {"taichi_robot_steps_per_s": rate, "moving_taichi_robot_steps_per_s": 1.0}
        }

    rows = compare([a, b], BenchSize(steps=200), tasks=["sharing"], rounds=3, run=run)
    assert [c[0] for c in calls] == [a, b, a, b, a, b]  # in turn, round after round
    assert calls[0][1] == tuple(bench_args(BenchSize(steps=200), "sharing"))
    by = {r.population: r for r in rows}
    assert sorted(by) == ["moving", "random"]
    assert by["random"].rates == (200.0, 150.0)
    assert by["random"].ratios == (1.0,)
    assert by["moving"].ratios == (1.0,)


def test_rates_are_read_from_every_population_key() -> None:
    result = {
        "aggregation": {
            "taichi_robot_steps_per_s": 2.0,
            "evolved_taichi_robot_steps_per_s": 3,
            "ratio": 9.0,
        }
    }
    assert rates_of(result, "aggregation") == {"random": 2.0, "evolved": 3.0}
    with pytest.raises(SwarmtaiError, match="no sharing timings"):
        rates_of(result, "sharing")


def test_a_folder_that_is_not_a_checkout_is_one_line(tmp_path: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "swarmtai", "bench", "compare", str(ROOT), str(tmp_path)],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2
    assert (
        done.stderr == f"error: {tmp_path} is not a swarmtai checkout (no swarmtai/__init__.py)\n"
    )


def test_this_tree_against_itself() -> None:
    """Both checkouts are this tree: each timing is a real ``bench sim`` of its own process, so
    the ratio is the machine's noise around 1 (positive, finite), for both populations."""
    size = BenchSize(genomes=2, trials=1, steps=50)
    rows = compare([ROOT, ROOT], size, tasks=["aggregation"], rounds=1)
    assert [r.population for r in rows] == ["moving", "random"]
    for row in rows:
        assert row.task == "aggregation"
        assert len(row.rates) == 2
        assert all(r > 0 for r in row.rates)
        assert row.ratios == (row.rates[1] / row.rates[0],)
