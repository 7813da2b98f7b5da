"""`swarmtai reproduce`: a study runs through the sweep, resumes without redoing finished runs,
and writes the report with paper-comparison.md."""

from __future__ import annotations

import io
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from swarmtai.errors import SwarmtaiError
from swarmtai.reproduce import PAPER_PRESETS, STUDIES, Study, reproduce, select
from tests.test_sweep import digests


def test_the_studies() -> None:
    paper = STUDIES["paper"]
    assert paper.presets == PAPER_PRESETS
    assert len(paper.presets) == 13
    assert paper.seeds == 30
    assert paper.overrides == ()  # the presets are the paper's sizes
    quick = STUDIES["quick"]
    assert quick.presets == ("sharing-fit", "sharing-ns")  # the central contrast only
    assert quick.seeds == 20  # 68 % power at p < 0.01 if the paper's effect is true
    medium = STUDIES["medium"]
    assert set(medium.presets) == {
        "sharing-fit",
        "sharing-pmcns",
        "sharing-scalarization",
        "aggregation-fit",
        "aggregation-ns-cmcl",
    }
    assert medium.overrides[1:] == quick.overrides[1:]  # the quick size, longer runs
    size = STUDIES["paper-size"]
    assert size.presets == ("sharing-fit", "sharing-ns", "aggregation-fit", "aggregation-ns-cmcl")
    assert size.overrides == ()
    plan = size.plan()  # sharing first, 10 + 10, seed-major; then aggregation, 5 + 5
    assert plan[:4] == [
        ("sharing-fit", 0),
        ("sharing-ns", 0),
        ("sharing-fit", 1),
        ("sharing-ns", 1),
    ]
    assert plan[18:22] == [
        ("sharing-fit", 9),
        ("sharing-ns", 9),
        ("aggregation-fit", 0),
        ("aggregation-ns-cmcl", 0),
    ]
    assert len(plan) == 30
    assert plan[-1] == ("aggregation-ns-cmcl", 4)
    assert select("paper-size", seeds=30, presets=["sharing-fit", "sharing-ns"]).plan() == [
        (p, s) for s in range(30) for p in ("sharing-fit", "sharing-ns")
    ]  # the full design of the central contrast (30 runs per method)
    station = STUDIES["station"]  # the calibration's upper end, one setting per call
    assert station.presets == ("sharing-fit", "sharing-ns")
    assert (station.seeds, len(station.plan())) == (2, 4)
    assert station.overrides == ("run.generations=250",)
    probe = select("station", overrides=["sim.charge_distance=0.02"])
    assert probe.overrides == ("run.generations=250", "sim.charge_distance=0.02")
    assert probe.plan() == station.plan()
    sized = select("paper-size", overrides=["sim.charge_delay=20"])
    assert sized.plan() == size.plan()  # the stages kept
    extensions = STUDIES["extensions"]
    assert extensions.claims == "extensions"
    assert extensions.seeds == 8
    assert {"aggregation-ns-cmcl", "sharing-ns", "sharing-scalarization"} < set(extensions.presets)
    assert len(extensions.presets) == 11
    assert select("extensions", seeds=2).claims == "extensions"  # select keeps the claims file
    assert select("quick", seeds=2).seeds == 2
    assert select("quick", presets=["sharing-fit"]).presets == ("sharing-fit",)
    with pytest.raises(SwarmtaiError, match="unknown study"):
        select("huge")


def test_reproduce_resumes_without_redoing_finished_runs(tmp_path: Path) -> None:
    study = Study("tiny", "two smoke runs", ("tiny-sharing",), 2, ("run.generations=2",))
    out = tmp_path / "study"
    stream = io.StringIO()
    first = reproduce(study, out, command="test", progress_stream=stream, progress_every=1)
    assert [r["status"] for r in first["rows"]] == ["ran", "ran"]
    assert "ran tiny-sharing-s1: 2 generations" in stream.getvalue()
    comparison = (out / "report" / "paper-comparison.md").read_text()
    assert "Command: `test`" in comparison
    assert "| tiny-sharing | PMCNS-simple | 2 (2) | 0-1 | 2 | 12 | 2 | 3 | 150 |" in comparison
    assert "Every run finished." in comparison
    assert (out / "report" / "sharing-fitness.png").is_file()
    assert sum(first["all"].values()) > 20
    assert set(first["all"]) == {"holds", "contradicted", "inconclusive", "not testable"}
    before = digests(out / "runs")
    again = reproduce(study, out, command="test")
    assert [r["status"] for r in again["rows"]] == ["skipped (complete)"] * 2
    assert digests(out / "runs") == before  # no finished generation computed again
    assert (out / "report" / "paper-comparison.md").read_text() == comparison


