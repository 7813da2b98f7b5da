"""Replays, the report and the notebooks, on small runs made here (issue: inspect and analyse)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from swarmtai.config import build_config
from swarmtai.evolve import evolve
from tests.test_cli import run_cli

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
TINY = [
    "neat.population=10",
    "run.trials=2",
    "run.post_trials=2",
    "sim.steps=300",
    "run.generations=3",
]


@pytest.fixture(scope="module")
def runs_root(tmp_path_factory, taichi_cpu) -> Path:
    """2 methods x 2 seeds for each task, 3 generations each."""
    root = tmp_path_factory.mktemp("runs")
    for task, methods in (
        ("aggregation", ["aggregation-fit", "aggregation-ns-cmcl"]),
        ("sharing", ["sharing-fit", "sharing-pmcns"]),
    ):
        for preset in methods:
            for seed in (0, 1):
                config = build_config(preset, [*TINY, "log.rerun=false"], {"run.seed": seed})
                evolve(config, root / task / f"{preset}-s{seed}")
    return root


def entity_rows(path: Path) -> dict[str, int]:
    from rerun.chunk import RrdReader

    rows: dict[str, int] = {}
    for chunk in RrdReader(str(path)).stream().to_chunks():
        rows[str(chunk.entity_path)] = rows.get(str(chunk.entity_path), 0) + chunk.num_rows
    return rows


def test_replay_of_a_run(capsys, runs_root: Path, tmp_path: Path) -> None:
    run_dir = runs_root / "sharing" / "sharing-pmcns-s0"
    out = tmp_path / "replay.rrd"
    args = ["replay", str(run_dir), "--best", "--trials", "2", "--steps", "120", "--rrd", str(out)]
    code, stdout, err = run_cli(capsys, *args)
    assert code == 0, err
    assert "open with: rerun" in stdout
    rows = entity_rows(out)
    for k in (0, 1):
        assert rows[f"/trial_{k}/arena/robots"] == 121  # start state + 120 steps
        assert rows[f"/trial_{k}/arena/headings"] == 121
        assert rows[f"/trial_{k}/energy/robot_4"] == 121
        assert rows[f"/trial_{k}/outputs/robot_0/stop"] == 120
        assert rows[f"/trial_{k}/inputs/robot_2/station_7"] == 120
        assert rows[f"/trial_{k}/charging/robot_0"] == 120
        assert f"/trial_{k}/arena/trails" in rows
        assert rows[f"/trial_{k}/arena/station"] == 1
    assert "/trial_2/arena/robots" not in rows


def test_report_leaves_unfinished_runs_out_unless_asked(capsys, tmp_path: Path) -> None:
    root = tmp_path / "runs"
    for seed in (0, 1):
        config = build_config(
            "tiny-sharing", ["run.generations=2", "log.rerun=false"], {"run.seed": seed}
        )
        evolve(config, root / f"tiny-sharing-s{seed}")
    text = (root / "tiny-sharing-s1" / "config.toml").read_text()
    (root / "tiny-sharing-s1" / "config.toml").write_text(
        text.replace("generations = 2", "generations = 5")
    )  # as if the run had been stopped after 2 of 5 generations
    code, _, err = run_cli(capsys, "report", str(root), "--out", str(tmp_path / "a"))
    assert code == 0, err
    report = (tmp_path / "a" / "report.md").read_text()
    assert "PMCNS-simple: 1 run" in report
    assert "Unfinished runs, left out: tiny-sharing-s1 (2 of 5 generations)." in report
    args = ("report", str(root), "--out", str(tmp_path / "b"), "--unfinished")
    code, _, err = run_cli(capsys, *args)
    assert code == 0, err
    assert "PMCNS-simple: 2 runs" in (tmp_path / "b" / "report.md").read_text()


def test_replay_of_a_20_robot_run_uses_20_robots(capsys, tmp_path: Path) -> None:
    run_dir = tmp_path / "big"
    config = build_config(
        "smoke-aggregation", ["run.generations=1", "run.robots=20", "log.rerun=false"]
    )
    evolve(config, run_dir)
    out = tmp_path / "big.rrd"
    args = ["replay", str(run_dir), "--trials", "1", "--steps", "10", "--rrd", str(out)]
    code, _, err = run_cli(capsys, *args)
    assert code == 0, err
    rows = entity_rows(out)
    assert rows["/trial_0/energy/robot_19"] == 11  # 20 robots: 0..19, start + 10 steps
    assert "/trial_0/energy/robot_20" not in rows
    # every arena frame holds 20 discs
    assert rows["/trial_0/arena/robots"] == 11


def test_replay_of_a_genome_file(capsys, tmp_path: Path) -> None:
    genome = Path(__file__).resolve().parents[1] / "examples" / "aggregation-initial.json"
    out = tmp_path / "g.rrd"
    args = ["replay", str(genome), "--task", "aggregation", "--steps", "50", "--rrd", str(out)]
    code, _, err = run_cli(capsys, *args)
    assert code == 0, err
    rows = entity_rows(out)
    assert rows["/trial_0/arena/robots"] == 51
    assert rows["/trial_0/inputs/robot_6/count"] == 50
    assert "/trial_0/arena/station" not in rows


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--generation", "7"], "has generations 0..2, not 7"),
        (["--generation", "1", "--best"], "not both"),
        (["--task", "aggregation"], "is a sharing run"),
    ],
)
def test_replay_errors(capsys, runs_root: Path, tmp_path: Path, args, message) -> None:
    out = tmp_path / "x.rrd"
    run_dir = runs_root / "sharing" / "sharing-fit-s0"
    code, _, err = run_cli(capsys, "replay", str(run_dir), *args, "--rrd", str(out))
    assert code == 2
    assert message in err
    assert not out.exists()


def test_the_replay_target_of_a_run_and_of_a_genome_file(runs_root: Path, tmp_path: Path) -> None:
    """What ``replay`` re-simulates, as a notebook gets it: by default the generation whose best
    post-evaluated highest, under the run's task and physics; a genome file under its task."""
    import json

    from swarmtai.errors import SwarmtaiError
    from swarmtai.neat.genome_json import genome_to_dict
    from swarmtai.replay import replay_target
    from swarmtai.runs.read import load_run

    run_dir = runs_root / "sharing" / "sharing-fit-s0"
    run = load_run(run_dir)
    chosen = replay_target(run_dir)
    top = int(np.argmax(run.column("post_fitness")))
    assert chosen.title == f"sharing-fit seed 0, generation {top}"
    assert chosen.genome == run.best_genome(top)
    assert (chosen.task.name, chosen.params.steps) == ("sharing", run.config["sim"]["steps"])
    assert replay_target(run_dir, generation=1, steps=40).params.steps == 40
    genome_file = tmp_path / "g.json"
    genome_file.write_text(json.dumps(genome_to_dict(run.best_genome(0))))
    loose = replay_target(genome_file, task_name="sharing")
    assert (loose.title, loose.trial_mean, loose.params.steps) == ("g", "harmonic", 2500)
    with pytest.raises(SwarmtaiError, match="needs --task"):
        replay_target(genome_file)
    with pytest.raises(SwarmtaiError, match="need a run directory"):
        replay_target(genome_file, task_name="sharing", best=True)
    with pytest.raises(SwarmtaiError, match="does not exist"):
        replay_target(tmp_path / "nothing")


