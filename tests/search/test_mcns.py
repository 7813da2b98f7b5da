"""MCNS on constructed generations (swarmtai/search/strategies/mcns.py): novelty for those whose
fitness meets a fixed criterion, 0 for the others, all 0 when nobody meets it; its option is
its own and appears in config.toml only for its runs."""

from __future__ import annotations

import numpy as np
import pytest

from swarmtai.config import build_config
from swarmtai.errors import SwarmtaiError
from swarmtai.neat.reproduction import allocate_offspring, tournament
from tests.search.helpers import make, score

LINE = np.array([[0.0], [1.0], [3.0], [7.0]])
"""Novelty with k = 1 and no archive: nearest others at 1, 1, 2, 4."""


def test_those_that_meet_the_criterion_score_their_novelty() -> None:
    mcns = make("mcns", k=1, archive_probability=0.0, minimal_criterion=0.5)
    fitness = np.array([0.5, 0.49, 0.9, 0.0])  # 0.5 meets it (>=), 0.49 does not
    scores = score(mcns, fitness, LINE, 0, np.random.default_rng(0))
    assert scores.tolist() == [1.0, 0.0, 2.0, 0.0]
    assert mcns.record() == {"mc": 0.5, "rho": None, "meets": 2}


def test_nobody_meets_the_criterion_every_score_is_zero_and_the_archive_still_grows() -> None:
    mcns = make("mcns", k=1, archive_probability=1.0, minimal_criterion=0.9)
    scores = score(mcns, np.full(4, 0.2), LINE, 0, np.random.default_rng(0))
    assert scores.tolist() == [0.0, 0.0, 0.0, 0.0]
    assert mcns.record()["meets"] == 0
    assert len(mcns.archive) == 4  # novelty and the archive go on for everyone
    # the next generation's novelty is measured against those archived points
    again = make("mcns", k=1, archive_probability=0.0, minimal_criterion=0.0)
    assert score(again, np.zeros(4), LINE, 0, np.random.default_rng(0)).tolist() == [
        1.0,
        1.0,
        2.0,
        4.0,
    ]  # criterion 0: everyone meets it, novelty search


def test_with_every_score_zero_neat_selects_at_random() -> None:
    """The rule the paper's §2.2 describes ("search is effectively random"): all-zero scores
    give each species offspring in proportion to its size, and every tournament to its first,
    uniformly drawn, entrant."""
    assert allocate_offspring([0.0, 0.0, 0.0], [10, 6, 4], 20) == [10, 6, 4]
    pool, scores = list(range(8)), np.zeros(8)
    wins = [tournament(pool, scores, np.random.default_rng(s), 2) for s in range(4000)]
    firsts = [pool[int(np.random.default_rng(s).integers(8))] for s in range(4000)]
    assert wins == firsts
    assert np.bincount(wins, minlength=8).min() > 400  # about 500 each


def test_its_option_is_its_own() -> None:
    with pytest.raises(
        SwarmtaiError, match=r"search\.minimal_criterion applies to search\.mode = mcns"
    ):
        build_config("sharing-ns", ["search.minimal_criterion=0.2"])
    with pytest.raises(SwarmtaiError, match=r"search\.minimal_criterion must lie in \[0, 1\]"):
        build_config("sharing-mcns", ["search.minimal_criterion=1.5"])
    mcns = build_config("sharing-mcns").to_dict()["search"]
    assert mcns["minimal_criterion"] == 0.18
    assert list(mcns)[-2:] == ["knn", "minimal_criterion"]
    assert "minimal_criterion" not in build_config("sharing-ns").to_dict()["search"]


def test_its_label() -> None:
    from swarmtai.analysis.collection import method_label

    assert method_label(build_config("sharing-mcns").to_dict()) == "MCNS-simple"
