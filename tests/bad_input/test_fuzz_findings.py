"""The fuzz corpus's last findings (issue 33): inputs that ran for hours or took the machine's
memory, a checkpoint or benchmark folder of the wrong shape, and a nested option the user
could not write. Each is one ``error:`` line, exit code 2, before any file is made."""

from __future__ import annotations

import gzip
import json
import shutil
from pathlib import Path

import pytest

from swarmtai.config import build_config
from swarmtai.errors import SwarmtaiError
from tests.bad_input.test_last_mile import finished_run, refused  # noqa: F401 (fixture)
from tests.bad_input.test_safety import tree

HUGE = "needs about"


@pytest.mark.parametrize("command", ["evaluate", "evolve"])
def test_an_arena_beyond_float32_positions_is_refused(capsys, tmp_path, command) -> None:
    """1e9 m used to be a traceback (Maximum allowed dimension exceeded) from the grid."""
    if command == "evaluate":
        args = ["evaluate", "--task", "sharing", "examples/sharing-initial.json"]
    else:
        args = ["evolve", "--preset", "sharing-ns", "--out", str(tmp_path / "run")]
    refused(capsys, *args, "--set", "sim.arena_half=1e9", needle="must be at most 1000.0")
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize(
    ("preset", "sets"),
    [
        ("aggregation-ns-state-count", ["search.behaviour_options.every=1", "sim.steps=100000"]),
        ("sharing-ns", ["sim.sample_every=1", "sim.steps=1000000"]),
        ("aggregation-ns-cmcl", ["sim.sample_every=1", "sim.steps=1000000"]),
    ],
)
def test_samples_and_behaviours_that_cannot_fit_are_refused(capsys, tmp_path, preset, sets) -> None:
    """State keys every step, position samples every step: hundreds of GiB, refused with
    their estimate at once instead of running into the memory cap."""
    out = tmp_path / "run"
    args = ["evolve", "--preset", preset, "--out", str(out), "--population", "2000"]
    for item in sets:
        args += ["--set", item]
    refused(capsys, *args, needle="with their samples and behaviours, needs about")
    assert not out.exists()


@pytest.mark.parametrize("population", [{"genomes": []}, {"genomes": "x"}, 5, {"nothing": 1}])
def test_bench_refuses_a_checkpoint_without_a_population(
    capsys,
    finished_run,  # noqa: F811
    tmp_path,
    population,
) -> None:
    run = tmp_path / "run"
    shutil.copytree(finished_run, run)
    checkpoint = json.loads((run / "checkpoint.json").read_text())
    checkpoint["population"] = population
    (run / "checkpoint.json").write_text(json.dumps(checkpoint))
    before = tree(run)
    refused(
        capsys,
        "bench", "sim", "--population", str(run), "--genomes", "2", "--trials", "1",
        needle="'genomes' must be a non-empty list",
    )  # fmt: skip
    assert tree(run) == before


def test_bench_behaviours_refuses_another_tasks_genomes(capsys, tmp_path) -> None:
    folder = tmp_path / "benchmarks"
    folder.mkdir()
    shutil.copy("benchmarks/sharing-evolved.json.gz", folder / "aggregation-evolved.json.gz")
    before = tree(folder)
    refused(
        capsys,
        "bench", "behaviours", "--task", "aggregation", "--benchmarks", str(folder),
        needle="holds sharing genomes, not aggregation genomes",
    )  # fmt: skip
    assert tree(folder) == before


def enormous_population(path: Path, hidden: int) -> None:
    """One sharing genome with ``hidden`` hidden nodes, each fed by an input and feeding an
    output (3 x hidden + 16 genes)."""
    from swarmtai.tasks import get_task

    task = get_task("sharing")
    n_in, n_out = task.n_inputs, task.n_outputs
    nodes: list[dict] = [{"id": i, "kind": "input"} for i in range(n_in)]
    node = {"bias": 0.0, "activation": "sigmoid", "steepness": 1.0}
    nodes += [{"id": n_in + o, "kind": "output", **node} for o in range(n_out)]
    connections = []
    for h in range(hidden):
        at = n_in + n_out + h
        nodes.append({"id": at, "kind": "hidden", **node, "activation": "tanh"})
        for src, dst in ((h % n_in, at), (at, n_in + h % n_out)):
            connections.append({"innovation": len(connections), "src": src, "dst": dst,
                                "weight": 0.5, "enabled": True})  # fmt: skip
    genome = {"format": "swarmtai-genome/2", "inputs": n_in, "outputs": n_out, "nodes": nodes,
              "connections": connections}  # fmt: skip
    with gzip.open(path, "wt") as fh:
        json.dump({"format": "swarmtai-population/1", "genomes": [genome]}, fh)


def test_bench_refuses_a_measurement_of_hours(capsys, tmp_path) -> None:
    """One genome of 90,000 genes at 200,000 steps: about an hour and more, where it used to
    start and run until the clock stopped it; and 10^9 steps of the random genomes."""
    path = tmp_path / "enormous.json.gz"
    enormous_population(path, 30_000)
    refused(
        capsys, "bench", "sim", "--population", str(path), "--steps", "200000",
        needle="this benchmark would take about 1h",
    )  # fmt: skip
    refused(capsys, "bench", "sim", "--steps", "1000000000", needle="would take about 17")


def test_a_nested_option_is_written_as_section_key_inner() -> None:
    config = build_config("aggregation-ns-state-count", ["search.behaviour_options.bins=4"])
    assert config.search.behaviour_options == {"bins": 4}
    with pytest.raises(SwarmtaiError, match=r"both set search\.behaviour_options: one key given"):
        build_config(
            "aggregation-ns-state-count",
            ["search.behaviour_options.bins=4", "search.behaviour_options={bins = 3}"],
        )
    with pytest.raises(SwarmtaiError, match=r"search\.behaviour is not a table of keys"):
        build_config("aggregation-ns-state-count", ["search.behaviour.bins=4"])


def test_an_unknown_key_names_the_keys_meant(capsys, tmp_path) -> None:
    out = str(tmp_path / "run")
    refused(
        capsys, "evolve", "--preset", "tiny-sharing", "--out", out,
        "--set", "neat.add_nod_rate=0.1",
        needle="unknown key neat.add_nod_rate (did you mean neat.add_node_rate",
    )  # fmt: skip
    refused(
        capsys, "evolve", "--preset", "tiny-sharing", "--out", out,
        "--set", "search.behaviour_options.bins=3",
        needle="(the keys of [search.behaviour_options]: none)",
    )  # fmt: skip
