"""The smoke preset climbs: ``smoke-sharing`` with its default seed goes from no survivor to a
robot that survives every post-evaluation trial within its 10 generations (issue 33)."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import pytest

from swarmtai.cli import main

CLIMB = [  # best so far (post-evaluated) per generation, seed 0, as measured on this code
    0.039979999999999995,
    0.05095254631617936,
    0.05095254631617936,
    0.07868660296764622,
    0.08050968752325453,
    0.08050968752325453,
    0.08168978578069712,
    0.22368496292769866,
    0.22591423746346356,
    0.22591423746346356,
]


def test_smoke_sharing_climbs_to_its_known_fitness(tmp_path: Path, taichi_cpu) -> None:
    out = tmp_path / "smoke"
    main(["evolve", "--preset", "smoke-sharing", "--out", str(out), "--quiet",
          "--set", "log.rerun=false"])  # fmt: skip
    rows = [json.loads(line) for line in (out / "generations.jsonl").read_text().splitlines()]
    best = [r["best_so_far"] for r in rows]
    assert best[0] == pytest.approx(0.03998, abs=1e-12)  # generation 0: no robot survives
    assert best[-1] > 0.2  # one robot survives in every post-evaluation trial
    assert best == pytest.approx(CLIMB, rel=1e-9)  # the same climb, to the last digits
    assert all(b >= a for a, b in itertools.pairwise(best))  # best so far never falls
