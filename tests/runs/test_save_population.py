"""``swarmtai save-population``: a run's latest population as a population file, refused
untouched where the output is not free or the run has no finished generation."""

from __future__ import annotations

from pathlib import Path

from swarmtai.bench import load_evolved
from swarmtai.neat.genome_json import load_population
from swarmtai.runs.checkpoint import read_checkpoint
from tests.test_evolve import swarmtai


def test_it_writes_the_checkpoints_genomes_and_refuses_to_overwrite(tmp_path: Path) -> None:
    run = tmp_path / "run"
    done = swarmtai(
        "evolve", "--preset", "tiny-sharing", "--generations", "2", "--out", str(run), "--quiet"
    )
    assert done.returncode == 0, done.stderr
    out = tmp_path / "pop.json.gz"
    saved = swarmtai("save-population", str(run), str(out))
    assert saved.returncode == 0, saved.stderr
    assert saved.stdout.startswith("12 genomes of tiny-sharing seed 0, generation 1 (population 12")
    genomes = load_population(out)
    checkpoint = read_checkpoint(run)
    assert checkpoint is not None
    assert len(genomes) == len(checkpoint.population["genomes"]) == 12
    assert genomes == load_evolved(run)  # bench sim --population reads it as the run
    first = out.read_bytes()
    again = swarmtai("save-population", str(run), str(out))
    assert again.returncode == 2
    assert again.stderr.strip() == f"error: {out} exists; give --overwrite to replace it"
    assert out.read_bytes() == first
    replaced = swarmtai("save-population", str(run), str(out), "--overwrite")
    assert replaced.returncode == 0, replaced.stderr
    assert out.read_bytes() == first  # the same genomes give the same bytes


def test_a_folder_that_is_no_run_is_refused_and_nothing_written(tmp_path: Path) -> None:
    (tmp_path / "mine").mkdir()
    out = tmp_path / "pop.json.gz"
    refused = swarmtai("save-population", str(tmp_path / "mine"), str(out))
    assert refused.returncode == 2
    assert refused.stderr.startswith("error: ")
    assert "is not a run directory with a finished generation" in refused.stderr
    assert len(refused.stderr.strip().splitlines()) == 1
    assert not out.exists()
    into_folder = swarmtai("save-population", str(tmp_path / "mine"), str(tmp_path))
    assert into_folder.returncode == 2
    assert "is a folder; give a file name" in into_folder.stderr
