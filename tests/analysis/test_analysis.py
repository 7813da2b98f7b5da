"""Analysis functions on synthetic runs with known answers (paper §3.3-3.5, §4.3-4.5)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import mannwhitneyu

from swarmtai.analysis import (
    best_so_far,
    compare_methods,
    complexity_table,
    exploration_histogram,
    highest_fitness,
    load_runs,
    mann_whitney,
    method_label,
    train_map,
)
from swarmtai.errors import SwarmtaiError
from tests.analysis.synthetic import make_run


@pytest.fixture
def runs_dir(tmp_path):
    """Two Fit runs and one NS-simple run of the sharing task."""
    make_run(
        tmp_path / "fit-0",
        best_so_far=[0.1, 0.3, 0.3],
        fitness=[[0.5, 0.7], [0.72, 0.9], [0.1, 0.2]],
        complexity=[[71, 80], [75, 90], [60, 61]],
    )
    make_run(
        tmp_path / "fit-1",
        best_so_far=[0.2, 0.4],
        fitness=[[0.8, 0.1], [0.3, 0.95]],
        complexity=[[85, 70], [72, 100]],
    )
    make_run(
        tmp_path / "ns-0",
        preset="sharing-ns",
        best_so_far=[0.05, 0.5],
        fitness=[[0.1, 0.2], [0.3, 0.4]],
        complexity=[[107, 107], [108, 110]],
    )
    (tmp_path / "empty").mkdir()
    return tmp_path


def test_load_runs_groups_by_method(runs_dir) -> None:
    runs = load_runs(runs_dir)
    assert runs.methods == ["Fit", "NS-simple"]
    assert [r.path.name for r in runs["Fit"]] == ["fit-0", "fit-1"]
    assert runs.task == "sharing"
    with pytest.raises(SwarmtaiError, match="no finished aggregation runs"):
        load_runs(runs_dir, task="aggregation")
    with pytest.raises(SwarmtaiError, match="not a folder"):
        load_runs(runs_dir / "missing")


def test_a_folder_of_both_tasks_needs_a_task(runs_dir) -> None:
    make_run(
        runs_dir / "agg",
        preset="aggregation-fit",
        best_so_far=[0.6],
        fitness=[[0.6]],
        complexity=[[71]],
    )
    with pytest.raises(SwarmtaiError, match=r"several tasks \(aggregation, sharing\); pass task="):
        load_runs(runs_dir)
    assert load_runs(runs_dir, task="aggregation").methods == ["Fit"]
    assert load_runs(runs_dir, task="sharing")["Fit"][0].path.name == "fit-0"


def test_unfinished_runs_are_left_out_unless_asked_for(runs_dir) -> None:
    import tomli_w

    from swarmtai.fileio import tomllib

    config = runs_dir / "fit-1" / "config.toml"
    data = tomllib.loads(config.read_text())
    data["run"]["generations"] = 5  # 2 of 5 generations done
    config.write_text(tomli_w.dumps(data))
    runs = load_runs(runs_dir, task="sharing")
    assert [r.path.name for r in runs["Fit"]] == ["fit-0"]
    assert [r.path.name for r in runs.left_out] == ["fit-1"]
    assert runs.listing().splitlines()[2:] == [  # the notebooks show it: nothing dropped silently
        "| Fit | fit-0 | 0 | 3 | |",
        "| NS-simple | ns-0 | 0 | 2 | |",
        "| Fit | fit-1 | 0 | 2 of 5 | **unfinished: left out** |",
    ]
    everything = load_runs(runs_dir, task="sharing", unfinished=True)
    assert [r.path.name for r in everything["Fit"]] == ["fit-0", "fit-1"]
    assert not everything["Fit"][1].finished


def test_runs_with_different_trials_are_not_mixed(runs_dir) -> None:
    import tomli_w

    from swarmtai.config import build_config

    other = make_run(runs_dir / "short", best_so_far=[0.1], fitness=[[0.1]], complexity=[[71]])
    config = build_config("sharing-fit", ["sim.steps=100", "run.generations=1"])
    (other / "config.toml").write_text(tomli_w.dumps(config.to_dict()))
    with pytest.raises(SwarmtaiError, match="cannot be compared"):
        load_runs(runs_dir)


def test_method_labels() -> None:
    assert method_label({"search": {"mode": "pmcns", "behaviour": "extra"}}) == "PMCNS-extra"
    assert method_label({"search": {"mode": "fitness", "behaviour": "cmcl"}}) == "Fit"
    assert method_label({"search": {"mode": "novelty", "behaviour": "cm"}}) == "NS-cm"


def test_best_so_far_and_highest(runs_dir) -> None:
    fit = load_runs(runs_dir)["Fit"]
    curves = best_so_far(fit)
    assert curves.shape == (2, 3)
    assert curves[0].tolist() == [0.1, 0.3, 0.3]
    assert curves[1, :2].tolist() == [0.2, 0.4]
    assert np.isnan(curves[1, 2])
    assert highest_fitness(fit).tolist() == [0.3, 0.4]


def test_mann_whitney_matches_scipy_and_hand() -> None:
    a, b = [0.1, 0.2, 0.3], [0.4, 0.5, 0.6]
    result = mann_whitney(a, b)
    assert result.statistic == 0.0
    assert result.p_value == pytest.approx(0.1)  # exact: 2 of the C(6,3) = 20 orderings
    rng = np.random.default_rng(0)
    x, y = rng.random(30), rng.random(30) + 0.2
    ref = mannwhitneyu(x, y, alternative="two-sided")
    got = mann_whitney(x, y)
    assert (got.statistic, got.p_value) == (float(ref.statistic), float(ref.pvalue))


def test_compare_methods_pairs(runs_dir) -> None:
    pairs = compare_methods(load_runs(runs_dir).groups)
    assert [(a, b) for a, b, _ in pairs] == [("Fit", "NS-simple")]


def test_complexity_table_by_hand(runs_dir) -> None:
    """Level 0.7: fit-0 has (80, g0), (75, g1), (90, g1) -> 75 at g1; fit-1 has (85, g0) and
    (100, g1) -> 85 at g0. Means: generation 0.5, complexity 80. Level 0.92: only fit-1's
    (100, g1). Level 0.99: nobody."""
    rows = complexity_table(load_runs(runs_dir)["Fit"], [0.7, 0.92, 0.99])
    assert (rows[0].runs_reaching, rows[0].mean_generation, rows[0].mean_complexity) == (
        2,
        0.5,
        80.0,
    )
    assert (rows[1].runs_reaching, rows[1].mean_generation, rows[1].mean_complexity) == (
        1,
        1.0,
        100.0,
    )
    assert rows[2].runs_reaching == 0
    assert np.isnan(rows[2].mean_complexity)


def test_exploration_histogram(tmp_path) -> None:
    simple = np.array(
        [[[0.0, 0.0], [1.0, 1.0], [0.4, 0.95]], [[0.4, 0.96], [0.0, 0.01], [0.99, 0.99]]]
    )
    make_run(
        tmp_path / "r",
        best_so_far=[0.1, 0.2],
        fitness=[[0.1] * 3] * 2,
        complexity=[[71] * 3] * 2,
        behaviour={"simple": simple},
    )
    counts, x_edges, _ = exploration_histogram(load_runs(tmp_path)["Fit"], bins=10)
    assert counts.sum() == 6
    assert counts[0, 0] == 2  # (0, 0) and (0, 0.01)
    assert counts[9, 9] == 2  # (1, 1) on the upper edge, and (0.99, 0.99)
    assert counts[4, 9] == 2
    assert x_edges.tolist() == pytest.approx(np.linspace(0, 1, 11).tolist())


def test_som_shares_sum_to_100_and_separate_clusters() -> None:
    rng = np.random.default_rng(3)
    low = rng.normal(0.2, 0.02, (200, 4))
    high = rng.normal(0.8, 0.02, (300, 4))
    som = train_map({"a": low, "b": high}, shape=(3, 3), iterations=2000, seed=1)
    shares_a, shares_b = som.shares(low), som.shares(high)
    assert shares_a.sum() == pytest.approx(100.0)
    assert shares_b.sum() == pytest.approx(100.0)
    assert set(np.nonzero(shares_a)[0]).isdisjoint(np.nonzero(shares_b)[0])
    again = train_map({"a": low, "b": high}, shape=(3, 3), iterations=2000, seed=1)
    assert np.array_equal(again.weights, som.weights)


def test_the_per_run_table_by_hand(runs_dir) -> None:
    """fit-0's best fitness in evolution is 0.7, 0.9, 0.2: it reaches 0.2, 0.4 and 0.6 in
    generation 0 and 0.8 in generation 1; fit-1's is 0.8, 0.95; ns-0's 0.2, 0.4."""
    from swarmtai.analysis.report_tables import run_rows

    rows = run_rows(load_runs(runs_dir, task="sharing"), "sharing")
    assert rows[0] == [
        "method",
        "seed",
        "run",
        "highest fitness",
        "first generation at 0.2",
        "first generation at 0.4",
        "first generation at 0.6",
        "first generation at 0.8",
    ]
    by_run = {row[2]: row for row in rows[1:]}
    assert by_run["fit-0"] == ["Fit", 0, "fit-0", 0.3, 0, 0, 0, 1]
    assert by_run["fit-1"] == ["Fit", 0, "fit-1", 0.4, 0, 0, 0, 0]
    assert by_run["ns-0"] == ["NS-simple", 0, "ns-0", 0.5, 0, 1, "", ""]


def test_every_method_keeps_its_colour() -> None:
    from swarmtai.analysis.plots import method_colour
    from swarmtai.text import plural

    assert method_colour("Fit", ["Fit", "NS-simple"]) == method_colour("Fit", ["Fit"])
    spare = [method_colour(m, ["Fit", "A", "B"]) for m in ("A", "B")]
    assert len(set(spare)) == 2
    assert method_colour("Fit", ["Fit"]) not in spare
    assert (plural(1, "run"), plural(2, "run")) == ("1 run", "2 runs")


def test_too_few_runs_get_no_test_and_the_report_says_so(runs_dir, tmp_path) -> None:
    """1 NS-simple run against 2 Fit runs: the smallest reachable p is 2 / C(3, 1) = 2/3, so no
    U or p is printed; the per-generation figure is left out with a line saying why; every
    figure has a caption."""
    from swarmtai.analysis.report import write_report
    from swarmtai.analysis.report_tables import task_tables, testable

    assert not testable(2, 1)
    assert not testable(3, 4)  # 2 / C(7, 3) = 0.057
    assert testable(3, 5)  # 2 / C(8, 3) = 0.036
    assert testable(4, 4)  # 2 / 70 = 0.029
    tests = task_tables(load_runs(runs_dir, task="sharing"), "sharing")["mann-whitney"]
    assert tests[0] == [
        "method A",
        "method B",
        "U of method A",
        "p-value",
        "smallest reachable p",
        "note",
    ]
    assert tests[1][:5] == ["NS-simple", "Fit", "", "", pytest.approx(2 / 3)]  # Fit as B
    assert tests[1][5].startswith("too few runs for a test (1 against 2: the smallest reachable")
    out = tmp_path / "rep"
    written = write_report(runs_dir, out)
    assert not (out / "sharing-mann-whitney-generations.png").exists()
    md = (out / "report.md").read_text().splitlines()
    assert "No per-generation tests: no pair of methods has runs enough to reach p < 0.05" in (
        "\n".join(md)
    )
    figures = [i for i, line in enumerate(md) if line.startswith("![")]
    assert len(figures) == sum(p.suffix == ".png" for p in written) > 0
    for i in figures:  # the caption follows its figure, after one blank line
        assert md[i + 1] == ""
        assert md[i + 2].startswith("*")
        assert md[i + 2].endswith("*")
        assert len(md[i + 2]) > 40


def test_tests_with_runs_enough_name_whose_u_they_report(tmp_path) -> None:
    """4 NS-simple runs (highest 0.5-0.8) against 4 Fit runs (0.1-0.4): Fit is method B, as in
    the paper's claim and paper-comparison.md, so the U is NS-simple's, 16 (Fit's would be 0);
    the exact two-sided p is 2/70."""
    from swarmtai.analysis.report_tables import task_tables

    for i in range(4):
        make_run(
            tmp_path / f"fit-{i}",
            best_so_far=[0.1 * (i + 1)],
            fitness=[[0.1, 0.2]],
            complexity=[[70, 71]],
        )
        make_run(
            tmp_path / f"ns-{i}",
            preset="sharing-ns",
            best_so_far=[0.5 + 0.1 * i],
            fitness=[[0.1, 0.2]],
            complexity=[[70, 71]],
        )
    tables = task_tables(load_runs(tmp_path, task="sharing"), "sharing")
    row = tables["mann-whitney"][1]
    assert row[:3] == ["NS-simple", "Fit", 16.0]
    assert row[3] == pytest.approx(2 / 70)
    assert row[4] == pytest.approx(2 / 70)  # the design's best: this is it
    assert row[5] == ""


def test_exploration_maps_share_one_colour_scale() -> None:
    from swarmtai.analysis.plots import exploration_map

    edges = np.linspace(0.0, 1.0, 3)
    small, large = np.array([[1.0, 0.0], [0.0, 0.0]]), np.array([[99.0, 0.0], [0.0, 0.0]])
    scales = [
        exploration_map(c, edges, edges, peak=99.0).axes[0].collections[0].norm.vmax
        for c in (small, large)
    ]
    assert scales == [pytest.approx(2.0)] * 2  # log10(1 + 99), whatever each map's own peak
    alone = exploration_map(small, edges, edges).axes[0].collections[0].norm.vmax
    assert alone == pytest.approx(np.log10(2.0))


def test_the_significance_labels_stand_clear_of_the_legend() -> None:
    from swarmtai.analysis.plots import pvalue_curves

    fig = pvalue_curves({"A vs B": np.array([0.5, 0.001])})
    labels = [t for t in fig.axes[0].texts if t.get_text().startswith("p = ")]
    assert [t.get_text().strip() for t in labels] == ["p = 0.05", "p = 0.01"]
    assert all(t.get_position()[0] == 1.0 and t.get_ha() == "right" for t in labels)
    assert fig.axes[0].get_legend()._loc == 3  # lower left, the labels at the right end


def test_the_map_is_trained_on_every_row_of_every_method() -> None:
    """A pooled set whose first 5000 rows (method a, near (0, 0)) differ from the rest (method
    b, near (1, 1)): the map must hold neurons near both. MiniSom's train_random would visit only
    rows 0..4999 (arange(5000) % len(data)), i.e. method a alone."""
    rng = np.random.default_rng(0)
    a = rng.normal(0.0, 0.02, (5000, 2))
    b = rng.normal(1.0, 0.02, (20000, 2))
    som = train_map({"a": a, "b": b}, shape=(3, 3), iterations=5000, seed=0)
    flat = som.weights.reshape(-1, 2)
    assert np.linalg.norm(flat - [0.0, 0.0], axis=1).min() < 0.1
    assert np.linalg.norm(flat - [1.0, 1.0], axis=1).min() < 0.1
    assert not np.any((som.shares(a) > 0) & (som.shares(b) > 0))  # each in regions of its own
    from swarmtai.analysis.som import training_order

    order = training_order([5000, 20000], 40000, seed=3)
    assert order.min() >= 0
    assert order.max() < 25000
    assert abs((order < 5000).mean() - 0.5) < 0.01  # each method drawn half the time
    # about 20000 draws of b's 20000 rows: 20000 (1 - 1/e) = 12642 distinct expected, from
    # every part of it (rows 5000..24999 of the pooled set)
    drawn_b = np.unique(order[order >= 5000])
    assert 12300 < len(drawn_b) < 13000
    assert drawn_b.min() < 5010
    assert drawn_b.max() > 24990
    assert np.array_equal(order, training_order([5000, 20000], 40000, seed=3))  # seeded
    assert set(np.unique(training_order([0, 3], 100, seed=1))) == {0, 1, 2}  # empty method skipped
