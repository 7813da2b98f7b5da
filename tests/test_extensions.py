"""The extensions' presets, configuration and runs (docs/extensions.md): each new preset runs
through the CLI, a state-count and an adaptive run resume exactly after a SIGKILL, and bad
options are one-line errors."""

from __future__ import annotations

import dataclasses
import json
import shutil
import signal
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

from swarmtai.behaviours.values import SparseCounts
from swarmtai.cli import main
from swarmtai.config import Config, build_config
from swarmtai.errors import SwarmtaiError
from swarmtai.evolve import GenerationData, evolve
from swarmtai.runs import FAULT_ENV, load_run
from tests.test_evolve import contents, swarmtai

NEW_PRESETS = (
    "aggregation-ns-state-count",
    "aggregation-ns-average-state",
    "sharing-ns-state-count",
    "sharing-ns-average-state",
    "sharing-ns-extra-scaled",
    "sharing-scalarization-linear",
    "sharing-scalarization-adaptive",
)
SMALL = ["--generations", "2", "--population", "20", "--trials", "2", "--quiet"]
SMALL += ["--set", "sim.steps=150"]
"""The issue's --generations 2 --population 20 --trials 2, in 150-step trials (30 samples: 10
windows of 3) and 2 post-evaluation trials, so that all seven fit in the suite."""


@pytest.mark.parametrize("preset", NEW_PRESETS)
def test_each_new_preset_runs(preset: str, tmp_path: Path, taichi_cpu: str) -> None:
    """Through the command line's entry point, in this process (the kernels compile once; a
    failure would exit with code 2)."""
    out = tmp_path / preset
    main(["evolve", "--preset", preset, "--out", str(out), *SMALL, "--set", "run.post_trials=2"])
    run = load_run(out)
    assert run.generations == 2
    behaviour = build_config(preset).search.behaviour
    values = run.behaviour_values(behaviour, 1)
    assert values is not None
    if behaviour == "state-count":
        assert isinstance(values, SparseCounts)
        assert len(values) == 20
        # every genome keeps the states of at least 5 % of its 30 samples
        assert np.all(values.counts >= 0.05 * 30 - 1e-12)
        assert len(run.archive_behaviours()) == run.records[-1]["archive_size"]
    elif behaviour == "average-state":
        width = 12 if preset.startswith("aggregation") else 17
        assert values.shape == (20, 10 * width)
        assert np.all(np.abs(values) <= 1.0)
    else:
        assert values.shape[0] == 20
    rhos = [r["rho"] for r in run.records]
    if preset == "sharing-scalarization-linear":
        assert rhos == [1.0, 0.5]  # the ramp's two ends over 2 generations
    elif preset == "sharing-scalarization-adaptive":
        assert rhos[0] == 0.75
    elif preset.startswith(("aggregation", "sharing-ns")):
        assert rhos == [None, None]


KILLED_ARGS = ["--preset", "sharing-ns-state-count", "--generations", "4", "--population", "12"]
KILLED_ARGS += ["--trials", "2", "--quiet", "--set", "sim.steps=150", "--set", "run.post_trials=2"]
KILLED_ARGS += ["--set", "sim.energy_max=60.0", "--set", "search.archive_probability=0.2"]


