"""The paper's numbers as data (paper.toml) and the comparison of runs against them, on
constructed runs whose verdicts are known by hand."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import mannwhitneyu

from swarmtai.analysis import load_runs
from swarmtai.analysis.checks import (
    CONTRADICTED,
    HOLDS,
    INCONCLUSIVE,
    UNTESTABLE,
    VERDICTS,
    check_table,
    check_value,
)
from swarmtai.analysis.claim_tests import check_claim
from swarmtai.analysis.comparison import compare, comparison_markdown, table_notes
from swarmtai.analysis.paper import PAPER, load_paper
from swarmtai.errors import SwarmtaiError
from tests.analysis.synthetic import make_run


def test_paper_toml_loads_and_every_entry_has_a_source() -> None:
    paper = load_paper()
    assert [v.id for v in paper.values] == [
        "aggregation-random-initial-best",
        "aggregation-random-initial-best-post",  # the same 0.55, post-evaluated (§3.3)
        "sharing-random-initial-survivors",
    ]
    assert [t.id for t in paper.tables] == [
        "table-1",
        "table-2",
        "table-2-all",
        "table-3",
        "table-3-all",
    ]
    readings = {t.id: t.reading for t in paper.tables}
    assert (readings["table-3"], readings["table-3-all"]) == ("best", "all")
    for table in paper.tables[1:]:  # the complexity tables need the paper's whole design
        assert {"run.generations", "run.post_trials"} <= set(table.requires)
    assert len(paper.claims) >= 20
    for entry in paper.entries:
        assert entry.source.startswith(("§", "Table")), entry.id
        assert entry.text
        assert entry.task in ("aggregation", "sharing")
    # Table 3 as published
    table_3 = next(t for t in paper.tables if t.id == "table-3")
    assert table_3.rows[-1] == (0.90, 268, 239, 145.70, 133.90)
    claims = {c.id: c for c in paper.claims}
    assert claims["sharing-ns-simple-above-fit"].methods == ("NS-simple", "Fit")
    assert claims["sharing-ns-simple-above-fit"].alpha == 0.01
    assert claims["aggregation-ns-cmcl-early"].first == 5
    assert claims["aggregation-ns-cmcl-early"].last == 40


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda s: s.replace('source = "§3.3"\n', "", 1), "lacks source"),
        (lambda s: s.replace('kind = "below"', 'kind = "sideways"'), "unknown kind"),
        (lambda s: s.replace("threshold = 0.2\n", "", 1), "needs 1 methods and threshold"),
        (lambda s: s.replace('measure = "initial_best_fitness"', 'measure = "x"'), "unknown"),
        (lambda s: s.replace('kind = "below"', 'kind = "below"\nsurprise = 1'), "surprise"),
        (lambda s: s + "\n[[value]\n", "cannot read"),
    ],
)
def test_a_broken_paper_toml_is_one_error(tmp_path: Path, edit, message: str) -> None:
    path = tmp_path / "paper.toml"
    path.write_text(edit(PAPER.read_text(encoding="utf-8")), encoding="utf-8")
    with pytest.raises(SwarmtaiError, match=message):
        load_paper(path)


def _sharing_runs(root: Path, preset: str, highest: list[float], **kwargs) -> None:
    for i, h in enumerate(highest):
        make_run(
            root / f"{preset}-s{i}",
            preset=preset,
            best_so_far=[h / 2, h],
            fitness=kwargs.get("fitness", [[0.1, 0.25], [0.3, 0.15]]),
            complexity=kwargs.get("complexity", [[107, 110], [112, 108]]),
            behaviour=kwargs.get("behaviour"),
        )


@pytest.fixture
def study(tmp_path: Path):
    """Five Fit runs far below five NS-simple runs; five PMCNS runs like Fit; one Random run
    above 0.2. In generation 0, one of Fit's two genomes per run has a survivor."""
    survivors = {"simple": np.array([[[0.2, 0.5], [0.0, 0.4]], [[0.0, 0.5], [0.0, 0.5]]])}
    _sharing_runs(tmp_path, "sharing-fit", [0.10, 0.11, 0.12, 0.13, 0.14], behaviour=survivors)
    _sharing_runs(
        tmp_path,
        "sharing-ns",
        [0.80, 0.81, 0.82, 0.83, 0.84],
        complexity=[[107, 120], [125, 121]],
    )
    _sharing_runs(tmp_path, "sharing-pmcns", [0.10, 0.115, 0.12, 0.135, 0.14])
    _sharing_runs(tmp_path, "sharing-random", [0.3])
    return load_runs(tmp_path, task="sharing")