def test_reproduce_and_report_leave_a_folder_of_the_users_alone(tmp_path: Path) -> None:
    from swarmtai.analysis.report import write_report

    out = tmp_path / "study"
    (out / "report").mkdir(parents=True)
    notes = out / "report" / "report.md"
    notes.write_text("my own notes")
    study = Study("tiny", "one smoke run", ("tiny-sharing",), 1, ("run.generations=1",))
    with pytest.raises(SwarmtaiError, match="holds files that no swarmtai report wrote"):
        reproduce(study, out, command="test")
    assert notes.read_text() == "my own notes"
    assert not (out / "runs").exists()  # refused before any run started
    with pytest.raises(SwarmtaiError, match="holds files that no swarmtai report wrote"):
        write_report(tmp_path, out / "report")
    assert sorted(p.name for p in (out / "report").iterdir()) == ["report.md"]


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ("sim.nope=1", "error: unknown key sim.nope (the keys of [sim]: "),
        ("sim.charge_distance=abc", "error: sim.charge_distance must be float, got str 'abc'"),
        ("charge_distance", "error: "),
    ],
)
def test_a_bad_set_is_one_line_and_writes_nothing(tmp_path: Path, value: str, message: str) -> None:
    """``reproduce --set`` (the station study's settings) checks every run's configuration
    before anything is written."""
    out = tmp_path / "station"
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "swarmtai",
            "reproduce",
            "--study",
            "station",
            "--set",
            value,
            "--out",
            str(out),
            "--quiet",
        ],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 2
    assert done.stderr.startswith(message)
    assert len(done.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_a_report_written_before_the_marker_is_recognised(tmp_path: Path) -> None:
    from swarmtai.analysis.report import REPORT_MARKER, prepare_report_dir

    old = tmp_path / "report"
    old.mkdir()
    (old / "report.md").write_text("# swarmtai report\n\nRuns under `x`.\n")
    (old / "sharing-fitness.png").write_bytes(b"png")
    prepare_report_dir(old)  # ours: accepted, and marked from now on
    assert (old / REPORT_MARKER).is_file()
    mixed = tmp_path / "mixed"
    mixed.mkdir()
    (mixed / "report.md").write_text("# swarmtai report\n")
    (mixed / "thesis.tex").write_text("mine")
    with pytest.raises(SwarmtaiError, match="no swarmtai report wrote"):
        prepare_report_dir(mixed)
    assert sorted(p.name for p in mixed.iterdir()) == ["report.md", "thesis.tex"]


def test_the_extension_study_is_checked_against_its_own_claims() -> None:
    from swarmtai.analysis.collection import method_label
    from swarmtai.config import build_config

    labels = {
        preset: method_label(build_config(preset).to_dict())
        for preset in STUDIES["extensions"].presets
    }
    assert labels["sharing-ns-extra-scaled"] == "NS-extra-scaled"
    assert labels["sharing-scalarization-linear"] == "Scal-simple-linear"
    assert labels["aggregation-ns-state-count"] == "NS-state-count"
    pairs = {(preset.split("-")[0], label) for preset, label in labels.items()}
    assert len(pairs) == 11  # every configuration its own method in its task
    # the claims file reproduce reads for the study, and what it writes (without runs: every
    # claim not testable; test_reproduce_resumes_without_redoing_finished_runs runs the sweep)
    from swarmtai.analysis.collection import RunSet
    from swarmtai.analysis.comparison import compare, comparison_markdown
    from swarmtai.analysis.paper import PAPER, load_paper

    claims = load_paper(PAPER.with_name(f"{STUDIES['extensions'].claims}.toml"))
    assert (len(claims.claims), len(claims.values), len(claims.tables)) == (7, 0, 0)
    checks = compare(claims, {"sharing": RunSet(), "aggregation": RunSet()})
    assert [c.verdict for c in checks["claims"]] == ["not testable"] * 7
    text = comparison_markdown(checks, ["Command: `test`"], title="Beyond the paper")
    assert text.startswith("# Beyond the paper")
    assert "GECCO 2013" in text
    assert "## Numbers" not in text  # a claims-only file has no empty sections


# 100 generations: a tiny-sharing generation takes about 25 ms after the first (which compiles
# for about 10 s), so with 5 generations both runs could end in the instant between the first
# checkpoint and the SIGTERM taking effect, and nothing would be left to resume (seen 1 time in
# 7 on an idle machine); 100 leave seconds for the stop to land part-way.
STUDY_SCRIPT = """
import sys
from pathlib import Path
from swarmtai.errors import StoppedError
from swarmtai.reproduce import Study, reproduce
study = Study("tiny", "two smoke runs", ("tiny-sharing",), 2, ("run.generations=100",))
try:
    reproduce(study, Path(sys.argv[1]), command="test", compact=True)
except StoppedError as exc:
    print(exc, file=sys.stderr)
    sys.exit(128 + exc.signal)
"""


def run_study(out: Path) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-c", STUDY_SCRIPT, str(out)],
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "TI_CPU_MAX_NUM_THREADS": "1"},
    )


