"""Population files (swarmtai-population/1) and `bench sim --population`: the genomes come back
exactly, the task is found from them, and bad files are one-line errors."""

from __future__ import annotations

import gzip
import json
from pathlib import Path

import numpy as np
import pytest

from swarmtai.bench import format_sim, task_of
from swarmtai.errors import GenomeError, SwarmtaiError
from swarmtai.neat.genome import fully_connected
from swarmtai.neat.genome_json import genome_to_dict, load_population, save_population
from swarmtai.tasks import get_task
from tests.test_cli import run_cli


def _genomes(task: str, n: int) -> list:
    t = get_task(task)
    rng = np.random.default_rng(3)
    return [fully_connected(t.n_inputs, t.n_outputs, rng) for _ in range(n)]


@pytest.mark.parametrize("name", ["pop.json", "pop.json.gz"])
def test_a_population_file_round_trips_exactly(tmp_path: Path, name: str) -> None:
    genomes = _genomes("sharing", 3)
    path = tmp_path / name
    save_population(path, genomes, "test")
    back = load_population(path)
    assert [genome_to_dict(g) for g in back] == [genome_to_dict(g) for g in genomes]
    assert task_of(back[0]) == "sharing"
    assert task_of(_genomes("aggregation", 1)[0]) == "aggregation"
    again = tmp_path / ("again" + name[3:])
    save_population(again, genomes, "test")
    assert again.read_bytes() == path.read_bytes()  # no timestamp inside the gzip


def test_bad_population_files_are_named_errors(tmp_path: Path) -> None:
    bad = tmp_path / "bad.json.gz"
    bad.write_bytes(b"not gzip")
    with pytest.raises(GenomeError, match="not a gzip-compressed UTF-8 file"):
        load_population(bad)
    other = tmp_path / "other.json"
    other.write_text(json.dumps({"format": "something-else", "genomes": []}))
    with pytest.raises(GenomeError, match="not a swarmtai-population/1 file"):
        load_population(other)
    mixed = tmp_path / "mixed.json.gz"
    doc = {
        "format": "swarmtai-population/1",
        "source": "x",
        "genomes": [genome_to_dict(g) for g in _genomes("sharing", 1) + _genomes("aggregation", 1)],
    }
    mixed.write_bytes(gzip.compress(json.dumps(doc).encode()))
    with pytest.raises(GenomeError, match="different inputs or outputs"):
        load_population(mixed)
    odd = fully_connected(3, 1, np.random.default_rng(0))
    with pytest.raises(SwarmtaiError, match="no task has 3 inputs and 1 outputs"):
        task_of(odd)


def test_bench_sim_measures_a_population_beside_random_genomes(capsys, tmp_path: Path) -> None:
    path = tmp_path / "pop.json.gz"
    save_population(path, _genomes("aggregation", 2), "test")
    args = ["bench", "sim", "--population", str(path), "--trials", "1", "--steps", "50"]
    code, out, err = run_cli(capsys, *args, "--reference-steps", "5", "--repeats", "1", "--json")
    assert code == 0, err
    result = json.loads(out)
    assert set(result) - {"arch", "genomes", "trials", "steps", "reference_worlds",
                          "reference_steps", "repeats"} == {"aggregation"}  # fmt: skip
    assert result["genomes"] == 2  # as many random genomes as the file holds
    row = result["aggregation"]
    assert row["evolved_vs_random"] == pytest.approx(
        row["evolved_taichi_robot_steps_per_s"] / row["taichi_robot_steps_per_s"]
    )
    assert "aggregation evolved / random: " in format_sim(result)
    code, _, err = run_cli(capsys, *args, "--task", "sharing")
    assert code == 2
    assert err.strip() == f"error: {path} holds aggregation genomes"