def _claim(claim_id: str):
    return next(c for c in load_paper().claims if c.id == claim_id)


def test_a_claim_that_holds(study) -> None:
    check = check_claim(_claim("sharing-ns-simple-above-fit"), study)
    assert check.verdict == HOLDS
    # complete separation of 5 and 5 runs: the exact two-sided p is 2 / C(10, 5) = 2 / 252
    assert check.p_value == pytest.approx(2 / 252)
    assert "NS-simple median 0.820 (5 runs)" in check.ours
    assert "Fit median 0.120 (5 runs)" in check.ours


def test_claims_the_data_contradict(study) -> None:
    like = check_claim(_claim("pmcns-simple-like-ns-simple"), study)
    assert like.verdict == CONTRADICTED  # p = 2/252 < 0.05: a difference the paper did not see
    assert like.p_value == pytest.approx(2 / 252)
    low = check_claim(_claim("sharing-random-low"), study)  # "very low" at the paper's size
    assert low.verdict == UNTESTABLE
    assert low.ours.startswith("run.generations = 2, the paper's is 400")
    low = check_claim(dataclasses.replace(_claim("sharing-random-low"), requires={}), study)
    assert low.verdict == CONTRADICTED
    assert low.ours == "highest of 1 Random runs: 0.300"


def test_no_effect_in_a_small_study_is_inconclusive(study) -> None:
    """PMCNS is not above Fit here (equal medians), but 5 runs against 5 have about 14 % power
    to reach p < 0.01 if the paper's effect is true: that cannot contradict the paper."""
    check = check_claim(_claim("pmcns-simple-above-fit"), study)
    assert check.verdict == INCONCLUSIVE
    assert check.why.startswith("underpowered")
    assert check.power is not None
    assert check.power < 0.3
    assert check.smallest_p == pytest.approx(2 / 252)


def test_claims_that_cannot_be_tested(study) -> None:
    missing = check_claim(_claim("sharing-ns-simple-above-ns-extra"), study)
    assert missing.verdict == UNTESTABLE
    assert missing.ours == "no NS-extra runs of sharing"
    assert missing.p_value is None
    other_task = check_claim(_claim("aggregation-fit-vs-ns-cmcl"), None)
    assert other_task.verdict == UNTESTABLE


def test_share_of_runs_is_a_binomial_test(study) -> None:
    from scipy.stats import binomtest

    claim = _claim("sharing-fit-viable")
    assert set(claim.requires) == {
        "run.generations",
        "neat.population",
        "run.trials",
        "run.post_trials",
    }
    short = check_claim(claim, study)  # a share at an absolute level needs the paper's size
    assert short.verdict == UNTESTABLE
    assert short.ours.startswith("run.generations = 2, the paper's is 400")
    anywhere = dataclasses.replace(claim, requires={})
    check = check_claim(anywhere, study)  # 0 of 5 Fit runs >= 0.18
    assert check.ours == "0 of 5 runs (0%)"
    assert check.p_value == pytest.approx(binomtest(0, 5, 0.6667).pvalue)
    assert check.verdict == CONTRADICTED  # p = (1/3)^5 = 0.0041 < 0.05: not the paper's 20 of 30
    assert check.interval == pytest.approx((0.0, 0.522), abs=1e-3)  # exact: (0, 1 - 0.05 ** (1/5))
    consistent = dataclasses.replace(_claim("sharing-ns-simple-consistent"), requires={})
    ns = check_claim(consistent, study)  # 5 of 5 NS-simple runs >= 0.8 (0.80-0.84)
    assert ns.ours == "5 of 5 runs (100%)"
    assert ns.p_value == pytest.approx(binomtest(5, 5, 0.9667).pvalue)
    assert ns.verdict == INCONCLUSIVE  # 5 runs cannot tell 97 % from a share far below


