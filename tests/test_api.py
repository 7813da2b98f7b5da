"""The public API's doing half (issue 33): ``api.evaluate`` is ``swarmtai evaluate``, with every
registered measure on request, and ``api.evolve`` is ``swarmtai evolve``, read back as a Run."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from swarmtai import api
from swarmtai.assessment import evaluate_genome
from swarmtai.behaviours import BEHAVIOURS
from swarmtai.errors import SwarmtaiError
from swarmtai.neat.genome_json import load_genome
from tests.bad_input.test_safety import tree
from tests.test_cli import EXAMPLES, run_cli
from tests.test_evolve import contents

SHARING = EXAMPLES / "sharing-initial.json"


def test_api_evaluate_is_the_cli_evaluate(capsys, taichi_cpu) -> None:
    args = ["evaluate", str(SHARING), "--task", "sharing", "--trials", "3", "--seed", "4"]
    code, out, _ = run_cli(capsys, *args, "--set", "sim.charge_distance=0.02", "--json")
    assert code == 0
    done = api.evaluate(SHARING, "sharing", trials=3, seed=4, sim={"charge_distance": 0.02})
    assert done.to_dict() == json.loads(out)
    assert done.trials == 3
    assert len(done.trial_fitness) == 3
    assert done.fitness == pytest.approx(3 / sum(1 / f for f in done.trial_fitness))  # harmonic


def test_every_registered_measure_on_request(capsys, taichi_cpu) -> None:
    """The generic measures come from their own simulations of the same trials: the state
    count's "dead" state holds, per sample, the share of robots dead at it, which the task's
    traced energies give independently (every robot of the initial genome dies)."""
    genome = load_genome(SHARING)
    done = evaluate_genome(genome, "sharing", trials=2, measures="all", trace=True)
    assert list(done.behaviours) == ["simple", "extra", "state-count", "average-state"]
    counts = done.behaviours["state-count"]
    assert isinstance(counts, dict)
    options = BEHAVIOURS["state-count"].options({})
    energy = done.result.trace.energy[0]  # (T, steps + 1, R)
    at = np.arange(1, 2500 // options.every + 1) * options.every - 1
    dead = (energy[:, at + 1, :] <= 0).mean(axis=-1).sum(axis=-1).mean()  # over trials
    assert counts[-1] == pytest.approx(dead, rel=1e-9)
    assert sum(counts.values()) <= 2500 // options.every + 1e-9  # one count per sample, cut
    windows = BEHAVIOURS["average-state"].options({}).windows
    assert len(done.behaviours["average-state"]) == windows * 17  # sharing's 17-value state
    code, out, _ = run_cli(
        capsys, "evaluate", str(SHARING), "--task", "sharing", "--trials", "2", "--all-behaviours"
    )
    assert code == 0
    assert f"b_state-count ({len(counts)} states): dead:{counts[-1]:.3f}" in out
    assert f"b_average-state ({windows * 17}): " in out
    assert "b_state-count" not in run_cli(capsys, "evaluate", str(SHARING), "--task", "sharing",
                                           "--trials", "1")[1]  # fmt: skip


def test_api_evaluate_refuses_bad_input(taichi_cpu) -> None:
    with pytest.raises(SwarmtaiError, match=r"unknown key sim\.colour"):
        api.evaluate(SHARING, "sharing", sim={"colour": 1})
    with pytest.raises(SwarmtaiError, match="needs 26 inputs and 3 outputs, the genome has 17"):
        api.evaluate(EXAMPLES / "aggregation-initial.json", "sharing")
    with pytest.raises(SwarmtaiError, match="start: expected"):
        api.evaluate(SHARING, "sharing", start="nowhere")
    with pytest.raises(SwarmtaiError, match="measures must be one of task, all"):
        api.evaluate(SHARING, "sharing", measures="some")  # type: ignore[arg-type]


def test_api_evolve_is_the_cli_evolve(capsys, tmp_path: Path, taichi_cpu) -> None:
    mine = tmp_path / "api"
    run = api.evolve("tiny-sharing", mine, generations=2, overrides=["log.rerun=false"])
    assert run.generations == 2
    assert run.config["preset"] == "tiny-sharing"
    theirs = tmp_path / "cli"
    args = ["evolve", "--preset", "tiny-sharing", "--out", str(theirs), "--generations", "2"]
    code, _, _ = run_cli(capsys, *args, "--quiet", "--set", "log.rerun=false")
    assert code == 0
    assert contents(mine) == contents(theirs)
    # a second run into it is refused untouched; a resume of a complete run does nothing
    before = tree(mine)
    with pytest.raises(SwarmtaiError, match="exists; continue it with --resume"):
        api.evolve("tiny-sharing", mine, generations=2)
    with pytest.raises(SwarmtaiError, match="drop seed"):
        api.evolve("tiny-sharing", mine, resume=True, seed=3)
    code, _, err = run_cli(capsys, "evolve", "--resume", str(mine), "--trials", "3")
    assert code == 2
    assert err == "error: a resume uses the run's stored configuration; drop --trials\n"
    assert api.evolve("tiny-sharing", mine, resume=True).generations == 2
    assert tree(mine) == before
