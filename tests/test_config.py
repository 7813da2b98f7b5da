"""Configuration: presets, inheritance, overrides and their errors (docs/evolution.md,
"Presets")."""

from __future__ import annotations

import pytest

from swarmtai.config import build_config, parse_override
from swarmtai.errors import SwarmtaiError
from swarmtai.evolve import evolve
from swarmtai.presets import load_presets, preset_summaries, resolve_preset
from swarmtai.reproduce import EXTENSION_PRESETS, PAPER_PRESETS, VARIANT_PRESETS

PAPER = list(PAPER_PRESETS)
EXTENSIONS = [p for p in EXTENSION_PRESETS if p not in PAPER_PRESETS]
LISTED = [name for name, _ in preset_summaries()]
TINY = [
    "neat.population=6",
    "run.trials=1",
    "run.post_trials=1",
    "sim.steps=50",  # 10 state samples: the average state's 10 windows
    "run.generations=1",
]


def test_the_papers_configurations_are_all_there() -> None:
    listed = [n for n in LISTED if not n.startswith(("smoke-", "tiny-"))]
    assert listed == PAPER + EXTENSIONS + list(VARIANT_PRESETS)
    assert all(description for _, description in preset_summaries())


@pytest.mark.parametrize(
    ("name", "task", "mode", "behaviour", "generations"),
    [
        ("aggregation-ns-cm", "aggregation", "novelty", "cm", 250),
        ("aggregation-fit", "aggregation", "fitness", "cmcl", 250),
        ("sharing-pmcns-extra", "sharing", "pmcns", "extra", 400),
        ("sharing-scalarization", "sharing", "scalarization", "simple", 400),
    ],
)
def test_paper_parameters(name, task, mode, behaviour, generations) -> None:
    c = build_config(name)
    assert (c.run.task, c.search.mode, c.search.behaviour) == (task, mode, behaviour)
    assert c.run.generations == generations
    assert (c.run.trials, c.run.post_trials, c.neat.population) == (10, 100, 200)
    assert (c.search.k, c.search.archive_probability) == (15, 0.02)
    assert (c.search.pmcns_percentile, c.search.pmcns_smoothing, c.search.rho) == (0.5, 0.25, 0.75)
    assert (c.neat.crossover_fraction, c.neat.weight_mutation_rate) == (0.25, 0.1)
    assert (c.neat.add_connection_rate, c.neat.add_node_rate, c.neat.c3) == (0.05, 0.03, 0.4)


@pytest.mark.parametrize("name", LISTED)
def test_every_preset_runs_one_tiny_generation(name, tmp_path, taichi_cpu) -> None:
    tiny = list(TINY)
    if name == "aggregation-map-elites":  # 50 steps: b_cmcl has one sample per measure
        tiny += ["search.map_elites_x=0", "search.map_elites_y=1"]
    config = build_config(name, tiny)
    summary = evolve(config, tmp_path / name)
    assert summary.generations == 1
    assert summary.last is not None
    assert summary.last["evaluations"] == 6
    assert 0.0 <= summary.last["best_fitness"] <= 1.0


def test_inheritance_and_overrides() -> None:
    c = build_config(
        "sharing-pmcns-extra",
        ["neat.add_node_rate=0.1", "search.mode=novelty", 'run.task="sharing"'],
        {"run.seed": 4, "neat.population": None},
    )
    assert c.search.behaviour == "extra"  # from sharing-pmcns-extra
    assert c.search.pmcns_smoothing == 0.25  # from sharing-pmcns
    assert c.run.generations == 400  # from the sharing base
    assert c.search.mode == "novelty"
    assert c.neat.add_node_rate == 0.1
    assert c.run.seed == 4
    assert c.neat.population == 200


def test_parse_override() -> None:
    assert parse_override("neat.c3=0.5") == ("neat", "c3", 0.5)
    assert parse_override("log.rerun=false") == ("log", "rerun", False)
    assert parse_override("search.mode=pmcns") == ("search", "mode", "pmcns")


@pytest.mark.parametrize(
    ("preset", "overrides", "message"),
    [
        ("nope", [], "unknown preset 'nope'"),
        ("sharing-ns", ["neat.add_nod_rate=0.1"], "unknown key neat.add_nod_rate"),
        ("sharing-ns", ["nest.c3=1"], r"unknown section \[nest\]"),
        ("sharing-ns", ["neat.population=many"], "neat.population must be int"),
        ("sharing-ns", ["neat.population=2.5"], "neat.population must be int"),
        ("sharing-ns", ["search.rho=1.5"], r"search.rho must lie in \[0, 1\]"),
        ("sharing-ns", ["search.mode=greedy"], "search.mode must be one of"),
        ("sharing-ns", ["search.behaviour=cl"], "search.behaviour must be one of simple, extra"),
        ("sharing-ns", ["run.trials=0"], "run.trials must be in 1..100000"),
        ("sharing-ns", ["sim.dt=-0.1"], "sim.dt must be positive"),
        ("sharing-ns", ["neat.add_node_rate=3"], "neat.add_node_rate is out of range"),
        ("sharing-ns", ["population=3"], "must look like section.key=value"),
    ],
)
def test_bad_configuration_names_the_key(preset, overrides, message) -> None:
    with pytest.raises(SwarmtaiError, match=message):
        build_config(preset, overrides)


def test_inheritance_errors(tmp_path) -> None:
    path = tmp_path / "experiments.toml"
    path.write_text('[a]\ninherit = "b"\n[b]\ninherit = "a"\n[c]\ninherit = "zz"\n')
    presets = load_presets(path)
    with pytest.raises(SwarmtaiError, match="cycle: a -> b -> a"):
        resolve_preset("a", presets)
    with pytest.raises(SwarmtaiError, match="inherits unknown preset 'zz'"):
        resolve_preset("c", presets)
    path.write_text("[a\n")
    with pytest.raises(SwarmtaiError, match="not valid TOML"):
        load_presets(path)
