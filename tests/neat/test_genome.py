"""Genome model and the swarmtai-genome/2 JSON format, with v1 files."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from swarmtai.errors import GenomeError
from swarmtai.neat.config import NeatConfig
from swarmtai.neat.genome import fully_connected
from swarmtai.neat.genome_json import genome_from_dict, genome_to_dict, load_genome, save_genome


@pytest.fixture
def genome_dict() -> dict:
    return genome_to_dict(fully_connected(2, 3, np.random.default_rng(0)))


def test_initial_complexity_matches_paper() -> None:
    """§3.5 / §4.5: 71 (aggregation) and 107 (sharing) for the initial networks."""
    rng = np.random.default_rng(1)
    assert fully_connected(17, 3, rng).complexity == 71
    assert fully_connected(26, 3, rng).complexity == 107


def test_complexity_counts_enabled_connections_only(genome_dict: dict) -> None:
    genome_dict["connections"][0]["enabled"] = False
    assert genome_from_dict(genome_dict).complexity == 5 + 6 - 1


def test_initial_genome_layout() -> None:
    g = fully_connected(3, 3, np.random.default_rng(2))
    assert [n.kind for n in g.nodes] == ["input"] * 3 + ["output"] * 3
    assert [(c.innovation, c.src, c.dst) for c in g.connections[:4]] == [
        (0, 0, 3),
        (1, 0, 4),
        (2, 0, 5),
        (3, 1, 3),
    ]
    assert all(-1 <= c.weight <= 1 for c in g.connections)


def test_initial_genomes_draw_neat4j_biases_and_steepness() -> None:
    """Output biases U(-1, 0) (NEAT4J subtracts a U(0, 1) bias), steepness U(-1, 1), weights
    U(-initial_range, initial_range); the old behaviour stays reachable through the keys."""
    rng = np.random.default_rng(4)
    outputs = [n for _ in range(200) for n in fully_connected(2, 3, rng).nodes if n.id >= 2]
    biases = np.array([n.bias for n in outputs])
    steep = np.array([n.steepness for n in outputs])
    assert biases.min() >= -1.0
    assert biases.max() <= 0.0
    assert biases.mean() < -0.4
    assert steep.min() >= -1.0
    assert steep.max() <= 1.0
    assert (steep < 0).mean() == pytest.approx(0.5, abs=0.06)
    narrow = fully_connected(17, 3, rng, NeatConfig(initial_range=0.1))
    assert max(abs(c.weight) for c in narrow.connections) <= 0.1
    old = NeatConfig(output_bias_low=-1.0, output_bias_high=1.0, evolve_steepness=False)
    olds = [n for _ in range(100) for n in fully_connected(2, 3, rng, old).nodes if n.id >= 2]
    assert {n.steepness for n in olds} == {1.0}
    assert max(n.bias for n in olds) > 0.5


def test_round_trip(tmp_path, genome_dict: dict) -> None:
    genome = genome_from_dict(genome_dict)
    save_genome(tmp_path / "g.json", genome)
    assert load_genome(tmp_path / "g.json") == genome
    assert json.loads((tmp_path / "g.json").read_text())["format"] == "swarmtai-genome/2"


def test_v2_round_trips_bit_for_bit(tmp_path) -> None:
    """Steepness, biases and weights survive save -> load exactly (repr round-trips floats), and
    saving the loaded genome again gives the same bytes."""
    genome = fully_connected(26, 3, np.random.default_rng(3))
    assert len({n.steepness for n in genome.nodes if n.kind == "output"}) == 3
    save_genome(tmp_path / "a.json", genome)
    loaded = load_genome(tmp_path / "a.json")
    assert [n.steepness for n in loaded.nodes] == [n.steepness for n in genome.nodes]
    assert loaded == genome
    save_genome(tmp_path / "b.json", loaded)
    assert (tmp_path / "a.json").read_bytes() == (tmp_path / "b.json").read_bytes()
    nodes = json.loads((tmp_path / "a.json").read_text())["nodes"]
    assert all("steepness" in n for n in nodes if n["kind"] == "output")


def test_v1_files_load_with_steepness_one(genome_dict: dict) -> None:
    v1 = copy.deepcopy(genome_dict)
    v1["format"] = "swarmtai-genome/1"
    for node in v1["nodes"]:
        node.pop("steepness", None)
    genome = genome_from_dict(v1)
    assert [n.steepness for n in genome.nodes] == [1.0] * 5
    assert [n.bias for n in genome.nodes] == [n.bias for n in genome_from_dict(genome_dict).nodes]
    with_field = copy.deepcopy(v1)
    with_field["nodes"][2]["steepness"] = 2.0
    with pytest.raises(GenomeError, match="unknown field 'steepness'"):
        genome_from_dict(with_field)


def _hidden(d: dict, node_id: int) -> dict:
    d["nodes"].append(
        {"id": node_id, "kind": "hidden", "bias": 0.1, "activation": "tanh", "steepness": 1.0}
    )
    return d


BAD = {
    "unknown node id": (
        lambda d: d["connections"].append(
            {"innovation": 99, "src": 0, "dst": 42, "weight": 1.0, "enabled": True}
        ),
        "unknown node 42",
    ),
    "duplicate node id": (lambda d: _hidden(_hidden(d, 7), 7), "duplicate node id 7"),
    "too few outputs": (lambda d: d["nodes"].pop(), "declares 3 outputs but has 2"),
    "wrong input count": (lambda d: d.update(inputs=3), "is 'output' but ids 0..2 are inputs"),
    "non-finite steepness": (
        lambda d: d["nodes"][3].update(steepness=float("nan")),
        "steepness nan is not a number within",
    ),
    "missing steepness": (
        lambda d: d["nodes"][2].pop("steepness"),
        "missing field 'steepness'",
    ),
    "non-finite weight": (
        lambda d: d["connections"][0].update(weight=float("inf")),
        "non-finite weight",
    ),
    "non-finite bias": (lambda d: d["nodes"][3].update(bias=float("nan")), "non-finite bias"),
    "duplicate innovation": (
        lambda d: d["connections"][1].update(innovation=0),
        "duplicate innovation number 0",
    ),
    "link into input": (
        lambda d: d["connections"].append(
            {"innovation": 50, "src": 2, "dst": 0, "weight": 1.0, "enabled": True}
        ),
        "points into input node 0",
    ),
    "unknown activation": (
        lambda d: d["nodes"][2].update(activation="relu"),
        "unknown activation 'relu'",
    ),
    "wrong format": (lambda d: d.update(format="neat/2"), "format must be"),
    "unknown field": (lambda d: d["nodes"][0].update(colour="red"), "unknown field 'colour'"),
    "string weight": (lambda d: d["connections"][0].update(weight="1"), "wrong type"),
    "boolean as id": (lambda d: d["nodes"][0].update(id=True), "wrong type"),
    "missing field": (lambda d: d["connections"][0].pop("src"), "missing field 'src'"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_invalid_genomes_are_named(genome_dict: dict, case: str) -> None:
    mutate, message = BAD[case]
    broken = copy.deepcopy(genome_dict)
    mutate(broken)
    with pytest.raises(GenomeError, match=message.replace("(", r"\(").replace(".", r"\.")):
        genome_from_dict(broken)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("{not json", "not valid JSON"),
        ('{"weight": NaN}', "non-finite number NaN"),
        ("[]", "object"),
    ],
)
def test_malformed_files(tmp_path, text: str, message: str) -> None:
    path = tmp_path / "g.json"
    path.write_text(text)
    with pytest.raises(GenomeError, match=message):
        load_genome(path)


def test_missing_file(tmp_path) -> None:
    with pytest.raises(GenomeError, match="cannot read genome file"):
        load_genome(tmp_path / "absent.json")
