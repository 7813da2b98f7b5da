"""Bad input found by the data-safety corpus after 0.1: each case is one ``error:`` line with
exit code 2, and every file involved is byte-identical afterwards; a refused report creates no
folder (README, "Your data is safe")."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from tests.bad_input.test_safety import interrupted_run, run_copy, tree  # noqa: F401 (fixtures)
from tests.test_cli import EXAMPLES, run_cli

QUICK = ["--generations", "2", "--quiet", "--set", "log.rerun=false"]


def refused(capsys, *args: str, needle: str) -> None:
    code, _, err = run_cli(capsys, *args)
    assert code == 2, (code, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ")
    assert needle in lines[0], lines[0]


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory, taichi_cpu) -> Path:
    """A 2-generation tiny-sharing run."""
    out = tmp_path_factory.mktemp("base") / "run"
    from swarmtai.cli import main

    code = 0
    try:
        main(["evolve", "--preset", "tiny-sharing", "--out", str(out), *QUICK])
    except SystemExit as done:
        code = int(done.code or 0)
    assert code == 0
    assert (out / "checkpoint.json").is_file()
    return out


def test_a_preset_section_that_is_not_a_table(capsys, tmp_path, monkeypatch) -> None:
    """``run = 5`` with an override or a shortcut: the section is named, no TypeError."""
    presets = tmp_path / "experiments.toml"
    presets.write_text("[mine]\nrun = 5\n")
    monkeypatch.setenv("SWARMTAI_EXPERIMENTS", str(presets))
    out = tmp_path / "r"
    for extra in (["--set", "run.post_trials=2"], ["--seed", "3"], ["--generations", "2"]):
        refused(capsys, "evolve", "--preset", "mine", "--out", str(out), *extra, needle="[run]")
    assert not out.exists()


def test_two_values_for_one_key(capsys, tmp_path) -> None:
    out = tmp_path / "r"
    args = ["evolve", "--preset", "tiny-sharing", "--out", str(out), "--quiet"]
    refused(capsys, *args, "--population", "10", "--set", "neat.population=12", needle="give one")
    refused(capsys, *args, "--set", "run.seed=1", "--set", "run.seed=2", needle="both set run.seed")
    assert not out.exists()


def test_a_preset_name_too_long_for_a_file(capsys, tmp_path, monkeypatch) -> None:
    name = "a" * 300
    presets = tmp_path / "experiments.toml"
    presets.write_text(f'[{name}]\nrun = {{ task = "sharing" }}\n')
    monkeypatch.setenv("SWARMTAI_EXPERIMENTS", str(presets))
    monkeypatch.chdir(tmp_path)
    refused(capsys, "evolve", "--preset", name, needle="at most 100")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["experiments.toml"]  # no runs/


def test_replay_of_records_without_post_fitness(capsys, finished_run, tmp_path) -> None:
    run = tmp_path / "run"
    shutil.copytree(finished_run, run)
    path = run / "generations.jsonl"
    rows = [json.loads(line) for line in path.read_text().splitlines()]
    rows = [{k: v for k, v in r.items() if k != "post_fitness"} for r in rows]
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))
    before = tree(run)
    refused(capsys, "replay", str(run), "--rrd", str(tmp_path / "x.rrd"), needle="post_fitness")
    assert tree(run) == before
    assert not (tmp_path / "x.rrd").exists()


def _break(runs: Path, how: str) -> None:
    if how == "foreign-config":
        other = runs / "other-tool"
        other.mkdir()
        (other / "config.toml").write_text("[tool]\nname = 'not ours'\n")
    elif how == "late-start":
        path = runs / "run" / "generations.jsonl"
        rows = [json.loads(line) for line in path.read_text().splitlines()]
        path.write_text(
            "".join(json.dumps({**r, "generation": r["generation"] + 5}) + "\n" for r in rows)
        )
    elif how == "garbage-archive":
        (runs / "run" / "archive.npz").write_bytes(b"garbage")
    elif how == "not-an-object":  # a whole line of JSON that is no record, mid-file
        path = runs / "run" / "generations.jsonl"
        lines = path.read_text().splitlines(keepends=True)
        path.write_text(lines[0] + "[1, 2]\n" + "".join(lines[1:]))
    elif how == "truncated-population":  # read only when the tables are made
        path = runs / "run" / "population" / "gen-0001.npz"
        path.write_bytes(path.read_bytes()[:100])
    elif how == "missing-population":
        (runs / "run" / "population" / "gen-0001.npz").unlink()


@pytest.mark.parametrize(
    ("how", "needle"),
    [
        ("foreign-config", "not a swarmtai run's configuration"),
        ("late-start", "is generation 5, not 0"),
        ("garbage-archive", "not a valid .npz file"),
        ("not-an-object", "line 2 is not a JSON object"),
        ("truncated-population", "gen-0001.npz: not a valid .npz file"),
        ("missing-population", "gen-0001.npz"),
    ],
)
def test_report_refuses_unreadable_runs_and_leaves_no_folder(
    capsys, finished_run, tmp_path, how: str, needle: str
) -> None:
    runs = tmp_path / "runs"
    shutil.copytree(finished_run, runs / "run")
    _break(runs, how)
    before = tree(runs)
    refused(capsys, "report", str(runs), "--out", str(tmp_path / "REP"), needle=needle)
    assert tree(runs) == before
    assert not (tmp_path / "REP").exists()  # no folder, no marker, no half of a report


def test_report_with_nothing_finished_leaves_no_folder(capsys, tmp_path) -> None:
    (tmp_path / "runs").mkdir()
    refused(capsys, "report", str(tmp_path / "runs"), "--out", str(tmp_path / "REP"), needle="")
    assert not (tmp_path / "REP").exists()


def test_resume_keeps_a_stray_file_it_did_not_write(capsys, run_copy) -> None:  # noqa: F811
    """An interrupted run resumed (which removes what it wrote after its checkpoint): a
    ``population/gen-abc.npz`` of the user's is neither parsed nor removed."""
    run = run_copy
    stray = run / "population" / "gen-abc.npz"
    stray.write_bytes(b"mine")
    code, _, err = run_cli(capsys, "evolve", "--resume", str(run))
    assert code == 0, err
    assert stray.read_bytes() == b"mine"


