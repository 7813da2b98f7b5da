"""An empty path argument is refused, never read as the current folder (swarmtai.cli.options,
``GivenPath``): ``swarmtai report "$RUNS" --out "$OUT"`` with a variable unset must not report
on every run below the shell's folder, nor write there."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.bad_input.test_never_a_traceback import run_cli

EMPTY = "an empty path (the current folder is written '.')"


@pytest.mark.parametrize(
    ("argv", "name"),
    [
        (["report", "", "--out", "report"], "RUNS_DIR"),
        (["report", "runs", "--out", ""], "--out"),
        (["evolve", "--preset", "tiny-sharing", "--out", ""], "--out"),
        (["evolve", "--resume", ""], "--resume"),
        (["replay", "", "--rrd", "a.rrd"], "RUN_DIR|GENOME.json"),
        (["replay", "runs/run", "--rrd", ""], "--rrd"),
        (["evaluate", "", "--task", "sharing"], "GENOME.json"),
        (["pack", ""], "RUN_DIR|FOLDER"),
        (["save-population", "", "out.json.gz"], "RUN_DIR"),
        (["sweep", "--preset", "tiny-sharing", "--seeds", "0", "--out", ""], "--out"),
        (["reproduce", "--study", "quick", "--out", ""], "--out"),
    ],
)
def test_an_empty_path_is_refused_with_one_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, argv: list[str], name: str
) -> None:
    (tmp_path / "runs").mkdir()
    (tmp_path / "runs" / "notes.txt").write_text("mine\n")
    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli(argv)
    assert (code, out) == (2, "")
    assert err == f"error: Invalid value for '{name}': {EMPTY}\n"
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["notes.txt", "runs"]  # nothing written


def test_the_current_folder_is_still_given_as_a_dot(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    code, _, err = run_cli(["report", ".", "--out", "report"])
    assert code == 2
    assert err == "error: nothing to report: no runs under .\n"  # read, as it always was