def test_numbers_and_table_cells(study) -> None:
    paper = load_paper()
    # ~1 % with a survivor; ours pools all 16 runs' generation 0: 5 of Fit's 10 genomes and
    # all 22 others (the synthetic default behaviour has survivors 0.5)
    values = {v.id: v for v in paper.values}
    share = check_value(values["sharing-random-initial-survivors"], study)
    assert share.verdict == CONTRADICTED
    assert share.ours == "0.8438 (27 of 32 genomes)"
    agg = check_value(values["aggregation-random-initial-best"], None)  # no aggregation runs
    assert agg.verdict == UNTESTABLE
    assert agg.ours == "no runs of aggregation"
    table_3 = next(t for t in paper.tables if t.id == "table-3")
    short = check_table(table_3, study)  # 2 generations, not the paper's 400
    assert {c.verdict for c in short} == {UNTESTABLE}
    table_3 = dataclasses.replace(table_3, requires={})
    cells = {c.cell[1:]: c for c in check_table(table_3, study) if c.cell}
    # Fit: each generation's best is (0.25, 110) in generation 0 and (0.3, 112) in 1, so the
    # least complex best >= 0.2 is generation 0's 110 in every run
    assert cells[("0.2", "complexity Fit")].ours.startswith("110 (5 of 5 runs reached 0.2)")
    assert cells[("0.2", "complexity Fit")].verdict == HOLDS  # |110 - 114.9| <= 6
    assert cells[("0.2", "generation Fit")].verdict == CONTRADICTED  # 0 vs 65, tolerance 40
    assert cells[("0.2", "complexity NS-simple")].ours.startswith("120 ")
    assert cells[("0.2", "complexity NS-simple")].verdict == CONTRADICTED  # |120 - 110.5| > 6
    assert cells[("0.4", "complexity Fit")].verdict == UNTESTABLE  # no run reached 0.4
    assert cells[("0.4", "complexity Fit")].ours == "no Fit run reached 0.4"  # whose runs


def test_the_comparison_says_what_holds(study) -> None:
    paper = load_paper()
    paper = dataclasses.replace(  # the tables at any size, to render their cells
        paper, tables=tuple(dataclasses.replace(t, requires={}) for t in paper.tables)
    )
    checks = compare(paper, {"sharing": study})
    text = comparison_markdown(checks, ["Study `test`."], table_notes(paper))
    assert text.startswith("# Our study beside the paper\n\nStudy `test`.")
    assert "| claims | " in text
    assert "| NS-simple reaches significantly higher fitness than Fit | §4.3, Fig. 6 |" in text
    # generation tolerance 40: 0 vs 65 differs, 0 vs 21 agrees; complexity tolerance 6
    assert (
        "| 0.2 | 65 / 0 (differs) | 21 / 0 (agrees) | 114.9 / 110 (agrees) | "
        "110.5 / 120 (differs) |" in text
    )
    counts = [sum(c.verdict == v for c in checks["claims"]) for v in VERDICTS]
    assert f"| claims | {' | '.join(str(k) for k in counts)} |" in text
    assert "| holds | contradicted | inconclusive | not testable |" in text
    assert "How to read the verdicts." in text
    assert compare(paper, {"sharing": study}) == checks  # seeded: the same every time


def _aggregation_runs(root: Path, preset: str, seeds: int, **kwargs) -> None:
    for i in range(seeds):
        make_run(root / f"{preset}-s{i}", preset=preset, **kwargs)


