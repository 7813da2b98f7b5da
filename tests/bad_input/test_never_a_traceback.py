"""Property: for any genome file, poses file, ``--set`` override or checkpoint mutation, the CLI
either succeeds or prints one ``error:`` line and exits with code 2 - never a traceback - and
no file outside the run directory changes."""

from __future__ import annotations

import contextlib
import copy
import io
import json
import shutil
import tempfile
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from swarmtai.cli import main
from tests.bad_input.test_safety import tree

GENOME = json.loads(Path("examples/sharing-initial.json").read_text())

nasty_scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(10**6), max_value=10**6),
    st.sampled_from([10**400, -(10**400), 2**31, 2**63, -1, 0]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8),
)
nasty = st.recursive(
    nasty_scalars,
    lambda inner: st.one_of(
        st.lists(inner, max_size=3), st.dictionaries(st.text(max_size=5), inner, max_size=3)
    ),
    max_leaves=6,
)


def run_cli(argv: list[str]) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of the CLI run in-process; any other exception fails."""
    out, err = io.StringIO(), io.StringIO()
    code = 0
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            main(argv)
        except SystemExit as stop:
            code = int(stop.code or 0)
    return code, out.getvalue(), err.getvalue()


def check_outcome(code: int, stdout: str, stderr: str) -> None:
    assert "Traceback" not in stderr
    if code == 0:
        return
    assert code == 2, (code, stderr)
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert lines[0].startswith("error: "), stderr


def mutate(doc: Any, path: list[Any], value: Any, delete: bool) -> Any:
    """``doc`` with the element at ``path`` (indices taken modulo the sizes) replaced or
    deleted."""
    doc = copy.deepcopy(doc)
    node = doc
    for step in path[:-1]:
        if isinstance(node, dict) and node:
            node = node[sorted(node)[step % len(node)]]
        elif isinstance(node, list) and node:
            node = node[step % len(node)]
        else:
            return value
    last = path[-1]
    if isinstance(node, dict) and node:
        key = sorted(node)[last % len(node)]
        if delete:
            del node[key]
        else:
            node[key] = value
    elif isinstance(node, list) and node:
        if delete:
            del node[last % len(node)]
        else:
            node[last % len(node)] = value
    return doc


paths = st.lists(st.integers(min_value=0, max_value=200), min_size=1, max_size=4)
SETTINGS = settings(
    max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True
)


@SETTINGS
@given(path=paths, value=nasty, delete=st.booleans())
def test_any_genome_file(path: list[int], value: Any, delete: bool) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        genome = Path(tmp) / "g.json"
        genome.write_text(json.dumps(mutate(GENOME, path, value, delete)))
        code, out, err = run_cli(
            ["evaluate", str(genome), "--task", "sharing", "--steps", "5", "--trials", "1",
             "--json"]
        )  # fmt: skip
        check_outcome(code, out, err)
        if code == 0:
            json.loads(out)  # valid JSON, no NaN


@SETTINGS
@given(rows=st.lists(st.lists(nasty_scalars, min_size=0, max_size=4), max_size=6))
def test_any_poses_file(rows: list[list[Any]]) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        poses = Path(tmp) / "p.json"
        poses.write_text(json.dumps({"robots": rows}))
        code, out, err = run_cli(
            ["evaluate", "examples/sharing-initial.json", "--task", "sharing", "--poses",
             str(poses), "--steps", "5", "--trials", "1", "--json"]
        )  # fmt: skip
        check_outcome(code, out, err)
        if code == 0:
            json.loads(out)


KEYS = [
    "run.trials", "run.generations", "run.robots", "run.placements", "run.seed", "run.task",
    "neat.population", "neat.c3", "neat.threshold", "neat.stagnation_rule", "neat.elitism",
    "search.mode", "search.k", "search.rho", "search.behaviour",
    "sim.dt", "sim.steps", "sim.charge_distance", "sim.sensor_period", "sim.collision",
    "sim.arena_half", "sim.robot_rays", "sim.wall_margin", "sim.charge_delay",
    "sim.charge_select", "sim.charging_input", "sim.energy_order", "sim.revive",
    "sim.station_ray_start", "log.trajectories_every", "nosuch.key",
]  # fmt: skip
VALUES = st.one_of(
    st.sampled_from(["inf", "nan", "-1", "0", "1", "3", "1e308", "9" * 400, "true", '"x"',
                     "[1, 2]", "{a = 1}", "0.5", "slide", '"shared"', "", "'", "=", "still",
                     "charged", "together", "false", "-2"]),
    st.text(max_size=6),
)  # fmt: skip


@SETTINGS
@given(key=st.sampled_from(KEYS), value=VALUES)
def test_any_override(key: str, value: str) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        out_dir = Path(tmp) / "run"
        code, out, err = run_cli(
            ["evolve", "--preset", "tiny-sharing", "--set", f"{key}={value}", "--out",
             str(out_dir), "--generations", "1", "--population", "6", "--quiet",
             "--set", "sim.steps=20", "--set", "run.trials=1", "--set", "log.rerun=false"]
        )  # fmt: skip
        check_outcome(code, out, err)
        assert sorted(p.name for p in Path(tmp).iterdir()) in ([], ["run"])


@pytest.fixture(scope="module")
def stopped_run(tmp_path_factory) -> Path:
    from swarmtai.runs import FAULT_ENV
    from tests.bad_input.test_safety import SMOKE3
    from tests.test_evolve import swarmtai

    out = tmp_path_factory.mktemp("stopped") / "run"
    args = ["evolve", "--preset", "tiny-sharing", "--out", str(out), *SMOKE3]
    done = swarmtai(*args, "--set", "log.rerun=false", env={FAULT_ENV: "2:population"})
    assert done.returncode == -9
    return out


@SETTINGS
@given(path=paths, value=nasty, delete=st.booleans())
def test_any_checkpoint_mutation(
    stopped_run: Path, path: list[int], value: Any, delete: bool
) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        (root / "neighbour.txt").write_text("untouched")
        run = root / "run"
        shutil.copytree(stopped_run, run)
        checkpoint = json.loads((run / "checkpoint.json").read_text())
        (run / "checkpoint.json").write_text(json.dumps(mutate(checkpoint, path, value, delete)))
        outside = {k: v for k, v in tree(root).items() if not k.startswith("run/")}
        code, out, err = run_cli(["evolve", "--resume", str(run), "--quiet"])
        check_outcome(code, out, err)
        assert {k: v for k, v in tree(root).items() if not k.startswith("run/")} == outside


@pytest.fixture(scope="module")
def finished_runs(tmp_path_factory) -> Path:
    """A folder holding one finished 2-generation tiny-sharing run."""
    root = tmp_path_factory.mktemp("finished") / "runs"
    code, _, err = run_cli(
        ["evolve", "--preset", "tiny-sharing", "--out", str(root / "run"), "--generations", "2",
         "--quiet", "--set", "log.rerun=false"]
    )  # fmt: skip
    assert code == 0, err
    return root


def _place(root: Path, runs: Path, name: str) -> str:
    """A path argument by kind: the runs folder, the run, a genome, a garbage file, a user's
    folder, a missing path, an over-long name, or the empty string."""
    if name == "runs":
        return str(runs)
    if name == "run":
        return str(runs / "run")
    if name == "genome":
        return "examples/sharing-initial.json"
    if name == "garbage":
        (root / "garbage.json").write_text("{not json")
        return str(root / "garbage.json")
    if name == "users":
        (root / "users").mkdir(exist_ok=True)
        (root / "users" / "thesis.tex").write_text("mine")
        return str(root / "users")
    if name == "long":
        return str(root / ("x" * 300))
    if name == "empty":
        return ""
    return str(root / name)  # a new path


PLACES = st.sampled_from(["runs", "run", "genome", "garbage", "users", "long", "empty", "new"])
NUMBERS = st.sampled_from(["0", "1", "2", "-1", "99", "1e3", "x", "", "9" * 30, "1000000000"])


def _check_untouched(root: Path, runs: Path, before: dict[str, str], argv: list[str]) -> None:
    code, out, err = run_cli(argv)
    check_outcome(code, out, err)
    assert tree(runs) == before  # a run is never written by report, replay or reproduce
    if code != 0:  # a refusal leaves nothing behind but what the test itself made
        made = {"garbage.json", "users"}
        assert {p.name for p in root.iterdir()} <= made, sorted(p.name for p in root.iterdir())


@SETTINGS
@given(target=PLACES, out=PLACES, unfinished=st.booleans())
def test_any_report_arguments(finished_runs: Path, target: str, out: str, unfinished: bool) -> None:
    before = tree(finished_runs)
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        argv = [
            "report",
            _place(root, finished_runs, target),
            "--out",
            _place(root, finished_runs, out),
        ]
        _check_untouched(root, finished_runs, before, argv + ["--unfinished"] * unfinished)


@SETTINGS
@given(
    target=PLACES,
    rrd=PLACES,
    options=st.lists(
        st.tuples(st.sampled_from(["--generation", "--trials", "--seed", "--steps", "--task"]),
                  st.one_of(NUMBERS, st.sampled_from(["sharing", "aggregation", "nope"]))),
        max_size=3,
    ),
    best=st.booleans(),
)  # fmt: skip
def test_any_replay_arguments(
    finished_runs: Path, target: str, rrd: str, options: list[tuple[str, str]], best: bool
) -> None:
    before = tree(finished_runs)
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        argv = ["replay", _place(root, finished_runs, target), "--rrd"]
        argv.append(_place(root, finished_runs, rrd).replace("new", "new.rrd"))
        argv += [x for pair in options for x in pair] + ["--best"] * best
        if not any(k == "--steps" for k, _ in options):
            argv += ["--steps", "5"]  # a replay that is accepted stays short
        _check_untouched(root, finished_runs, before, argv)


@SETTINGS
@given(
    out=PLACES,
    options=st.lists(
        st.tuples(st.sampled_from(["--study", "--seeds", "--presets", "--cpus-per-run",
                                   "--gpus-per-run", "--arch"]),
                  st.one_of(NUMBERS, st.sampled_from(["quick", "paper", "medium", "huge",
                                                      "tiny-sharing", "nope", "cuda", "0.5"]))),
        max_size=3,
    ),
)  # fmt: skip
def test_any_reproduce_arguments(
    finished_runs: Path, out: str, options: list[tuple[str, str]]
) -> None:
    """Everything up to the sweep: the sweep itself (tested in test_sweep) is replaced by one
    that records what it was asked and fails the way a failed run does."""
    import swarmtai.sweep
    from swarmtai.errors import SwarmtaiError

    def no_sweep(*args: Any, **kwargs: Any) -> list[Any]:
        raise SwarmtaiError("a run of the sweep failed: (not run in this test)")

    before = tree(finished_runs)
    with tempfile.TemporaryDirectory() as tmp, pytest.MonkeyPatch.context() as patch:
        patch.setattr(swarmtai.sweep, "sweep", no_sweep)
        root = Path(tmp)
        argv = ["reproduce", "--quiet", "--out", _place(root, finished_runs, out)]
        argv += [x for pair in options for x in pair]
        code, stdout, err = run_cli(argv)
        check_outcome(code, stdout, err)
        assert tree(finished_runs) == before
