"""The kernel evaluates each network level by level (swarmtai.sim.levels): a reordering of the
phenotype's topological order that must keep every node's sum, and so every float, the same."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from swarmtai.bench import load_evolved
from swarmtai.neat.genome import ConnectionGene, NodeGene, io_nodes, make_genome
from swarmtai.neat.phenotype import PhenotypeBatch, compile_genome, flatten
from swarmtai.sim import taichi_sim
from swarmtai.sim.levels import by_levels, node_levels
from swarmtai.tasks import get_task
from tests.genomes import random_complex

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"


def _chain_and_branch() -> PhenotypeBatch:
    """Inputs 0, 1; outputs 2, 3, 4; hidden 5, 6, 7: 0 -> 5 -> 6 -> 2 (a chain), 1 -> 7 -> 3,
    0 -> 4 with a self-loop on 4 (recurrent: it does not raise the level)."""
    nodes = io_nodes(2, 3, [0.1, 0.2, 0.3])
    nodes += [NodeGene(h, "hidden", 0.0, "tanh") for h in (5, 6, 7)]
    pairs = [(0, 5), (5, 6), (6, 2), (1, 7), (7, 3), (0, 4), (4, 4)]
    links = [ConnectionGene(i, s, d, 0.5 + i) for i, (s, d) in enumerate(pairs)]
    return flatten([compile_genome(make_genome(2, 3, nodes, links))])


def test_levels_by_hand() -> None:
    batch = _chain_and_branch()
    by_node = dict(zip(batch.order.tolist(), node_levels(batch), strict=True))
    assert by_node == {2: 3, 3: 2, 4: 1, 5: 1, 6: 2, 7: 1}
    new = by_levels(batch)
    assert [by_node[n] for n in new.order.tolist()] == sorted(by_node.values())
    # within a level, the phenotype's order
    for level in (1, 2, 3):
        old = [n for n in batch.order.tolist() if by_node[n] == level]
        assert [n for n in new.order.tolist() if by_node[n] == level] == old


def _links_of(batch: PhenotypeBatch, e: int) -> list[tuple[int, float, int]]:
    q0, q1 = int(batch.conn_start[e]), int(batch.conn_start[e + 1])
    return [
        (int(batch.conn_src[q]), float(batch.conn_weight[q]), int(batch.conn_recurrent[q]))
        for q in range(q0, q1)
    ]


def _check_reordering(batch: PhenotypeBatch) -> None:
    """Each genome's nodes permuted with their biases, steepness, activations and their links
    in order; every forward link's source evaluated before its target; levels rising."""
    new = by_levels(batch)
    assert np.array_equal(new.eval_start, batch.eval_start)
    assert int(new.conn_start[-1]) == int(batch.conn_start[-1])
    levels = node_levels(new)
    for g in range(batch.n_genomes):
        entries = range(int(batch.eval_start[g]), int(batch.eval_start[g + 1]))
        old_by_node = {int(batch.order[e]): e for e in entries}
        assert sorted(old_by_node) == sorted(int(new.order[e]) for e in entries)
        position: dict[int, int] = {}
        for e in entries:
            node = int(new.order[e])
            o = old_by_node[node]
            assert (new.bias[e], new.steepness[e], new.activation[e]) == (
                batch.bias[o],
                batch.steepness[o],
                batch.activation[o],
            )
            assert _links_of(new, e) == _links_of(batch, o)
            for src, _, recurrent in _links_of(new, e):
                if not recurrent and src >= batch.n_inputs:
                    assert src in position  # evaluated earlier in this genome
            position[node] = e
        own = levels[entries.start : entries.stop]
        assert own == sorted(own)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 8), st.integers(1, 4))
def test_any_random_batch_is_reordered_topologically(
    seed: int, hidden: int, n_genomes: int
) -> None:
    rng = np.random.default_rng(seed)
    genomes = [random_complex(6, rng, hidden=hidden) for _ in range(n_genomes)]
    _check_reordering(flatten([compile_genome(g) for g in genomes]))


@pytest.mark.parametrize("name", ["sharing", "aggregation"])
def test_the_committed_populations_are_reordered_topologically(name: str) -> None:
    genomes = load_evolved(BENCHMARKS / f"{name}-evolved.json.gz")
    batch = flatten([compile_genome(g) for g in genomes])
    _check_reordering(batch)
    levels = node_levels(batch)
    assert max(levels) >= 4  # deep enough that the order matters


@pytest.mark.parametrize("name", ["sharing", "aggregation"])
def test_level_order_gives_the_same_bytes(taichi_cpu, monkeypatch, name: str) -> None:
    """The committed evolved populations' 12 largest genomes, 3 trials of 400 steps: evaluated
    level by level and in the phenotype's own order, every result array is the same."""
    from swarmtai.tasks.placement import random_poses
    from swarmtai.world.params import SimParams

    genomes = load_evolved(BENCHMARKS / f"{name}-evolved.json.gz")
    genomes = sorted(genomes, key=lambda g: -len(g.connections))[:12]
    task = get_task(name)
    params = SimParams()
    poses = random_poses(3, task.n_robots, params, np.random.default_rng(5), energy=task.energy)
    phenotypes = [compile_genome(g) for g in genomes]
    batch = flatten(phenotypes)
    assert not np.array_equal(by_levels(batch).order, batch.order)  # the order does change
    sim = taichi_sim.TaichiSimulator(task, params)
    leveled = sim.run(phenotypes, poses, steps=400)
    monkeypatch.setattr(taichi_sim, "by_levels", lambda batch: batch)
    plain = sim.run(phenotypes, poses, steps=400)
    for field in ("final_pose", "final_energy", "death_step", "samples", "stats"):
        assert np.array_equal(getattr(leveled, field), getattr(plain, field)), field
    assert np.abs(leveled.final_pose[..., :2] - poses[None, ..., :2]).max() > 0.1  # they moved