def test_a_compact_study_stopped_copied_and_finished_elsewhere_ends_as_one_never_stopped(
    tmp_path: Path,
) -> None:
    """The committed-study workflow (docs/reproduction.md, "A study that spans machines"):
    SIGTERM (a batch system's walltime) stops the study, which packs what it kept; the folder
    is copied without its lock files (as a fresh clone has it) and the same call finishes it
    there; every run's files then equal those of the study run without a stop."""
    from tests.test_evolve import contents

    whole = run_study(tmp_path / "whole")
    assert whole.wait(timeout=600) == 0, whole.stderr.read() if whole.stderr else ""
    stopped_dir = tmp_path / "stopped"
    stopped = run_study(stopped_dir)
    deadline = time.monotonic() + 300
    while not list(stopped_dir.glob("runs/*/checkpoint.json")):
        assert time.monotonic() < deadline
        assert stopped.poll() is None
        time.sleep(0.2)
    stopped.send_signal(signal.SIGTERM)
    assert stopped.wait(timeout=120) == 128 + signal.SIGTERM
    runs = sorted((stopped_dir / "runs").iterdir())
    assert [r.name for r in runs] == ["tiny-sharing-s0", "tiny-sharing-s1"][: len(runs)]
    assert all((r / "packed.json").is_file() for r in runs if (r / "checkpoint.json.xz").exists())
    assert not list(stopped_dir.glob("runs/*/checkpoint.json"))  # packed, resume state kept
    from swarmtai.runs import load_run

    assert any(not load_run(r).finished for r in runs)  # stopped part-way
    moved = tmp_path / "elsewhere"
    shutil.copytree(stopped_dir, moved, ignore=shutil.ignore_patterns(".swarmtai.lock"))
    shutil.rmtree(stopped_dir)
    finish = run_study(moved)
    assert finish.wait(timeout=600) == 0, finish.stderr.read() if finish.stderr else ""
    for name in ("tiny-sharing-s0", "tiny-sharing-s1"):
        assert contents(moved / "runs" / name) == contents(tmp_path / "whole" / "runs" / name)
        assert load_run(moved / "runs" / name).packed
    assert (moved / "report" / "paper-comparison.md").is_file()


def test_a_compact_study_packs_each_run_the_moment_it_finishes(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A machine can go without a SIGTERM: each finished run is packed as its worker returns,
    not only by the study's closing pass (disabled here, so only the per-run packing counts)."""
    import swarmtai.reproduce as reproduce_module
    from swarmtai.runs import load_run

    closing: list[Path] = []
    monkeypatch.setattr(reproduce_module, "pack_study", lambda runs: closing.append(runs) or 0)
    study = Study("tiny", "two smoke runs", ("tiny-sharing",), 2, ("run.generations=2",))
    stream = io.StringIO()
    reproduce(study, tmp_path / "study", command="test", compact=True, progress_stream=stream)
    assert closing == [tmp_path / "study" / "runs"]  # the closing pass was the stand-in
    for seed in (0, 1):
        run = tmp_path / "study" / "runs" / f"tiny-sharing-s{seed}"
        loaded = load_run(run)
        assert loaded.packed
        assert loaded.finished
        assert not (run / "checkpoint.json").exists()
    assert "left unpacked" not in stream.getvalue()


def test_a_run_that_cannot_be_packed_when_it_ends_is_named_and_left_for_later(
    tmp_path: Path,
) -> None:
    from swarmtai.reproduce import pack_ended

    (tmp_path / "not-a-run").mkdir()
    (tmp_path / "not-a-run" / "notes.txt").write_text("mine\n")
    stream = io.StringIO()
    pack_ended(tmp_path / "not-a-run", stream)  # no exception: the study goes on
    assert stream.getvalue().startswith("not-a-run left unpacked for now: ")
    assert (tmp_path / "not-a-run" / "notes.txt").read_text() == "mine\n"
