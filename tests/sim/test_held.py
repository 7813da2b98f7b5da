"""Held steps (swarmtai.sim.held): between two sensor updates only the nodes that move are
computed, each from the partial sum of its held links kept at the sensor step, and the others
are copied. Which links and nodes those are is checked by hand; that the shortcut gives the
same floats as computing the whole network every step, bit for bit, on both tasks, both
layouts, two sensor periods and through deaths and revivals (``held_steps=False``: the same
code computes every node on every step)."""

from __future__ import annotations

import numpy as np
import pytest

from swarmtai.neat.genome import ConnectionGene, NodeGene, fully_connected
from swarmtai.neat.phenotype import compile_genome, flatten
from swarmtai.sim.held import held_links
from swarmtai.sim.taichi_sim import TaichiSimulator
from swarmtai.tasks import get_task
from swarmtai.tasks.placement import random_poses
from swarmtai.world.params import SimParams
from tests.genomes import io_nodes, make_genome, random_complex


def _mixed_genome():
    """Inputs 0, 1; outputs 2, 3, 4; hidden 5 (reads input 0: held) and 6 (a self-loop:
    moving). Output 2 reads input 1, node 6 and input 0, in that genome order."""
    nodes = [*io_nodes(2, 3, [0.1, 0.2, 0.3]), NodeGene(5, "hidden", 0.0, "tanh")]
    nodes.append(NodeGene(6, "hidden", 0.0, "tanh"))
    pairs = [(0, 5), (1, 2), (6, 2), (0, 2), (6, 6), (1, 6), (5, 3)]
    links = [ConnectionGene(k, s, d, 0.5 + k) for k, (s, d) in enumerate(pairs)]
    return make_genome(2, 3, nodes, links)


def test_held_links_by_hand() -> None:
    batch = flatten([compile_genome(_mixed_genome())])
    links = held_links(batch)
    src = batch.conn_src[links.link_order]
    rec = batch.conn_recurrent[links.link_order]
    by_node = {int(node): e for e, node in enumerate(batch.order)}
    moving = {node: int(links.moving[e]) for node, e in by_node.items()}
    assert moving == {2: 1, 3: 0, 4: 0, 5: 0, 6: 1}

    def node_links(node: int) -> tuple[list[int], list[int]]:
        e = by_node[node]
        a, s, b = batch.conn_start[e], links.conn_split[e], batch.conn_start[e + 1]
        return src[a:s].tolist(), src[s:b].tolist()

    # output 2: its held links (from inputs 1 and 0, in genome order) first, then node 6's
    assert node_links(2) == ([1, 0], [6])
    # node 6: input 1 held, its self-loop (recurrent) moves
    assert node_links(6) == ([1], [6])
    assert rec[batch.conn_start[by_node[6]] + 1] == 1
    # nodes that do not move: every link held; output 4 has none
    assert node_links(5) == ([0], [])
    assert node_links(3) == ([5], [])
    assert node_links(4) == ([], [])
    # the new order is a permutation within each node's links
    assert sorted(links.link_order.tolist()) == list(range(len(batch.conn_src)))


def test_a_network_without_recurrent_links_never_moves() -> None:
    rng = np.random.default_rng(3)
    batch = flatten([compile_genome(fully_connected(26, 3, rng))])
    links = held_links(batch)
    assert links.moving.tolist() == [0, 0, 0]
    assert links.link_order.tolist() == list(range(len(batch.conn_src)))
    assert links.conn_split.tolist() == batch.conn_start[1:].tolist()


@pytest.mark.parametrize(
    ("task_name", "sensor_period", "layout"),
    [
        ("sharing", 2, "world"),
        ("sharing", 3, "world"),
        ("sharing", 2, "robot"),
        ("aggregation", 2, "world"),
        ("aggregation", 3, "robot"),
    ],
)
def test_held_steps_equal_computing_every_step(
    taichi_cpu, task_name: str, sensor_period: int, layout: str
) -> None:
    task = get_task(task_name)
    rng = np.random.default_rng(5)
    genomes = [fully_connected(task.n_inputs, 3, rng) for _ in range(2)]
    genomes += [random_complex(task.n_inputs, rng, hidden=h) for h in (1, 4, 8)]
    genomes.append(random_complex(task.n_inputs, rng, drive=4.0))  # fast: dies early
    phenotypes = [compile_genome(g) for g in genomes]
    assert sum(held_links(flatten(phenotypes)).moving) > 10
    params = SimParams(sensor_period=sensor_period)  # revive on: the dead can be charged back
    poses = random_poses(2, task.n_robots, params, rng, energy=task.energy)
    steps = 1200 if task.energy else 400  # the sharing runs see deaths and charging
    fast = TaichiSimulator(task, params, layout=layout).run(
        phenotypes, poses, steps=steps, trace=True
    )
    slow = TaichiSimulator(task, params, layout=layout, held_steps=False).run(
        phenotypes, poses, steps=steps, trace=True
    )
    if task.energy:
        assert (fast.death_step >= 0).any()  # deaths happened
    for field in ("final_pose", "final_energy", "death_step", "samples", "stats"):
        assert np.array_equal(getattr(fast, field), getattr(slow, field)), field
    for field in ("pose", "inputs", "outputs"):
        assert np.array_equal(
            getattr(fast.trace, field), getattr(slow.trace, field), equal_nan=True
        ), field
