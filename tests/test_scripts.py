"""The scripts a user runs on their own runs (scripts/): each works on a real run directory."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from swarmtai.neat.genome_json import load_population
from swarmtai.runs import read_checkpoint
from tests.test_evolve import swarmtai

ROOT = Path(__file__).resolve().parents[1]


def test_save_population_writes_the_checkpoints_genomes(tmp_path: Path) -> None:
    run = tmp_path / "run"
    done = swarmtai(
        "evolve", "--preset", "tiny-sharing", "--generations", "2", "--out", str(run), "--quiet"
    )
    assert done.returncode == 0, done.stderr
    out = tmp_path / "pop.json.gz"
    saved = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "save_population.py"), str(run), str(out)],
        capture_output=True,
        text=True,
    )
    assert saved.returncode == 0, saved.stderr
    assert saved.stdout.startswith("12 genomes of tiny-sharing seed 0, generation 1 (population 12")
    genomes = load_population(out)
    checkpoint = read_checkpoint(run)
    assert checkpoint is not None
    assert len(genomes) == len(checkpoint.population["genomes"]) == 12
