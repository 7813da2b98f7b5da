"""User data is never lost: every data-loss case found on the CLI, each leaving the user's files
byte-identical with exit code 2, the run lock, validate-then-act resume, and no traceback for
bad input (docs/evolution.md, "Safety")."""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import stat
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from swarmtai.runs import FAULT_ENV, write_run_config
from tests.test_evolve import SMOKE, logged_generations, swarmtai

SMOKE3 = ["--generations", "3", "--quiet", "--set", "log.trajectories_every=1"]


def tree(folder: Path) -> dict[str, str]:
    """Every file under ``folder`` (the lock aside: it holds a PID) -> its SHA-256."""
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file() and p.name != ".swarmtai.lock"
    }


def refused(done: subprocess.CompletedProcess, *needles: str) -> None:
    """Exit 2 with exactly one line on stderr, ``error: ...``, naming every needle."""
    assert done.returncode == 2, (done.returncode, done.stderr)
    assert done.stderr.startswith("error: "), done.stderr
    assert done.stderr.count("\n") == 1, done.stderr
    assert "Traceback" not in done.stderr
    for needle in needles:
        assert needle in done.stderr, done.stderr


@pytest.fixture(scope="module")
def interrupted_run(tmp_path_factory) -> Path:
    """A 3-generation tiny-sharing run killed after generation 1's checkpoint."""
    out = tmp_path_factory.mktemp("interrupted") / "run"
    done = swarmtai(
        "evolve", "--preset", "tiny-sharing", "--out", str(out), *SMOKE3,
        env={FAULT_ENV: "2:population"},
    )  # fmt: skip
    assert done.returncode == -9
    return out


@pytest.fixture
def run_copy(interrupted_run: Path, tmp_path: Path) -> Path:
    copy = tmp_path / "run"
    shutil.copytree(interrupted_run, copy)
    return copy


# ---- the data-loss cases -------------------------------------------------------------------


def test_sweep_never_deletes_a_folder_that_is_not_a_run(tmp_path: Path) -> None:
    mine = tmp_path / "out" / "tiny-sharing-s0"
    mine.mkdir(parents=True)
    (mine / "notes.txt").write_text("my notes")
    before = tree(tmp_path)
    done = swarmtai(
        "sweep", "--preset", "tiny-sharing", "--seeds", "0", "--out", str(tmp_path / "out")
    )
    refused(done, "not a swarmtai run directory")
    assert tree(tmp_path) == before


@pytest.mark.parametrize("kind", ["folder", "file"])
def test_overwrite_never_deletes_what_swarmtai_did_not_make(tmp_path: Path, kind: str) -> None:
    target = tmp_path / ("data" if kind == "folder" else "notes.txt")
    if kind == "folder":
        target.mkdir()
        (target / "thesis.tex").write_text("chapter 1")
    else:
        target.write_text("my notes")
    before = tree(tmp_path)
    done = swarmtai("evolve", "--preset", "tiny-sharing", "--out", str(target), "--overwrite")
    refused(done, str(target))
    assert tree(tmp_path) == before


def test_a_refused_folder_exits_before_taichi_ray_or_rerun_start(tmp_path: Path) -> None:
    """The one SIGSEGV seen in CI was this refusal's child exiting after Taichi had started
    (its threads torn down at exit). The folder is now refused first, so the exit has none of
    Taichi, Ray or rerun loaded; 150 runs of the child under faulthandler, and 100 of a process
    that starts Taichi and exits with code 2, did not crash."""
    target = tmp_path / "data"
    target.mkdir()
    (target / "thesis.tex").write_text("chapter 1")
    probe = (
        "import sys\n"
        "from swarmtai.cli import main\n"
        "try:\n"
        f"    main(['evolve', '--preset', 'tiny-sharing', '--out', {str(target)!r},\n"
        "          '--overwrite'])\n"
        "except SystemExit as stop:\n"
        "    print(stop.code, *(m in sys.modules for m in ('taichi', 'ray', 'rerun')))\n"
    )
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    assert done.stdout.split() == ["2", "False", "False", "False"], done.stderr
    assert "nothing was touched" in done.stderr


