"""The command line (README, "Command line"): evaluate's JSON and trace, bench's JSON, and one-line
errors with exit code 2."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from swarmtai.cli import main
from swarmtai.neat.genome_json import save_genome
from tests.genomes import always_stop

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run_cli(capsys, *args: str) -> tuple[int, str, str]:
    """Run the CLI in-process; return (exit code, stdout, stderr)."""
    code = 0
    try:
        main([*args])
    except SystemExit as exc:
        code = int(exc.code or 0)
    out, err = capsys.readouterr()
    return code, out, err


def test_evaluate_json_fields_sharing(capsys, taichi_cpu, tmp_path) -> None:
    genome = tmp_path / "stop.json"
    save_genome(genome, always_stop(26))
    code, out, err = run_cli(
        capsys, "evaluate", str(genome), "--task", "sharing", "--trials", "2", "--json"
    )
    assert code == 0, err
    report = json.loads(out)
    assert set(report) == {
        "task",
        "robots",
        "fitness",
        "trial_fitness",
        "behaviour",
        "survivors",
        "complexity",
    }
    assert report["fitness"] == pytest.approx(0.03998, rel=1e-12)
    assert report["trial_fitness"] == pytest.approx([0.03998, 0.03998], rel=1e-12)
    assert report["survivors"] == [0, 0]
    assert set(report["behaviour"]) == {"simple", "extra"}
    assert report["behaviour"]["simple"] == pytest.approx([0.0, 0.5])
    assert len(report["behaviour"]["extra"]) == 4
    assert report["complexity"] == 29


def test_evaluate_json_aggregation_with_poses_and_trace(capsys, taichi_cpu, tmp_path) -> None:
    poses = tmp_path / "poses.json"
    start = [[-1.0, -1.0, 0.0], [-0.5, -1.0, 1.0], [0.0, -1.0, 0.0], [0.5, -1.0, 0.0]]
    start += [[1.0, -1.0, 0.0], [-1.0, -0.5, 0.0], [1.0, 0.5, 0.0]]
    poses.write_text(json.dumps({"robots": start}))
    trace = tmp_path / "trace.npz"
    args = ["evaluate", str(EXAMPLES / "aggregation-initial.json"), "--task", "aggregation"]
    args += [
        "--trials",
        "2",
        "--steps",
        "100",
        "--poses",
        str(poses),
        "--trace",
        str(trace),
        "--json",
    ]
    code, out, err = run_cli(capsys, *args)
    assert code == 0, err
    report = json.loads(out)
    assert set(report["behaviour"]) == {"cm", "cl", "cmcl"}
    assert len(report["behaviour"]["cmcl"]) == 4  # 100 steps = 2 samples of cm + 2 of cl
    assert report["complexity"] == 71
    assert report["trial_fitness"][0] == report["trial_fitness"][1]  # same start, deterministic
    with np.load(trace) as t:
        assert t["pose"].shape == (2, 101, 7, 3)
        assert t["energy"].shape == (2, 101, 7)
        assert t["inputs"].shape == (2, 100, 7, 17)
        assert t["outputs"].shape == (2, 100, 7, 3)
        assert t["charging"].shape == (2, 100, 7)
        assert np.allclose(t["pose"][0, 0], start)


def test_evaluate_human_output(capsys, taichi_cpu) -> None:
    args = ["evaluate", str(EXAMPLES / "sharing-initial.json"), "--task", "sharing"]
    code, out, _ = run_cli(capsys, *args, "--trials", "2", "--steps", "60")
    assert code == 0
    assert out.splitlines()[0].startswith("sharing: fitness ")
    assert "complexity: 107" in out


@pytest.fixture
def files(tmp_path) -> dict[str, str]:
    bad_json = tmp_path / "bad.json"
    bad_json.write_text("{nope")
    bad_genome = tmp_path / "nan.json"
    obj = json.loads((EXAMPLES / "sharing-initial.json").read_text())
    obj["connections"][3]["dst"] = 999
    bad_genome.write_text(json.dumps(obj))
    bad_poses = tmp_path / "poses.json"
    bad_poses.write_text(json.dumps({"robots": [[0, 0, 0]]}))
    return {
        "bad_json": str(bad_json),
        "bad_genome": str(bad_genome),
        "bad_poses": str(bad_poses),
        "good": str(EXAMPLES / "sharing-initial.json"),
        "trace": str(tmp_path / "out.npz"),
    }


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["evaluate", "{bad_json}", "--task", "sharing"], "not valid JSON"),
        (["evaluate", "{bad_genome}", "--task", "sharing"], "unknown node 999"),
        (["evaluate", "{good}", "--task", "swimming"], "unknown task 'swimming'"),
        (["evaluate", "{good}", "--task", "aggregation"], "needs 17 inputs"),
        (["evaluate", "{good}", "--task", "sharing", "--poses", "{bad_poses}"], "5 robots"),
        (["evaluate", "{good}", "--task", "sharing", "--trials", "0"], "--trials"),
        (["evaluate", "missing.json", "--task", "sharing"], "cannot read genome file"),
        (["evaluate", "{good}", "--task", "sharing", "--arch", "tpu"], "--arch"),
        (
            ["evaluate", "{good}", "--task", "sharing", "--set", "sim.nope=1"],
            "unknown key sim.nope",
        ),
        (["evaluate", "{good}", "--task", "sharing", "--set", "run.seed=1"], "only sim.KEY"),
        (
            [
                "evaluate",
                "{good}",
                "--task",
                "sharing",
                "--set",
                "sim.charge_delay=1",
                "--set",
                "sim.charge_delay=2",
            ],
            "twice",
        ),
        (["evaluate", "{good}", "--task", "sharing", "--set", "sim.charge_delay=-2"], "-1.."),
        (
            ["evaluate", "{good}", "--task", "sharing", "--set", "sim.steps=5", "--steps", "5"],
            "give one",
        ),
        (["frobnicate"], "No such command"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(capsys, files, args, message) -> None:
    argv = [a.format(**files) for a in args] + ["--trace", files["trace"]] * (args[0] == "evaluate")
    code, out, err = run_cli(capsys, *argv)
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("error: ")
    assert message in lines[0]
    assert not Path(files["trace"]).exists()  # nothing half-written


def test_bench_sim_json(capsys, taichi_cpu) -> None:
    args = ["bench", "sim", "--genomes", "4", "--trials", "2", "--steps", "60", "--repeats", "3"]
    code, out, err = run_cli(
        capsys, *args, "--reference-worlds", "1", "--reference-steps", "5", "--json"
    )
    assert code == 0, err
    result = json.loads(out)
    assert result["repeats"] == 3
    for task in ("aggregation", "sharing"):
        row = result[task]
        for prefix in ("", "moving_"):
            taichi = row[prefix + "taichi_robot_steps_per_s"]
            reference = row[prefix + "reference_robot_steps_per_s"]
            assert taichi > 0
            assert reference > 0
            assert row[prefix + "ratio"] == pytest.approx(taichi / reference)
            runs = row[prefix + "taichi_seconds_runs"]
            assert len(runs) == 3
            assert row[prefix + "taichi_seconds"] == sorted(runs)[1]  # the median run
            robots = result[task]["robots"]
            assert taichi == pytest.approx(4 * 2 * robots * 60 / sorted(runs)[1])


def test_bench_xor_json(capsys) -> None:
    code, out, err = run_cli(
        capsys, "bench", "xor", "--runs", "2", "--generations", "150", "--json"
    )
    assert code == 0, err
    result = json.loads(out)
    assert result["runs"] == 2
    assert len(result["generations"]) == 2
    solved = [g for g in result["generations"] if g is not None]
    assert result["success_rate"] == len(solved) / 2
    if solved:
        assert result["median_generations"] == pytest.approx(float(np.median(solved)))
        assert result["mean_generations"] == pytest.approx(float(np.mean(solved)))


def test_neat_never_imports_the_simulator() -> None:
    """NEAT is task-agnostic (README, "Layout") and must run with no Taichi at all."""
    import subprocess
    import sys

    banned = "('taichi', 'swarmtai.sim', 'swarmtai.kernels', 'swarmtai.tasks')"
    code = (
        "import sys, swarmtai.neat, swarmtai.xor; "
        f"bad = [m for m in sys.modules if m.startswith({banned})]; "
        "print(bad); sys.exit(1 if bad else 0)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


def test_evaluate_set_changes_the_model(capsys, taichi_cpu, tmp_path) -> None:
    """A robot stopped on the station's centre: with the default model it is charged and
    survives; with a charging delay longer than its life it dies in step 2000 like the others
    (F_s = 0.03998, every robot dead, as in test_energy's closed form)."""
    genome = tmp_path / "stop.json"
    save_genome(genome, always_stop(26))
    poses = tmp_path / "poses.json"
    start = [
        [0.0, 0.0, 0.0],
        [-1.0, -1.0, 0.0],
        [-1.0, 1.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 1.0, 0.0],
    ]
    poses.write_text(json.dumps({"robots": start}))
    base = ["evaluate", str(genome), "--task", "sharing", "--trials", "1", "--poses", str(poses)]
    code, out, err = run_cli(capsys, *base, "--json")
    assert code == 0, err
    assert json.loads(out)["survivors"] == [1]
    code, out, err = run_cli(capsys, *base, "--set", "sim.charge_delay=3000", "--json")
    assert code == 0, err
    report = json.loads(out)
    assert report["survivors"] == [0]
    assert report["fitness"] == pytest.approx(0.03998, rel=1e-12)
