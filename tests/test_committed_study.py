"""The paper-size study committed with its data (docs/reproduction/paper-size/): every run git
holds is packed, within the stated budget, readable, and resumable where it stopped; the report
names them (docs/reproduction.md, "A study that spans machines"). What git holds is checked, so
a study running in the working tree meanwhile (its runs loose) does not change the answer."""

from __future__ import annotations

import subprocess
from collections import defaultdict
from pathlib import Path

import pytest

from swarmtai.runs import load_run
from swarmtai.runs.packed import MANIFEST, PACKED_FILES

ROOT = Path(__file__).resolve().parents[1]
STUDY = ROOT / "docs" / "reproduction" / "paper-size"
BUDGET = {"sharing": 3 * 2**20, "aggregation": 5 * 2**20}
"""Bytes of a finished packed paper-size run at most, per task (docs/evolution.md, "Packed
runs"): an aggregation run stores b_cm and b_cl, 100 values per individual, against sharing's 6."""
KEPT = {"config.toml", ".swarmtai-run", "generations.jsonl", "archive.npz", *PACKED_FILES}
"""The files of a packed run: all that git may hold of a run."""


def committed_files() -> tuple[dict[str, list[Path]], dict[Path, int]]:
    """Run name -> the files of it that git holds, and each file's size as git holds it (the
    working tree's, outside a checkout): a study resuming a run meanwhile unpacks it in the
    working tree, and its committed files are still what is checked."""
    where = "docs/reproduction/paper-size/runs"
    sizes: dict[Path, int] = {}
    try:
        listed = subprocess.run(
            ["git", "ls-files", "-s", "-z", where], cwd=ROOT, capture_output=True, check=True
        ).stdout.decode()
        entries = [e.split("\t", 1) for e in listed.split("\0") if e]
        blobs = "".join(meta.split()[1] + "\n" for meta, _ in entries)
        checked = subprocess.run(
            ["git", "cat-file", "--batch-check=%(objectsize)"],
            cwd=ROOT,
            input=blobs.encode(),
            capture_output=True,
            check=True,
        ).stdout.decode()
        paths = [ROOT / path for _, path in entries]
        sizes = dict(zip(paths, (int(n) for n in checked.split()), strict=True))
    except (OSError, subprocess.CalledProcessError):
        paths = [p for p in (ROOT / where).rglob("*") if p.is_file()]
        sizes = {p: p.stat().st_size for p in paths}
    runs: dict[str, list[Path]] = defaultdict(list)
    for path in paths:
        runs[path.relative_to(ROOT / where).parts[0]].append(path)
    return dict(sorted(runs.items())), sizes


RUNS, SIZES = committed_files()


def test_the_study_holds_runs_and_its_report() -> None:
    assert RUNS, "no committed run"
    assert (STUDY / "report" / "paper-comparison.md").is_file()


@pytest.mark.parametrize("name", list(RUNS))
def test_a_committed_run_is_packed_and_within_budget(name: str) -> None:
    files = RUNS[name]
    names = {p.relative_to(STUDY / "runs" / name).as_posix() for p in files}
    assert MANIFEST in names
    assert names <= KEPT, sorted(names - KEPT)  # no loose population, best, checkpoint, recording
    run = load_run(STUDY / "runs" / name)
    assert run.config["neat"]["population"] == 200  # the paper's size
    assert run.config["run"]["trials"] == 10
    size = sum(SIZES[p] for p in files)
    if run.finished and run.packed:
        assert size <= BUDGET[run.config["run"]["task"]], f"{name}: {size / 2**20:.2f} MiB"
        assert run.population(run.generations - 1)["fitness"].shape == (200,)
        assert run.best_genome().complexity > 0


def test_the_comparison_counts_the_committed_runs() -> None:
    text = (STUDY / "report" / "paper-comparison.md").read_text(encoding="utf-8")
    for preset in ("sharing-fit", "sharing-ns", "aggregation-fit", "aggregation-ns-cmcl"):
        runs = [load_run(STUDY / "runs" / n) for n in RUNS if n.startswith(f"{preset}-s")]
        row = text.split(f"\n| {preset} | ", 1)[1].split("\n", 1)[0]
        assert f" | {len(runs)} ({sum(r.finished for r in runs)}) | " in row
