"""What stays in ``scripts/`` (research tools that print a table, not product commands) is run
here, end to end, and its figures checked against the library calls they stand on."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from swarmtai.calibration import random_population
from swarmtai.runs import load_run

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = ROOT / "scripts"
NS_RUN = ROOT / "docs" / "reproduction" / "paper-size" / "runs" / "sharing-ns-s0"
"""A committed, finished, packed paper-size sharing-ns run (400 generations)."""


def script(name: str, *args: str) -> str:
    done = subprocess.run(
        [sys.executable, str(SCRIPTS / name), *args], cwd=ROOT, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_every_script_is_tested_here() -> None:
    text = Path(__file__).read_text(encoding="utf-8")
    for path in sorted(SCRIPTS.glob("*.py")):
        assert f'"{path.name}"' in text, path.name


def test_charge_distance_curve_gives_the_calibrations_shares() -> None:
    """Two distances, one seed of 12 random genomes x 2 short trials: per row the share
    ``random_population`` gives for the same settings, and the mean of its seeds."""
    common = ["sim.steps=300"]
    out = script(
        "charge_distance_curve.py",
        *("--seeds", "1", "--genomes", "12", "--trials", "2"),
        *("--distances", "0.04,0.005", "--delays", "0", "--set", common[0], "--json"),
    )
    rows = json.loads(out)
    assert [(r["charge_distance"], r["charge_delay"]) for r in rows] == [(0.04, 0), (0.005, 0)]
    for row in rows:
        expected = random_population(
            "sharing",
            seeds=range(1),
            genomes=12,
            trials=2,
            overrides=[
                *common,
                f"sim.charge_distance={row['charge_distance']}",
                "sim.charge_delay=0",
            ],
        )
        assert row["survivor_share"] == expected["survivor_share"]
        assert row["seeds"] == [s["survivor_share"] for s in expected["seeds"]]
        assert 0.0 <= row["survivor_share"] <= 1.0


def test_novelty_diagnosis_reads_a_committed_run() -> None:
    """Every 200th generation and the last of a committed run: its rows are the population's
    and the archive's own figures."""
    out = script("novelty_diagnosis.py", str(NS_RUN), "--every", "200")
    table = [line for line in out.splitlines() if line.startswith("| ") and line[2].isdigit()]
    run = load_run(NS_RUN)
    assert [int(line.split("|")[1]) for line in table] == [0, 200, run.generations - 1]
    for line in table:
        cells = [c.strip() for c in line.strip("|").split("|")]
        g = int(cells[0])
        survivors = run.population(g)["behaviour_simple"][:, 0]
        score = run.population(g)["score"]
        top = int(np.argmax(survivors))
        assert cells[1] == f"{survivors.max():.2f}"
        assert cells[2] == f"{(survivors >= 0.4).mean():.2f}"
        assert cells[3] == f"{100.0 * (score < score[top]).mean():.0f}"
        upto = run.archive["generation"] <= g
        archived = run.archive["behaviours"][upto, 0]
        assert cells[4] == f"{archived.max() if upto.any() else 0.0:.2f}"
