"""Short representations for notebooks: a run, a run set and a genome show in one line with
counts (a run's records, a set's runs and a genome's genes are in their attributes)."""

from __future__ import annotations

from pathlib import Path

from swarmtai.analysis.collection import load_runs
from swarmtai.runs import load_run
from tests.analysis.synthetic import make_run
from tests.genomes import always_stop


def test_a_run_and_a_run_set_in_one_line(tmp_path: Path) -> None:
    for seed in (0, 1):
        make_run(
            tmp_path / f"sharing-fit-s{seed}",
            best_so_far=[0.1] * 50,
            fitness=[[0.1, 0.2]] * 50,
            complexity=[[107, 108]] * 50,
        )
    run = load_run(tmp_path / "sharing-fit-s0")
    assert (
        repr(run)
        == f"Run({str(tmp_path / 'sharing-fit-s0')!r}, sharing-fit seed 0, 50 generations finished)"
    )
    table = run._repr_html_()
    assert "<tr><th>generations</th><td>50 of 50</td></tr>" in table
    assert "<tr><th>best so far</th><td>0.1000</td></tr>" in table
    assert "<tr><th>layout</th><td>loose</td></tr>" in table
    assert len(table) < 1000
    runs = load_runs(tmp_path)
    assert repr(runs) == "RunSet(Fit 2)"
    html = runs._repr_html_()
    assert "<td>Fit</td><td>2</td><td>0, 0</td><td>50</td>" in html  # make_run keeps seed 0
    assert len(repr(runs)) < 100
    assert len(html) < 1000


def test_a_genome_in_one_line() -> None:
    genome = always_stop(26)
    assert repr(genome) == (
        "Genome(26 inputs, 3 outputs, 29 nodes, 0 connections (0 enabled), complexity 29)"
    )
