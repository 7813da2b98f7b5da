"""Between two sensor updates a network without recurrent links is not computed again: its held
inputs give every node the value it had in the previous step, which the kernel copies. The copy
must be exact: a run with the shortcut equals, bit for bit, one that computes every step."""

from __future__ import annotations

import numpy as np
import pytest

from swarmtai.neat.genome import ConnectionGene, NodeGene, fully_connected
from swarmtai.neat.phenotype import compile_genome, flatten
from swarmtai.sim import taichi_sim
from swarmtai.sim.params import SimParams
from swarmtai.sim.taichi_sim import TaichiSimulator, feedforward
from swarmtai.tasks import get_task
from swarmtai.tasks.placement import random_poses
from tests.genomes import io_nodes, make_genome, random_complex


def feedforward_with_hidden(n_inputs: int, rng: np.random.Generator):
    """Inputs -> a tanh hidden node -> the left wheel, plus inputs -> every output: no cycle."""
    n_out, h = 3, n_inputs + 3
    nodes = [
        *io_nodes(n_inputs, n_out, rng.uniform(-1, 1, n_out)),
        NodeGene(h, "hidden", 0.2, "tanh"),
    ]
    pairs = [(i, n_inputs + o) for i in range(n_inputs) for o in range(n_out)]
    pairs += [(i, h) for i in range(0, n_inputs, 3)] + [(h, n_inputs)]
    links = [ConnectionGene(k, s, d, float(rng.uniform(-2, 2))) for k, (s, d) in enumerate(pairs)]
    return make_genome(n_inputs, n_out, nodes, links)


def test_the_flag_marks_the_genomes_without_recurrent_links() -> None:
    rng = np.random.default_rng(3)
    genomes = [
        fully_connected(26, 3, rng),
        random_complex(26, rng),  # self-loops and cycles
        feedforward_with_hidden(26, rng),
    ]
    batch = flatten([compile_genome(g) for g in genomes])
    assert feedforward(batch).tolist() == [1, 0, 1]
    assert feedforward(batch).dtype == np.int32


@pytest.mark.parametrize("task_name", ["sharing", "aggregation"])
@pytest.mark.parametrize("sensor_period", [2, 3])
def test_copying_a_feedforward_network_equals_computing_it(
    taichi_cpu, monkeypatch, task_name: str, sensor_period: int
) -> None:
    task = get_task(task_name)
    rng = np.random.default_rng(5)
    genomes = [fully_connected(task.n_inputs, 3, rng) for _ in range(3)]
    genomes += [feedforward_with_hidden(task.n_inputs, rng), random_complex(task.n_inputs, rng)]
    phenotypes = [compile_genome(g) for g in genomes]
    params = SimParams(sensor_period=sensor_period)
    poses = random_poses(2, task.n_robots, params, rng, avoid_station=task.sharing)
    steps = 700
    fast = TaichiSimulator(task, params).run(phenotypes, poses, steps=steps, trace=True)
    monkeypatch.setattr(taichi_sim, "feedforward", lambda b: np.zeros(b.n_genomes, np.int32))
    slow = TaichiSimulator(task, params).run(phenotypes, poses, steps=steps, trace=True)
    for field in ("final_pose", "final_energy", "death_step", "samples", "stats"):
        assert np.array_equal(getattr(fast, field), getattr(slow, field)), field
    for field in ("pose", "inputs", "outputs"):
        assert np.array_equal(
            getattr(fast.trace, field), getattr(slow.trace, field), equal_nan=True
        )