def test_out_root_is_refused_without_suggesting_overwrite(tmp_path: Path) -> None:
    done = swarmtai("evolve", "--preset", "tiny-sharing", "--out", "/", cwd=tmp_path)
    refused(done, "give a folder of its own")
    assert "--overwrite" not in done.stderr
    home = swarmtai("evolve", "--preset", "tiny-sharing", "--out", str(Path.home()))
    refused(home)


def test_overwrite_removes_only_the_runs_own_files(run_copy: Path) -> None:
    (run_copy / "my-analysis.csv").write_text("a,b\n1,2\n")
    (run_copy / "best" / "favourite.json").write_text("{}")
    done = swarmtai(
        "evolve", "--preset", "tiny-sharing", "--out", str(run_copy), "--overwrite", *SMOKE
    )
    assert done.returncode == 0, done.stderr
    assert (run_copy / "my-analysis.csv").read_text() == "a,b\n1,2\n"
    assert (run_copy / "best" / "favourite.json").read_text() == "{}"
    assert len(list((run_copy / "best").glob("gen-*.json"))) == 4  # the new run's


@pytest.mark.parametrize(
    ("field", "value", "needle"),
    [
        ("generation", -5, "generation -5 is not in 0..2"),
        ("generation", 99, "generation 99 is not in 0..2"),
        ("generation", "1", "generation '1'"),
        ("archive_size", -1, "archive_size -1"),
        ("strategy", {"mc": "high"}, "mc 'high'"),
        ("strategy", [], "its strategy state is not an object"),
        ("best_so_far", [1], "best_so_far [1]"),
        ("best_so_far", 5.0, "best_so_far 5.0 is not a fitness"),
        ("best_so_far", -0.5, "best_so_far -0.5 is not a fitness"),
        ("evaluations", 2.5, "evaluations 2.5"),
        ("scoring_rng", {"state": 1}, "bad generator state"),
        ("population", {"format": "swarmtai-neat/1"}, "corrupt NEAT state"),
    ],
)
def test_bad_checkpoint_fields_are_refused_before_anything_changes(
    run_copy: Path, field: str, value: object, needle: str
) -> None:
    path = run_copy / "checkpoint.json"
    checkpoint = json.loads(path.read_text())
    checkpoint[field] = value
    path.write_text(json.dumps(checkpoint))
    before = tree(run_copy)
    refused(swarmtai("evolve", "--resume", str(run_copy), "--quiet"), needle)
    assert tree(run_copy) == before  # run.rrd, generations.jsonl, populations: untouched


@pytest.mark.parametrize(
    ("forge", "needle"),
    [
        ("nan", "not finite (NaN or inf)"),
        ("inf", "not finite (NaN or inf)"),
        ("width", "holds behaviours of shape (2, 3); this run's are (rows, 2)"),
        ("rank", "holds behaviours of shape (2,)"),
        ("generation", "its generations are not one of 0..1 per row"),
    ],
)
def test_a_forged_archive_is_refused_before_anything_changes(
    run_copy: Path, forge: str, needle: str
) -> None:
    """The archive a resume would score novelty against: finite, the measure's width, a rank-2
    array, one generation 0..g per row; anything else is refused, with run.rrd and the lock
    untouched (the resume used to take the lock and rewrite run.rrd, then fail)."""
    from swarmtai.runs import read_npz, write_npz

    stored = read_npz(run_copy / "archive.npz")
    behaviours, generation = stored["behaviours"], stored["generation"]
    rows = len(generation)
    forged = {
        "nan": lambda b: np.where(np.arange(b.size).reshape(b.shape) == 0, np.nan, b),
        "inf": lambda b: np.where(np.arange(b.size).reshape(b.shape) == 1, np.inf, b),
        "width": lambda b: np.zeros((rows, 3)),
        "rank": lambda b: np.zeros(rows),
        "generation": lambda b: b,
    }[forge](behaviours)
    generations = generation + 5 if forge == "generation" else generation
    write_npz(run_copy / "archive.npz", {"behaviours": forged, "generation": generations})
    before = tree(run_copy)
    refused(swarmtai("evolve", "--resume", str(run_copy), "--quiet"), needle)
    assert tree(run_copy) == before