def test_report_writes_figures_and_tables(capsys, runs_root: Path, tmp_path: Path) -> None:
    out = tmp_path / "report"
    code, _, err = run_cli(capsys, "report", str(runs_root), "--out", str(out))
    assert code == 0, err
    names = {p.name for p in out.iterdir()}
    for task in ("aggregation", "sharing"):
        assert {f"{task}-fitness.png", f"{task}-boxplot.png"} <= names
        assert {
            f"{task}-{t}.csv"
            for t in (
                "highest",
                "mann-whitney",
                "complexity",
                "complexity-tests",
            )
        } <= names
        # 2 runs against 2 can never reach p < 0.05 (2 / C(4, 2) = 0.33): no per-generation
        # tests, and the report says why instead of drawing an empty figure
        assert f"{task}-mann-whitney-generations.png" not in names
        assert f"{task}-mann-whitney-generations.csv" not in names
    for task, behaviours, methods in (
        ("aggregation", ["cm"], ["Fit", "NS-cmcl"]),
        ("sharing", ["extra", "simple"], ["Fit", "PMCNS-simple"]),  # b_extra as in Fig. 9, 12
    ):
        for b in behaviours:
            assert f"{task}-som-{b}.csv" in names
            assert {f"{task}-som-{b}-{m}.png" for m in methods} <= names
    assert {"sharing-exploration-Fit.png", "sharing-exploration-PMCNS-simple.png"} <= names
    assert (out / "sharing-fitness.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # the paper's sharing levels (Table 3), and one Mann-Whitney row per level and pair
    levels = (out / "sharing-complexity.csv").read_text().splitlines()
    assert [row.split(",")[0] for row in levels[1:]] == ["0.2", "0.4", "0.6", "0.8", "0.9"]
    tests = (out / "sharing-complexity-tests.csv").read_text().splitlines()
    assert tests[0] == "reading,fitness level,method A,method B,U of method A,p-value,note"
    assert [row.split(",")[0] for row in tests[1:]] == ["best"] * 5 + ["all"] * 5  # both readings
    assert [row.split(",")[2:4] for row in tests[1:]] == [["PMCNS-simple", "Fit"]] * 10
    assert all(row.split(",")[4:6] == ["", ""] for row in tests[1:])  # never a test on 2 vs 2
    assert (
        (out / "sharing-complexity-all.csv")
        .read_text()
        .splitlines()[0]
        .startswith("fitness level,Fit runs,Fit generation,Fit complexity,")
    )
    report = (out / "report.md").read_text()
    assert "No per-generation tests: no pair of methods has runs enough" in report
    assert "fitness in evolution (the harmonic mean of the run's trials)" in report
    assert "Highest post-evaluated fitness per run" in report
    som = np.loadtxt(out / "aggregation-som-cm.csv", delimiter=",", skiprows=1)
    assert som[:, 1].sum() == pytest.approx(100.0)
    assert som[:, 2].sum() == pytest.approx(100.0)
    highest = (out / "sharing-highest.csv").read_text().splitlines()
    assert highest[0] == "method,runs,median,mean,max"
    assert highest[1].startswith("Fit,2,")
    assert "## sharing" in (out / "report.md").read_text()


@pytest.fixture(scope="module")
def packed_root(runs_root: Path, tmp_path_factory) -> Path:
    """The same runs, packed (swarmtai pack)."""
    import shutil

    from swarmtai.runs.compact import pack_runs

    root = tmp_path_factory.mktemp("packed") / "runs"
    shutil.copytree(runs_root, root, ignore=shutil.ignore_patterns(".swarmtai.lock"))
    assert all(packed for _, packed in pack_runs(root))
    return root


@pytest.mark.parametrize("path", sorted(NOTEBOOKS.glob("*.ipynb")), ids=lambda p: p.stem)
def test_every_notebook_cell_has_its_own_id(path: Path) -> None:
    """nbformat 4.5 requires a cell id; a cell without one is given a random id on every read
    (and a warning), so the committed file would change each time a user opens and saves it."""
    notebook = json.loads(path.read_text())
    assert (notebook["nbformat"], notebook["nbformat_minor"]) >= (4, 5)
    ids = [cell.get("id") for cell in notebook["cells"]]
    assert None not in ids
    assert len(set(ids)) == len(ids)


@pytest.mark.parametrize(
    ("name", "packed"),
    [
        ("aggregation", False),
        ("sharing", False),
        ("archive", False),
        ("sharing", True),
        ("archive", True),
    ],
)
def test_notebooks_execute(
    runs_root: Path, packed_root: Path, name: str, packed: bool, monkeypatch
) -> None:
    import nbformat
    from nbclient import NotebookClient

    if packed:  # the notebooks read packed runs as they read loose ones
        runs_root = packed_root

    notebook = nbformat.read(NOTEBOOKS / f"{name}.ipynb", as_version=4)
    assert all(
        not c.get("outputs") for c in notebook.cells if c.cell_type == "code"
    )  # committed clean
    task_dir = "aggregation" if name == "aggregation" else "sharing"
    monkeypatch.setenv("SWARMTAI_RUNS", str(runs_root / task_dir))
    monkeypatch.setenv("SWARMTAI_RUN", str(runs_root / "sharing" / "sharing-pmcns-s1"))
    client = NotebookClient(
        notebook,
        timeout=300,
        kernel_name="python3",
        resources={"metadata": {"path": str(NOTEBOOKS)}},
    )
    client.execute()
    outputs = [o for c in notebook.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.get("output_type") == "error"]
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert images  # the figures were drawn
    text = json.dumps([o.get("data", {}) for o in outputs])
    if name != "archive":
        assert "p-value" in text  # the Mann-Whitney table was printed
        assert "| method | run | seed | generations |" in text  # every run listed, none dropped
    else:  # the best genome evaluated again under every measure (api.evaluate)
        assert "b_state-count (" in text
        assert "b_average-state (" in text
