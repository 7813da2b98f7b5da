"""MAP-Elites on constructed generations (swarmtai/search/strategies/map_elites.py): the cells,
an insertion that fills a cell, one that replaces its elite and one that is refused, parents
drawn from the grid, the state round trip, and its options checked against the behaviour."""

from __future__ import annotations

import numpy as np
import pytest

from swarmtai.config import build_config
from swarmtai.errors import SwarmtaiError
from swarmtai.neat.config import NeatConfig
from swarmtai.neat.genome import fully_connected
from swarmtai.neat.genome_json import genome_to_dict
from swarmtai.neat.mutation import add_node
from swarmtai.neat.population import Population
from swarmtai.search.strategies import Generation
from swarmtai.search.strategies.map_elites import grid_cells
from tests.search.helpers import make

RNG = np.random.default_rng(0)
GENOMES = [fully_connected(3, 2, RNG, NeatConfig()) for _ in range(5)]


def test_cells_of_points() -> None:
    """bins = 4: floor(v * 4) per axis, clipped; cell = x * 4 + y."""
    points = np.array([[0.0, 0.0], [0.26, 0.99], [1.0, 1.0], [-0.1, 0.5], [0.5, 7.0]])
    assert grid_cells(points, 4).tolist() == [0, 7, 15, 2, 11]


def test_an_insertion_fills_replaces_or_is_refused() -> None:
    me = make("map-elites", map_elites_bins=4)
    rng = np.random.default_rng(0)
    first = Generation(
        0, np.array([0.3, 0.5, 0.2]), np.array([[0.1, 0.1], [0.12, 0.2], [0.9, 0.9]]), GENOMES[:3]
    )
    # 0 fills cell 0; 1 lands in cell 0 too and is fitter: it replaces 0; 2 fills cell 15
    assert me.score(first, rng).tolist() == [2.0, 1.0, 2.0]
    assert sorted(me.cells) == [0, 15]
    assert me.cells[0].genome is GENOMES[1]
    assert me.record() == {"mc": None, "rho": None, "cells": 2, "inserted": 3}
    second = Generation(
        1, np.array([0.5, 0.1, 0.4]), np.array([[0.0, 0.0], [0.5, 0.5], [0.95, 0.99]]), GENOMES[2:5]
    )
    # a tie (0.5 = 0.5) keeps the elite; a new cell (10) is filled; 0.4 beats 0.2 in cell 15
    assert me.score(second, rng).tolist() == [0.0, 2.0, 1.0]
    assert (me.cells[0].genome, me.cells[0].generation) == (GENOMES[1], 0)
    assert (me.cells[15].fitness, me.cells[15].generation) == (0.4, 1)
    assert me.record()["cells"] == 3


def test_the_state_round_trips_and_is_checked() -> None:
    me = make("map-elites", map_elites_bins=4)
    batch = Generation(0, np.array([0.3, 0.6]), np.array([[0.1, 0.1], [0.8, 0.3]]), GENOMES[:2])
    me.score(batch, np.random.default_rng(0))
    state = me.state()
    assert [row[:5] for row in state["cells"]] == [[0, 0.3, 0.1, 0.1, 0], [13, 0.6, 0.8, 0.3, 0]]
    assert type(me).check_state(state, me.options) is None
    again = make("map-elites", map_elites_bins=4)
    again.restore(state, None)
    assert again.state() == state
    bad = {"cells": [[99, 0.3, 0.1, 0.1, 0, state["cells"][0][5]]]}
    assert "bad MAP-Elites elite in cell 99" in type(me).check_state(bad, me.options)
    torn = {"cells": [[0, 0.3, 0.1, 0.1, 0, {"nodes": []}]]}
    assert "has a bad genome" in type(me).check_state(torn, me.options)
    assert "holds no elites" in type(me).check_state({"cells": []}, me.options)


def test_the_next_generation_descends_from_the_elites_only() -> None:
    """Crossover and structural mutation off: each child has the topology of one of two elites
    (one with a hidden node more), drawn uniformly, and weights of its own."""
    config = NeatConfig(
        population=200, crossover_fraction=0.0, add_node_rate=0.0, add_connection_rate=0.0
    )
    population = Population(3, 2, config, np.random.default_rng(1))
    small = fully_connected(3, 2, np.random.default_rng(9), config)
    large = add_node(small, np.random.default_rng(8), config, population.tracker)
    parents = [small, large]
    population.breed_from(parents, [0.5, 0.1])
    assert population.generation == 1
    assert len(population.genomes) == 200
    topologies = [
        next(k for k, p in enumerate(parents) if child_key(child) == child_key(p))
        for child in population.genomes
    ]
    assert 70 < sum(topologies) < 130  # about half from each
    changed = [
        genome_to_dict(child) != genome_to_dict(parents[k])
        for child, k in zip(population.genomes, topologies, strict=True)
    ]
    assert sum(changed) > 150  # mutated copies (weights, biases, steepness), not clones


def child_key(genome) -> tuple:
    return tuple((c.innovation, c.src, c.dst) for c in genome.connections)


def test_its_components_must_exist_in_the_behaviour() -> None:
    with pytest.raises(SwarmtaiError, match=r"search\.map_elites_y = 5 is not a component"):
        build_config("sharing-map-elites", ["search.map_elites_y=5"])
    with pytest.raises(SwarmtaiError, match="needs a vector behaviour"):
        build_config("sharing-map-elites", ['search.behaviour="state-count"'])
    with pytest.raises(SwarmtaiError, match="must be two components"):
        build_config("sharing-map-elites", ["search.map_elites_x=1"])
    with pytest.raises(SwarmtaiError, match=r"search\.map_elites_bins applies to search\.mode"):
        build_config("sharing-ns", ["search.map_elites_bins=5"])
    # aggregation: b_cmcl's last centre-of-mass distance and last cluster count at 2500 steps
    assert build_config("aggregation-map-elites").search.map_elites_y == 99
    with pytest.raises(SwarmtaiError, match=r"map_elites_x = 49 .* \(it has 2: 0\.\.1\); name two"):
        build_config("aggregation-map-elites", ["sim.steps=50"])  # one sample per measure