@pytest.mark.parametrize("damage", ["truncate", "delete", "garbage", "reorder"])
def test_damaged_history_is_refused(run_copy: Path, damage: str) -> None:
    path = run_copy / "generations.jsonl"
    lines = path.read_text().splitlines(keepends=True)
    if damage == "delete":
        path.unlink()
    else:
        path.write_text(
            {
                "truncate": lines[0][:20],
                "garbage": "\x00\x01garbage\n" + "".join(lines[1:]),
                "reorder": lines[1] + lines[0],
            }[damage]
        )
    before = tree(run_copy)
    refused(swarmtai("evolve", "--resume", str(run_copy), "--quiet"), "generations 0..1")
    assert tree(run_copy) == before


def test_missing_generation_file_is_refused(run_copy: Path) -> None:
    (run_copy / "best" / "gen-0000.json").unlink()
    before = tree(run_copy)
    refused(swarmtai("evolve", "--resume", str(run_copy), "--quiet"), "gen-0000.json")
    assert tree(run_copy) == before


def test_edited_config_is_refused(run_copy: Path) -> None:
    config = run_copy / "config.toml"
    config.write_text(config.read_text().replace("population = 12", "population = 14"))
    before = tree(run_copy)
    refused(swarmtai("evolve", "--resume", str(run_copy), "--quiet"), "was changed")
    assert tree(run_copy) == before