@pytest.fixture(scope="module")
def killed_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A state-count run SIGKILLed between writing generation 2's archive (sparse counts) and
    its record (tests copy it before touching it)."""
    out = tmp_path_factory.mktemp("killed") / "run"
    died = swarmtai("evolve", "--out", str(out), *KILLED_ARGS, env={FAULT_ENV: "2:record"})
    assert died.returncode == -signal.SIGKILL
    return out


def test_a_killed_state_count_run_resumes_to_the_uninterrupted_one(
    killed_run: Path, tmp_path: Path
) -> None:
    whole, killed = tmp_path / "whole", tmp_path / "killed"
    shutil.copytree(killed_run, killed)
    assert swarmtai("evolve", "--out", str(whole), *KILLED_ARGS).returncode == 0
    resumed = swarmtai("evolve", "--resume", str(killed), "--quiet")
    assert resumed.returncode == 0, resumed.stderr
    assert contents(killed) == contents(whole)


class StopAt:
    """An observer that interrupts the loop before generation ``at`` is written."""

    wants_trajectories = False

    def __init__(self, at: int) -> None:
        self.at = at

    def start(self, info: object) -> None:
        pass

    def generation(self, data: GenerationData) -> None:
        if data.record["generation"] == self.at:
            raise KeyboardInterrupt

    def finish(self, summary: object) -> None:
        pass

    def close(self) -> None:
        pass


def test_an_interrupted_adaptive_run_resumes_with_its_rho(tmp_path: Path, taichi_cpu: str) -> None:
    """The adaptive schedule's state travels in the checkpoint: a run stopped after generation 2
    and resumed is the uninterrupted run, file for file."""
    overrides = ["sim.steps=150", "run.post_trials=2", "search.rho_patience=1"]
    sizes = {"run.generations": 5, "neat.population": 12, "run.trials": 2}
    config = build_config("sharing-scalarization-adaptive", overrides, sizes)
    config = dataclasses.replace(config, log=dataclasses.replace(config.log, rerun=False))
    whole, stopped = tmp_path / "whole", tmp_path / "stopped"
    evolve(config, whole)
    with pytest.raises(KeyboardInterrupt):
        evolve(config, stopped, observers=[StopAt(3)])
    checkpoint = json.loads((stopped / "checkpoint.json").read_text())
    assert checkpoint["generation"] == 2
    assert set(checkpoint["strategy"]) == {"rho", "best", "stalled"}
    forged_dir = tmp_path / "forged"
    shutil.copytree(stopped, forged_dir)
    evolve(config, stopped, resume=True)
    assert contents(stopped) == contents(whole)
    final = json.loads((whole / "checkpoint.json").read_text())["strategy"]
    assert 0.5 <= final["rho"] <= 1.0
    # a forged schedule state is refused: rho outside [0.5, 1.0], a best that is no fitness, a
    # stall as long as the patience (it is reset there)
    from swarmtai.runs import validate_resume

    path = forged_dir / "checkpoint.json"
    for key, value in (("rho", 5.0), ("rho", -1.0), ("rho", 0.25), ("best", 7.0), ("stalled", 1)):
        forged = json.loads(path.read_text())
        forged["strategy"][key] = value
        path.write_text(json.dumps(forged))
        with pytest.raises(SwarmtaiError, match="bad rho schedule state"):
            validate_resume(forged_dir)
        path.write_text(json.dumps(checkpoint))


def test_the_adaptive_schedule_starts_within_its_range() -> None:
    """Refused, not clamped: rho_start = 0.2 makes the range [0.2, 0.5], and the preset's
    starting rho 0.75 lies outside it."""
    with pytest.raises(SwarmtaiError, match=r"search\.rho = 0\.75 lies outside .* \[0\.2, 0\.5\]"):
        build_config("sharing-scalarization-adaptive", ["search.rho_start=0.2"])
    config = build_config(
        "sharing-scalarization-adaptive", ["search.rho_start=0.2", "search.rho=0.3"]
    )
    assert config.search.rho == 0.3


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        (["search.behaviour_options={bins = 20}"], "bins = 20 is too many for sharing"),
        (["search.behaviour_options={bins = 1}"], "bins must be in 2..1000"),
        (["search.behaviour_options={colour = 1}"], "unknown key search.behaviour_options.colour"),
        (["search.behaviour_weights=[1.0]"], "state-count \\(sparse counts\\)"),
        (["search.behaviour_scaling=archive-spread"], "apply to vector behaviours"),
    ],
)
def test_bad_state_count_options_are_user_errors(overrides: list[str], message: str) -> None:
    with pytest.raises(SwarmtaiError, match=message):
        build_config("sharing-ns-state-count", overrides)


def test_weights_must_fit_the_behaviour() -> None:
    config = build_config("sharing-ns-extra", ["search.behaviour_weights=[1, 2, 1, 0.5]"])
    assert config.search.behaviour_weights == (1.0, 2.0, 1.0, 0.5)
    with pytest.raises(SwarmtaiError, match="holds 2 weights; b_extra has 4"):
        build_config("sharing-ns-extra", ["search.behaviour_weights=[1, 2]"])
    with pytest.raises(SwarmtaiError, match="list of numbers"):
        build_config("sharing-ns-extra", ['search.behaviour_weights=["a"]'])


def test_average_state_windows_must_divide_the_samples() -> None:
    with pytest.raises(SwarmtaiError, match="multiple of windows = 7"):
        build_config("sharing-ns-average-state", ["search.behaviour_options={windows = 7}"])


def test_rho_schedules_belong_to_scalarization() -> None:
    with pytest.raises(SwarmtaiError, match=r"applies to search\.mode = scalarization"):
        build_config("sharing-ns", ["search.rho_schedule=linear"])
    with pytest.raises(SwarmtaiError, match="rho_schedule must be one of"):
        build_config("sharing-scalarization", ["search.rho_schedule=cosine"])
    linear = build_config("sharing-scalarization-linear").search
    assert (linear.rho_start, linear.rho_end) == (1.0, 0.5)


def test_generic_measures_are_rejected_by_name_on_no_task() -> None:
    with pytest.raises(SwarmtaiError, match="state-count, average-state"):
        build_config("sharing-ns", ["search.behaviour=cmcl"])


def test_a_resume_refuses_an_archive_of_another_form(killed_run: Path, tmp_path: Path) -> None:
    out = tmp_path / "run"
    shutil.copytree(killed_run, out)
    before = (out / "archive.npz").read_bytes()
    np.savez(out / "archive.npz", behaviours=np.zeros((24, 2)), generation=np.zeros(24, int))
    forged = (out / "archive.npz").read_bytes()
    resumed = swarmtai("evolve", "--resume", str(out), "--quiet")
    assert resumed.returncode == 2
    assert resumed.stderr.strip().splitlines()[-1].startswith("error: ")
    assert "does not hold state-count behaviours" in resumed.stderr
    assert "Traceback" not in resumed.stderr
    assert (out / "archive.npz").read_bytes() == forged != before  # nothing rewritten


option_values = hs.one_of(
    hs.integers(-5, 10**12),
    hs.floats(allow_nan=True, allow_infinity=True),
    hs.text(max_size=5),
    hs.booleans(),
    hs.lists(hs.integers(), max_size=2),
)


@settings(max_examples=80, deadline=None)
@given(
    behaviour=hs.sampled_from(["state-count", "average-state", "simple", "extra"]),
    options=hs.dictionaries(
        hs.sampled_from(["every", "bins", "cutoff", "distance", "windows", "x"]),
        option_values,
        max_size=3,
    ),
    weights=hs.lists(hs.floats(-2, 2), max_size=5),
    scaling=hs.sampled_from(["none", "archive-spread", "other"]),
)
def test_any_behaviour_options_build_or_fail_in_one_line(
    behaviour: str, options: dict, weights: list, scaling: str
) -> None:
    data = {
        "run": {"task": "sharing"},
        "search": {
            "mode": "novelty",
            "behaviour": behaviour,
            "behaviour_options": options,
            "behaviour_weights": weights,
            "behaviour_scaling": scaling,
        },
    }
    message = ""
    try:
        config = Config.from_dict(data)
    except SwarmtaiError as exc:  # the only error a configuration may raise
        message = str(exc)
    if message:
        assert "\n" not in message
    else:
        assert config.search.behaviour == behaviour


def test_the_state_key_width_comes_from_the_task() -> None:
    """A state of V values in b levels is the base-b number of its levels, one int64 key: b^V
    must stay below 2^63 = 9.22e18. Sharing's 17 values: 13^17 = 8.65e18 fits, 14^17 = 3.05e19
    does not; aggregation's 12: 38^12 = 9.0e18 fits, 39^12 = 1.2e19 not; one more sharing
    input (18 values) would allow 11 (11^18 = 5.6e18; 12^18 = 2.7e19 overflows, as 12 levels,
    the old fixed limit, would have silently)."""
    from swarmtai.world.states import max_bins, state_keys

    assert (max_bins(17), max_bins(12), max_bins(18)) == (13, 38, 11)
    assert 13**17 < 2**63 <= 14**17
    assert build_config("sharing-ns-state-count", ["search.behaviour_options={bins = 13}"])
    with pytest.raises(
        SwarmtaiError, match="states of 17 values pack into an int64 key for at most 13"
    ):
        build_config("sharing-ns-state-count", ["search.behaviour_options={bins = 14}"])
    assert build_config("aggregation-ns-state-count", ["search.behaviour_options={bins = 38}"])
    with pytest.raises(
        SwarmtaiError, match="states of 12 values pack into an int64 key for at most 38"
    ):
        build_config("aggregation-ns-state-count", ["search.behaviour_options={bins = 39}"])
    top = np.ones((1, 17), np.float32)  # every value at its highest level, 12 of 0..12
    assert state_keys(top, np.array([True]), 13).tolist() == [13**17 - 1]  # exact, no overflow
    with pytest.raises(ValueError, match="overflow an int64 key"):
        state_keys(np.ones((1, 18), np.float32), np.array([True]), 12)
