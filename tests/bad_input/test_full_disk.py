"""A full disk (issue 33): ENOSPC at the population, checkpoint or recording write of a
generation, injected, and once on a real filesystem too small for the run (a tmpfs this test
mounts, as root, as CI and the development machine allow). In each case the run stops with one
``error:`` line that says how to continue, the previous checkpoint is intact, and once there is
room ``--resume`` finishes the run with the files of an uninterrupted one."""

from __future__ import annotations

import errno
import json
import subprocess
import uuid
from pathlib import Path

import pytest

from swarmtai.cli import main
from tests.bad_input.test_safety import SMOKE3, interrupted_run, run_copy  # noqa: F401 (fixtures)
from tests.test_evolve import contents, logged_generations, swarmtai

FULL = "No space left on device"


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory) -> Path:
    """The 3-generation run the interrupted one would have been."""
    out = tmp_path_factory.mktemp("full") / "run"
    done = swarmtai("evolve", "--preset", "tiny-sharing", "--out", str(out), *SMOKE3)
    assert done.returncode == 0, done.stderr
    return out


def _fail_writes(monkeypatch, where: str) -> None:
    """ENOSPC at generation 2's ``where`` write (the interrupted run resumes at 2)."""
    from swarmtai import observers
    from swarmtai.runs import layout, writer

    def enospc(path: object) -> OSError:
        return OSError(errno.ENOSPC, FULL, str(path))

    if where == "population":
        real_npz = writer.write_npz

        def write_npz(path: Path, arrays: dict) -> None:
            if path.name == "gen-0002.npz":
                raise enospc(path)
            real_npz(path, arrays)

        monkeypatch.setattr(writer, "write_npz", write_npz)  # as the writer calls it
    elif where == "checkpoint":
        real_text = writer.write_text_atomic

        def write_text_atomic(path: Path, text: str) -> None:
            if path.name == layout.CHECKPOINT and json.loads(text)["generation"] == 2:
                raise enospc(path)
            real_text(path, text)

        monkeypatch.setattr(writer, "write_text_atomic", write_text_atomic)
    else:  # the recording: rerun's sink reports the failed write of run.rrd
        real_generation = observers.RerunObserver.generation

        def generation(self, data) -> None:
            if int(data.record["generation"]) == 2:
                raise enospc(self.path)
            real_generation(self, data)

        monkeypatch.setattr(observers.RerunObserver, "generation", generation)


@pytest.mark.parametrize("where", ["population", "checkpoint", "recording"])
def test_a_full_disk_stops_the_run_and_a_resume_finishes_it(
    run_copy: Path,  # noqa: F811
    uninterrupted: Path,
    monkeypatch,
    capsys,
    where: str,
) -> None:
    checkpoint = (run_copy / "checkpoint.json").read_bytes()
    _fail_writes(monkeypatch, where)
    with pytest.raises(SystemExit) as stop:
        main(["evolve", "--resume", str(run_copy), "--quiet"])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {FULL} (writing {run_copy}/"), err
    assert err.count("\n") == 1
    assert err.strip().endswith(
        f"{run_copy} keeps 2 finished generations: make room, then continue with: "
        f"swarmtai evolve --resume {run_copy}"
    )
    assert (run_copy / "checkpoint.json").read_bytes() == checkpoint  # generation 1's, intact
    monkeypatch.undo()
    main(["evolve", "--resume", str(run_copy), "--quiet"])  # returns: success
    assert contents(run_copy) == contents(uninterrupted)
    assert logged_generations(run_copy / "run.rrd") == [0, 1, 2]


def _mount(folder: Path, size: str) -> str | None:
    """Mount a tmpfs of ``size`` on ``folder``; the reason it could not, or None."""
    done = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", f"size={size}", f"swarmtai-{uuid.uuid4().hex[:8]}",
         str(folder)],
        capture_output=True, text=True,
    )  # fmt: skip
    return None if done.returncode == 0 else (done.stderr.strip() or f"exit {done.returncode}")


def test_a_real_full_filesystem(tmp_path: Path) -> None:
    """A 300 KiB tmpfs holds a 6-generation tiny-sharing run's first generations (a checkpoint
    is about 105 KiB, and its atomic replacement needs room for two); grown to 64 MiB, the run
    resumes and ends as an uninterrupted one."""
    folder = tmp_path / "small"
    folder.mkdir()
    why = _mount(folder, "300k")
    assert why is None, f"the test needs to mount a tmpfs (as root): {why}"
    try:
        run = folder / "run"
        args = ["--generations", "6", "--quiet"]
        done = swarmtai("evolve", "--preset", "tiny-sharing", "--out", str(run), *args)
        assert done.returncode == 2, done.stderr
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1, lines
        assert lines[0].startswith(f"error: {FULL} (writing "), lines
        assert lines[0].endswith(f"continue with: swarmtai evolve --resume {run}")
        kept = json.loads((run / "checkpoint.json").read_text())["generation"]
        assert 0 <= kept < 5  # a finished generation's checkpoint, whole
        grown = subprocess.run(["mount", "-o", "remount,size=64m", str(folder)], check=False)
        assert grown.returncode == 0
        resumed = swarmtai("evolve", "--resume", str(run), "--quiet")
        assert resumed.returncode == 0, resumed.stderr
        reference = tmp_path / "reference"
        ran = swarmtai("evolve", "--preset", "tiny-sharing", "--out", str(reference), *args)
        assert ran.returncode == 0, ran.stderr
        assert contents(run) == contents(reference)
    finally:
        subprocess.run(["umount", "-l", str(folder)], check=False)