def test_two_resumes_one_wins_the_other_is_refused(run_copy: Path) -> None:
    args = [sys.executable, "-m", "swarmtai.cli", "evolve", "--resume", str(run_copy), "--quiet"]
    procs = [subprocess.Popen(args, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    results = [(p.wait(timeout=300), p.stderr.read()) for p in procs]  # type: ignore[union-attr]
    codes = sorted(code for code, _ in results)
    assert codes == [0, 2], results
    loser = next(err for code, err in results if code == 2)
    assert "is in use by process" in loser
    assert loser.count("\n") == 1
    lines = (run_copy / "generations.jsonl").read_text().splitlines()
    records = [json.loads(line)["generation"] for line in lines]
    assert records == [0, 1, 2]


@contextlib.contextmanager
def lock_holder(run_dir: Path) -> Iterator[int]:
    """Another process holding ``run_dir``'s lock for the block; yields its PID."""
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import time; from pathlib import Path; from swarmtai.runs import RunLock\n"
            f"with RunLock(Path({str(run_dir)!r})):\n"
            "    print('locked', flush=True); time.sleep(60)",
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "locked"  # type: ignore[union-attr]
        yield holder.pid
    finally:
        holder.kill()
        holder.wait()


def test_a_held_lock_names_its_holder(run_copy: Path) -> None:
    with lock_holder(run_copy) as pid:
        before = tree(run_copy)
        refused(swarmtai("evolve", "--resume", str(run_copy), "--quiet"), f"process {pid}")
        assert tree(run_copy) == before


def test_preset_names_cannot_escape_runs(tmp_path: Path) -> None:
    for name in ('"../../x"', '"/tmp/abs"', '"Upper"'):
        (tmp_path / "experiments.toml").write_text(
            f'[{name}]\nrun = {{ task = "sharing", generations = 1 }}\n'
        )
        done = swarmtai("evolve", "--preset", name.strip('"'), cwd=tmp_path)
        refused(done, "preset name")
        assert sorted(p.name for p in tmp_path.iterdir()) == ["experiments.toml"]


def test_failed_resume_keeps_the_recording(run_copy: Path) -> None:
    recording = (run_copy / "run.rrd").read_bytes()
    (run_copy / "archive.npz").write_bytes(b"not a zip")
    refused(swarmtai("evolve", "--resume", str(run_copy), "--quiet"), "archive.npz")
    assert (run_copy / "run.rrd").read_bytes() == recording


def test_fresh_run_that_fails_early_leaves_nothing(tmp_path: Path) -> None:
    """No GPU here: --arch cuda fails before anything is written, and the same command then
    works on the CPU (the folder is not left half-made)."""
    out = tmp_path / "run"
    done = swarmtai("evolve", "--preset", "tiny-sharing", "--out", str(out), "--arch", "cuda")
    refused(done, "cuda")
    assert not out.exists()
    again = swarmtai("evolve", "--preset", "tiny-sharing", "--out", str(out), *SMOKE)
    assert again.returncode == 0, again.stderr


def test_resumed_recording_keeps_every_trajectory(run_copy: Path, tmp_path: Path) -> None:
    """The interrupted run logged trajectories at generations 0 and 1; the resumed recording
    holds them again (re-simulated) and generation 2's, as an uninterrupted run's does."""
    done = swarmtai("evolve", "--resume", str(run_copy), "--quiet")
    assert done.returncode == 0, done.stderr
    full = tmp_path / "full"
    ran = swarmtai("evolve", "--preset", "tiny-sharing", "--out", str(full), *SMOKE3)
    assert ran.returncode == 0, ran.stderr
    paths = "/trajectories/paths"
    assert logged_generations(run_copy / "run.rrd", paths) == [0, 1, 2]
    assert logged_generations(full / "run.rrd", paths) == [0, 1, 2]
    assert logged_generations(run_copy / "run.rrd") == [0, 1, 2]
    # and the run itself equals the uninterrupted one
    assert {
        k: v for k, v in tree(run_copy).items() if "run.rrd" not in k and "generations" not in k
    } == {k: v for k, v in tree(full).items() if "run.rrd" not in k and "generations" not in k}


# ---- bad input: one error line, exit 2 ------------------------------------------------------


def _genome_file(tmp_path: Path, text: str | bytes) -> Path:
    path = tmp_path / "g.json"
    path.write_bytes(text.encode() if isinstance(text, str) else text)
    return path


def _initial_genome() -> dict:
    return json.loads(Path("examples/sharing-initial.json").read_text())


@pytest.mark.parametrize(
    ("case", "needle"),
    [
        ("undecodable", "not UTF-8"),
        ("huge-int", "must lie in"),
        ("huge-weight", "too large"),
        ("deep", "nested too deeply"),
        ("pipe", "not a regular file"),
        ("folder", "not a regular file"),
    ],
)
def test_bad_genome_files(tmp_path: Path, case: str, needle: str) -> None:
    genome = _initial_genome()
    if case == "undecodable":
        path = _genome_file(tmp_path, b'{"format": "\xff\xfe"}')
    elif case == "huge-int":
        text = json.dumps(genome).replace('"id": 3,', '"id": ' + "9" * 400 + ",", 1)
        path = _genome_file(tmp_path, text)
    elif case == "huge-weight":
        genome["connections"][0]["weight"] = int("9" * 400)
        path = _genome_file(tmp_path, json.dumps(genome))
    elif case == "deep":
        path = _genome_file(tmp_path, "[" * 100_000 + "]" * 100_000)
    elif case == "pipe":
        path = tmp_path / "pipe.json"
        os.mkfifo(path)
    else:
        path = tmp_path / "dir.json"
        path.mkdir()
    done = swarmtai("evaluate", str(path), "--task", "sharing", "--steps", "5")
    refused(done, needle)


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--seed", "-1"], "--seed"),
        (["--trials", "10000000"], "--trials"),
        (["--steps", "100000000"], "--steps"),
        (["--trials", "100000", "--steps", "1000000", "--trace", "t.npz"], "memory"),
        (["--trace", "."], "is a folder"),
        (["--trace", "nowhere/t.npz"], "does not exist"),
    ],
)
def test_bad_evaluate_options(tmp_path: Path, args: list[str], needle: str) -> None:
    genome = Path("examples/sharing-initial.json").resolve()
    done = swarmtai("evaluate", str(genome), "--task", "sharing", *args, cwd=tmp_path)
    refused(done, needle)