def test_claims_over_generations_levels_and_map_regions(tmp_path: Path) -> None:
    rng = np.random.default_rng(0)
    gens = 41  # generations 0..40, the window of §3.3's claim
    fit_cm = {"cm": np.full((gens, 4, 50), 0.2) + rng.normal(0, 0.001, (gens, 4, 50))}
    _aggregation_runs(
        tmp_path,
        "aggregation-fit",
        6,
        best_so_far=[0.5] * gens,
        fitness=[[0.9, 0.95, 0.5, 0.5]] * gens,
        complexity=[[80, 90, 71, 71]] * gens,
        behaviour=fit_cm,
    )
    for preset in ("aggregation-ns-cm", "aggregation-ns-cmcl"):
        _aggregation_runs(
            tmp_path,
            preset,
            6,
            best_so_far=[0.8] * gens,
            fitness=[[0.9, 0.95, 0.5, 0.5]] * gens,
            complexity=[[72, 74, 71, 71]] * gens,
            behaviour={"cm": rng.uniform(0.0, 1.0, (gens, 4, 50))},
        )
    runs = load_runs(tmp_path, task="aggregation")
    early = check_claim(_claim("aggregation-ns-cm-early"), runs)
    assert early.verdict == HOLDS
    assert early.ours == "NS-cm significantly above at 36 of 36 generations"
    # every generation: 6 runs at 0.8 against 6 at 0.5 (tied within each group)
    tied = mannwhitneyu([0.8] * 6, [0.5] * 6, alternative="two-sided").pvalue
    assert early.p_value == pytest.approx(tied)
    simpler = check_claim(_claim("aggregation-ns-simpler"), runs)
    # each generation's best is the 0.95 individual: complexity 74 (NS-cmcl) against 90 (Fit)
    # at every level, 6 tied runs against 6, significant at the paper's p < 0.05
    assert simpler.verdict == HOLDS
    assert "0.6: 74.0 vs 90.0" in simpler.ours
    assert simpler.p_value == pytest.approx(tied)
    everyone = check_claim(
        dataclasses.replace(_claim("aggregation-ns-simpler"), reading="all"), runs
    )
    assert "0.6: 72.0 vs 80.0" in everyone.ours  # over all individuals: the 0.9 one, 72 vs 80
    concentrated = check_claim(_claim("aggregation-fit-concentrated"), runs)
    assert concentrated.verdict == HOLDS  # Fit's vectors sit in one spot, NS-cm's are spread
    assert concentrated.ours.startswith("share in Fit's two main regions: 100.0 % vs ")
    assert concentrated.p_value == pytest.approx(tied)  # 100 % in every Fit run, less in each NS
    # a claim about generations 5..40 cannot be tested on runs that stop at generation 20
    short = tmp_path / "short"
    for preset in ("aggregation-fit", "aggregation-ns-cl"):
        _aggregation_runs(
            short,
            preset,
            3,
            best_so_far=[0.5] * 21,
            fitness=[[0.5]] * 21,
            complexity=[[71]] * 21,
        )
    untested = check_claim(_claim("aggregation-ns-cl-early"), load_runs(short, task="aggregation"))
    assert untested.verdict == UNTESTABLE
    assert untested.ours == "runs end at generation 20"
    # 2 runs against 2 are not tested at all (MIN_RUNS): no p to misread
    tiny = tmp_path / "tiny"
    for preset in ("aggregation-fit", "aggregation-ns-cl"):
        _aggregation_runs(
            tiny, preset, 2, best_so_far=[0.5] * 41, fitness=[[0.5]] * 41, complexity=[[71]] * 41
        )
    few = check_claim(_claim("aggregation-ns-cl-early"), load_runs(tiny, task="aggregation"))
    assert few.verdict == UNTESTABLE
    assert few.ours == "fewer than 3 runs of NS-cl, Fit"


def test_an_inconclusive_simpler_claim_says_which_way_the_means_go(study) -> None:
    """At 0.2 every NS-simple run's least complex solution is 120 and every Fit run's 110: NS
    is more complex, which at a level of 1e-9 is not significant; 0.9 no run reached."""
    claim = dataclasses.replace(_claim("sharing-ns-simpler"), levels=(0.2, 0.9), alpha=1e-9)
    check = check_claim(claim, study)
    assert check.verdict == INCONCLUSIVE
    assert check.why == "NS-simple more complex, not significantly, at 0.2; 0.9 not reached"
