"""The strategy registry changed how the scoring modes are dispatched, not what they compute:
every golden case's run files are bit-identical to those the code before the registry wrote
(``golden.json``, tests/search/golden.py), the checkpoint read in its first format; and a run
that code stopped after generation 1 resumes to the same files."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.search.golden import CASES, GOLDEN, digests, run_case

FORMAT_1_ORDER = ("format", "generation", "population", "scoring_rng", "mc", "archive_size")
FORMAT_1_ORDER += ("best_so_far", "evaluations")


def as_format_1(checkpoint: dict, mode: str) -> dict:
    """A present-format checkpoint as the first format wrote it: the strategy's fields ``mc``
    (0.0 for all but PMCNS) and, for an adaptive schedule, ``schedule``."""
    state = checkpoint["strategy"]
    old = {
        **{k: checkpoint[k] for k in FORMAT_1_ORDER if k in checkpoint},
        "format": "swarmtai-checkpoint/1",
        "mc": state.get("mc", 0.0) if mode == "pmcns" else 0.0,
    }
    out = {k: old[k] for k in FORMAT_1_ORDER}
    if mode == "scalarization" and state:
        out["schedule"] = state
    return out


def golden_digests(run_dir: Path, mode: str) -> dict[str, str]:
    """:func:`digests`, the checkpoint rewritten in the first format (written as the run
    writer writes JSON) first."""
    path = run_dir / "checkpoint.json"
    checkpoint = json.loads(path.read_text())
    assert checkpoint["format"] == "swarmtai-checkpoint/2"
    original = path.read_text()
    rewritten = json.dumps(as_format_1(checkpoint, mode)) + "\n"
    assert json.dumps(checkpoint) + "\n" == original  # the writer's own JSON layout
    path.write_text(rewritten)
    try:
        return digests(run_dir)
    finally:
        path.write_text(original)


def mode_of(case: str) -> str:
    args = CASES[case]
    modes = [a.split("=", 1)[1] for a in args if a.startswith("search.mode=")]
    return modes[0] if modes else {"tiny-sharing": "pmcns", "smoke-aggregation": "novelty"}[args[1]]


@pytest.mark.parametrize("case", list(CASES))
def test_every_mode_writes_the_files_it_wrote_before_the_registry(
    case: str, tmp_path: Path
) -> None:
    golden = json.loads(GOLDEN.read_text())[case]
    out = tmp_path / case
    run_case(case, out)
    assert golden_digests(out, mode_of(case)) == golden


@pytest.mark.parametrize("case", ["pmcns", "scalarization-adaptive"])
def test_a_run_stopped_by_the_code_before_the_registry_resumes_to_the_same_files(
    case: str, tmp_path: Path
) -> None:
    out = tmp_path / case
    shutil.copytree(Path(__file__).with_name("legacy") / case, out)
    first = json.loads((out / "checkpoint.json").read_text())
    assert (first["format"], first["generation"]) == ("swarmtai-checkpoint/1", 1)
    done = subprocess.run(
        [sys.executable, "-m", "swarmtai.cli", "evolve", "--resume", str(out), "--quiet"],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    assert golden_digests(out, mode_of(case)) == json.loads(GOLDEN.read_text())[case]