def test_a_huge_heading_is_refused(tmp_path: Path) -> None:
    poses = tmp_path / "p.json"
    rows = [[0.5, 0.5, 1e308]] + [[x, y, 0.0] for x, y in ((-1, -1), (-1, 1), (1, -1), (1, 1))]
    poses.write_text(json.dumps({"robots": rows}))
    done = swarmtai(
        "evaluate", "examples/sharing-initial.json", "--task", "sharing", "--poses", str(poses),
        "--json",
    )  # fmt: skip
    refused(done, "headings")


@pytest.mark.parametrize(
    ("override", "needle"),
    [
        ("sim.dt=inf", "sim.dt"),
        ("sim.dt=nan", "sim.dt"),
        ("neat.population=100000", "checkpoints"),
        ("run.trials=10000000", "run.trials"),
        ("sim.steps=100000000", "sim.steps"),
        ("neat.c3=1e300", "neat.c3"),
    ],
)
def test_nonsense_values_are_refused(tmp_path: Path, override: str, needle: str) -> None:
    done = swarmtai("evolve", "--preset", "tiny-sharing", "--set", override, cwd=tmp_path)
    refused(done, needle)
    assert list(tmp_path.iterdir()) == []


def test_replay_and_report_paths(tmp_path: Path, interrupted_run: Path) -> None:
    refused(swarmtai("replay", str(tmp_path / "nope"), "--rrd", "x.rrd"), "does not exist")
    refused(swarmtai("replay", str(interrupted_run), "--rrd", str(tmp_path)), "is a folder")
    (tmp_path / "report.txt").write_text("keep")
    refused(
        swarmtai("report", str(interrupted_run.parent), "--out", str(tmp_path / "report.txt")),
        "is a file",
    )
    assert (tmp_path / "report.txt").read_text() == "keep"


def test_out_below_a_file_or_unwritable(tmp_path: Path) -> None:
    (tmp_path / "file").write_text("x")
    refused(swarmtai("evolve", "--preset", "tiny-sharing", "--out", str(tmp_path / "file" / "r")))
    locked = tmp_path / "ro"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        done = swarmtai("evolve", "--preset", "tiny-sharing", "--out", str(locked / "r"))
        if os.geteuid() != 0:  # root may write anywhere
            refused(done)
    finally:
        locked.chmod(0o700)


def test_files_keep_the_users_umask(tmp_path: Path) -> None:
    out = tmp_path / "run"
    done = subprocess.run(
        ["sh", "-c", f"umask 022 && {sys.executable} -m swarmtai.cli evolve --preset tiny-sharing"
         f" --out {out} --generations 1 --quiet"],
        capture_output=True, text=True,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    for name in ("config.toml", "checkpoint.json", "generations.jsonl"):
        assert stat.S_IMODE((out / name).stat().st_mode) == 0o644, name


def test_marker_and_config_travel_together(run_copy: Path) -> None:
    """A budget extended the way a sweep does it (config and marker rewritten together) is
    accepted; the marker alone makes a folder a run."""
    text = (run_copy / "config.toml").read_text().replace("generations = 3", "generations = 4")
    write_run_config(run_copy, text)
    done = swarmtai("evolve", "--resume", str(run_copy), "--quiet")
    assert done.returncode == 0, done.stderr
    (run_copy / ".swarmtai-run").unlink()
    refused(swarmtai("evolve", "--resume", str(run_copy), "--quiet"), "not a swarmtai run")


def test_overwrite_of_a_run_in_use_touches_nothing(run_copy: Path) -> None:
    """--overwrite of a run another process holds is refused, and that run's files stay, even
    when it has not finished a generation yet (no checkpoint)."""
    (run_copy / "checkpoint.json").unlink()
    with lock_holder(run_copy):
        before = tree(run_copy)
        done = swarmtai(
            "evolve", "--preset", "tiny-sharing", "--out", str(run_copy), "--overwrite", *SMOKE
        )
        refused(done, "is in use by process")
        assert tree(run_copy) == before
