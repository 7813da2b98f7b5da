"""A world whose robots are all dead for good stops at once (kernels.energy.settled): the rest of
its record is known without running the steps. The records stay exactly those of running every
step, which the robot-parallel layout (no shortcut) still does."""

from __future__ import annotations

import numpy as np
import pytest

from swarmtai.neat.phenotype import compile_genome
from swarmtai.sim.taichi_sim import TaichiSimulator
from swarmtai.tasks import get_task
from swarmtai.tasks.placement import random_poses
from swarmtai.world.params import SimParams
from tests.genomes import full_speed, random_complex
from tests.sim.test_layouts import assert_same


@pytest.mark.parametrize(
    ("revive", "charge_select"), [(True, "nearest"), (False, "nearest"), (True, "still")]
)
def test_a_settled_world_records_what_running_it_would(
    taichi_cpu, revive: bool, charge_select: str
) -> None:
    task = get_task("sharing")
    rng = np.random.default_rng(11)
    genomes = [random_complex(task.n_inputs, rng, drive=4.0) for _ in range(3)]
    genomes.append(full_speed(task.n_inputs))
    phenotypes = [compile_genome(g) for g in genomes]
    # ten times the drain: robots die within a few hundred steps, long before the end
    params = SimParams(
        drain_idle=10 * SimParams().drain_idle,
        drain_motor=10 * SimParams().drain_motor,
        sample_every=10,
        revive=revive,
        charge_select=charge_select,
    )
    poses = random_poses(3, task.n_robots, params, rng, energy=True)
    steps = 800
    runs = {
        layout: TaichiSimulator(task, params, layout=layout, launch_steps=chunk).run(
            phenotypes, poses, steps=steps, trace=True
        )
        for layout, chunk in (("world", None), ("robot", None))
    }
    chunked = TaichiSimulator(task, params, launch_steps=97).run(
        phenotypes, poses, steps=steps, trace=True
    )
    world, robot = runs["world"], runs["robot"]
    assert (world.death_step >= 0).all()  # every robot died ...
    assert world.death_step.max() < steps - 100  # ... long before the end
    for other in (robot, chunked):
        assert_same(world, other)