@pytest.mark.parametrize(
    ("edit", "needle"),
    [
        (lambda g: g["nodes"][0].update(steepness=2.0), "an input node"),
        (lambda g: g["nodes"][26].update(steepness=1e308), "within +-1000"),
        (lambda g: g["nodes"][27].update(steepness=-1e308), "within +-1000"),
    ],
)
def test_genome_values_that_would_be_ignored_or_overflow(capsys, tmp_path, edit, needle) -> None:
    obj = json.loads((EXAMPLES / "sharing-handmade.json").read_text())
    edit(obj)
    genome = tmp_path / "g.json"
    genome.write_text(json.dumps(obj))
    refused(capsys, "evaluate", str(genome), "--task", "sharing", "--trials", "1", needle=needle)


def test_resume_refuses_a_population_of_another_task(capsys, run_copy) -> None:  # noqa: F811
    """A sharing run whose checkpoint holds a 17-input (aggregation) population: refused
    before the lock, the recording or anything else is touched."""
    path = run_copy / "checkpoint.json"
    checkpoint = json.loads(path.read_text())
    checkpoint["population"]["inputs"] = 17
    path.write_text(json.dumps(checkpoint))
    before = tree(run_copy)
    refused(capsys, "evolve", "--resume", str(run_copy), needle="inputs")
    assert tree(run_copy) == before


def test_reproduce_refuses_a_folder_of_the_users(capsys, tmp_path) -> None:
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("my notes")
    before = tree(mine)
    refused(
        capsys, "reproduce", "--presets", "tiny-sharing", "--seeds", "1", "--out", str(mine),
        needle="not a reproduction's (notes.txt)",
    )  # fmt: skip
    assert tree(mine) == before
    assert sorted(p.name for p in mine.iterdir()) == ["notes.txt"]


def test_a_sweep_of_billions_of_seeds_is_refused_before_anything(capsys, tmp_path) -> None:
    out = tmp_path / "sweep"
    refused(
        capsys,
        "sweep",
        "--preset",
        "tiny-sharing",
        "--seeds",
        "0-99999999999",
        "--out",
        str(out),
        needle="asks for 100000000000 seeds; a sweep takes at most 10000",
    )
    assert not out.exists()


def test_a_replay_too_large_for_the_memory_is_refused(capsys, finished_run, tmp_path) -> None:
    """20 trials x 5 robots x 1,000,001 traced steps: a trace of about 25 GB held three times,
    more than any machine this runs on has free; refused before a file is made."""
    before = tree(finished_run)
    rrd = tmp_path / "big.rrd"
    args = ["replay", str(finished_run), "--trials", "20", "--steps", "1000000", "--rrd", str(rrd)]
    refused(capsys, *args, needle="20 worlds x 5 robots x 1000000 traced steps needs about")
    assert tree(finished_run) == before
    assert not rrd.exists()


def test_presets_show_their_size_and_time(capsys) -> None:
    """sharing-fit: 400 x (200 x 10 + 100 post-evaluation) worlds x 2500 steps x 5 robots =
    10.5e9 robot-steps x 3e-7 s = 3150 s; aggregation-fit: 250 x 2100 x 2500 x 7 x 2e-7 s =
    1837.5 s."""
    code, out, _ = run_cli(capsys, "presets")
    assert code == 0
    rows = {line.split()[0]: line for line in out.splitlines()}
    assert (
        "400 gen x 200 genomes x 10 trials x 2500 steps   52m38s  Sharing, fitness"
        in (rows["sharing-fit"])
    )
    assert "250 gen x 200 genomes x 10 trials x 2500 steps   30m46s" in rows["aggregation-fit"]
    assert "10 gen x 100 genomes x 2 trials x 2500 steps" in rows["smoke-sharing"]
