"""The variants study's claims (swarmtai/analysis/variants.toml): the kinds it adds -- a share
of runs compared by Fisher's exact test, and QD-score or coverage compared per run -- on
synthetic runs whose answers are known, and the study's labels and claims file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from swarmtai.analysis.claim_tests import check_claim
from swarmtai.analysis.collection import load_runs
from swarmtai.analysis.paper import PAPER, PaperClaim, load_paper
from swarmtai.analysis.share_claims import fisher_power
from swarmtai.reproduce import STUDIES
from tests.analysis.synthetic import make_run


def _runs(tmp_path: Path, method: str, highest: list[float], spread: float = 1.0) -> None:
    rng = np.random.default_rng(len(highest))
    for seed, top in enumerate(highest):
        make_run(
            tmp_path / f"{method}-{seed}",
            mode=method,
            best_so_far=[top / 2, top],
            fitness=[[0.1] * 4, [top] * 4],
            complexity=[[1] * 4] * 2,
            behaviour={"simple": rng.random((2, 4, 2)) * spread},
        )


def test_more_often_holds_is_contradicted_or_is_inconclusive(tmp_path: Path) -> None:
    _runs(tmp_path / "a", "fitness", [0.9] * 8)  # every run at >= 0.54
    _runs(tmp_path / "a", "novelty", [0.1] * 8)  # none
    runs = load_runs(tmp_path / "a", task="sharing")
    claim = PaperClaim(
        "x", "sharing", "s", "t", "more_often", ("Fit", "NS-simple"), 0.05, threshold=0.54
    )
    check = check_claim(claim, runs)
    assert check.verdict == "holds"
    assert check.ours == "Fit: 8 of 8 runs at >= 0.54; NS-simple: 0 of 8"
    assert check.p_value == pytest.approx(1 / 12870)  # 1 / C(16, 8)
    reverse = check_claim(
        PaperClaim(
            "y", "sharing", "s", "t", "more_often", ("NS-simple", "Fit"), 0.05, threshold=0.54
        ),
        runs,
    )
    assert reverse.verdict == "contradicted"
    _runs(tmp_path / "b", "fitness", [0.9, 0.1, 0.1])
    _runs(tmp_path / "b", "novelty", [0.1, 0.1, 0.9])
    even = check_claim(claim, load_runs(tmp_path / "b", task="sharing"))
    assert even.verdict == "inconclusive"
    assert "underpowered" in even.why


def test_fisher_power_by_hand() -> None:
    """One run each, shares 1 and 0: the only rejecting outcome (1 of 1 vs 0 of 1) has
    p = 1/2, never below 0.05: power 0. Ten against ten, 1.0 against 0.0: certain."""
    assert fisher_power(1.0, 0.0, 1, 1, 0.05) == 0.0
    assert fisher_power(1.0, 0.0, 10, 10, 0.05) == pytest.approx(1.0)


def test_coverage_is_compared_per_run(tmp_path: Path) -> None:
    _runs(tmp_path, "fitness", [0.5] * 6, spread=0.15)  # behaviours in one or two cells
    _runs(tmp_path, "novelty", [0.5] * 6, spread=1.0)  # spread over the grid
    runs = load_runs(tmp_path, task="sharing")
    claim = PaperClaim(
        "c", "sharing", "s", "t", "greater", ("NS-simple", "Fit"), 0.05, quantity="coverage"
    )
    check = check_claim(claim, runs)
    assert check.verdict == "holds"
    assert check.ours.startswith("coverage: NS-simple")
    flipped = PaperClaim(
        "d", "sharing", "s", "t", "greater", ("Fit", "NS-simple"), 0.05, quantity="coverage"
    )
    assert check_claim(flipped, runs).verdict == "contradicted"


def test_the_variants_study_and_its_claims_file() -> None:
    from swarmtai.analysis.collection import method_label
    from swarmtai.config import build_config

    study = STUDIES["variants"]
    assert study.claims == "variants"
    labels = [method_label(build_config(p).to_dict()) for p in study.presets]
    assert labels == [
        "Fit",
        "NS-simple",
        "PMCNS-simple",
        "MCNS-simple",
        "NSGA-simple",
        "NSLC-simple",
        "ME-simple",
    ]
    claims = load_paper(PAPER.with_name("variants.toml")).claims
    assert {m for c in claims for m in c.methods} <= set(labels)
    assert [c.kind for c in claims] == ["greater", "more_often", "greater", "greater", "greater"]
    assert [c.quantity for c in claims][2:] == ["coverage", "coverage", "qd_score"]


def test_an_unknown_quantity_is_refused(tmp_path: Path) -> None:
    from swarmtai.errors import SwarmtaiError

    bad = tmp_path / "bad.toml"
    bad.write_text(
        '[[claim]]\nid = "z"\ntask = "sharing"\nsource = "s"\ntext = "t"\nkind = "greater"\n'
        'methods = ["A", "B"]\nalpha = 0.05\nquantity = "beauty"\n'
    )
    with pytest.raises(SwarmtaiError, match="quantity 'beauty'"):
        load_paper(bad)


def test_the_variants_study_runs_end_to_end_at_a_tiny_size(tmp_path: Path) -> None:
    """Every method of the study, one tiny run each, through reproduce: the report's QD table
    and heat maps for all seven, and variants-comparison.md with every claim (not testable:
    one run each)."""
    from dataclasses import replace

    from swarmtai.reproduce import reproduce

    tiny = ("run.generations=2", "neat.population=12", "run.trials=2", "run.post_trials=2")
    study = replace(STUDIES["variants"], seeds=1, overrides=(*tiny, "sim.steps=150"))
    result = reproduce(study, tmp_path / "out", command="test")
    report = tmp_path / "out" / "report"
    rows = (report / "sharing-qd.csv").read_text().splitlines()
    assert sorted(r.split(",")[0] for r in rows[1:]) == [
        "Fit",
        "MCNS-simple",
        "ME-simple",
        "NS-simple",
        "NSGA-simple",
        "NSLC-simple",
        "PMCNS-simple",
    ]
    assert (report / "sharing-elites-ME-simple.png").stat().st_size > 1000
    comparison = (report / "variants-comparison.md").read_text()
    assert comparison.startswith("# Beyond the paper")
    assert "MCNS-simple reaches 0.54 in more runs than NS-simple" in comparison
    assert result["verdicts"]["claims"]["not testable"] == 5
