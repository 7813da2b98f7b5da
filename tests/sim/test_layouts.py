"""The two kernel layouts give the same results (issue 6): the CPU's world-parallel layout and
the GPU's robot-parallel one (three launches per step), with NumPy or device-resident arrays.
Run here on the CPU backend; on a GPU the robot layout is the default."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from swarmtai.neat.genome import ConnectionGene, io_nodes, make_genome
from swarmtai.neat.phenotype import compile_genome
from swarmtai.sim.taichi_sim import TaichiSimulator
from swarmtai.tasks import get_task
from swarmtai.tasks.placement import random_poses
from swarmtai.world.layout import STOP_THRESHOLD
from swarmtai.world.params import SimParams
from tests.genomes import random_complex

FIELDS = ("final_pose", "final_energy", "death_step", "samples", "stats")


def assert_same(ref, other) -> None:
    """Two runs' results and traces are the same bit for bit (NaN where a robot was dead)."""
    for field in FIELDS:
        assert np.array_equal(getattr(ref, field), getattr(other, field)), field
    assert (ref.trace is None) == (other.trace is None)
    if ref.trace is None:
        return
    for field in ("pose", "energy", "inputs", "outputs", "charging"):
        assert np.array_equal(
            getattr(ref.trace, field), getattr(other.trace, field), equal_nan=True
        ), field


def _state_in_arrays(monkeypatch) -> None:
    """Make the world layout keep every swarm's state in the arrays (as for large swarms)."""
    from swarmtai.kernels import launch

    monkeypatch.setattr(launch, "LOCAL_ROBOTS", 0)


@pytest.mark.parametrize(
    ("task_name", "robots"),
    [("sharing", 5), ("aggregation", 7), ("sharing", 8), ("aggregation", 12), ("sharing", 30)],
)
@pytest.mark.parametrize(
    ("layout", "device"),
    [("robot", False), ("robot", True), ("world", True), ("world-arrays", False)],
)
def test_layouts_agree_bit_for_bit(
    taichi_cpu, monkeypatch, task_name, robots, layout, device
) -> None:
    """The reference run is the default: the world layout, with a thread-local state for
    swarms of up to LOCAL_ROBOTS robots (8: the swarm of 8 fills it), the state in the arrays
    for larger ones (12: without the neighbour grid, 30: with it)."""
    task = get_task(task_name, robots)
    rng = np.random.default_rng(robots)
    phenotypes = [compile_genome(random_complex(task.n_inputs, rng, drive=d)) for d in (0.0, 4.0)]
    poses = random_poses(2, robots, SimParams(), rng, energy=task.energy)
    steps = 1100 if task.energy else 300  # the sharing runs see deaths (drive 4) and charging
    ref = TaichiSimulator(task).run(phenotypes, poses, steps=steps, trace=True)
    if layout == "world-arrays":
        _state_in_arrays(monkeypatch)
        layout = "world"
    other = TaichiSimulator(task, layout=layout, device_arrays=device).run(
        phenotypes, poses, steps=steps, trace=True
    )
    assert_same(ref, other)
    if task.energy:
        assert np.any(ref.death_step > 0)


def test_auto_layout_per_backend(taichi_cpu) -> None:
    sim = TaichiSimulator(get_task("sharing"))
    assert (sim.layout, sim.device) == ("world", False)


@pytest.mark.parametrize("robots", [5, 30])
def test_layouts_agree_under_the_slide_rule(taichi_cpu, robots: int) -> None:
    """The sequential slide rule runs one thread per world in the robot layout: same results."""

    task = get_task("sharing", robots)
    params = dataclasses.replace(SimParams(), collision="slide")
    rng = np.random.default_rng(40 + robots)
    phenotypes = [compile_genome(random_complex(task.n_inputs, rng, drive=d)) for d in (0.0, 4.0)]
    poses = random_poses(2, robots, params, rng, energy=True)
    ref = TaichiSimulator(task, params).run(phenotypes, poses, steps=600, trace=True)
    other = TaichiSimulator(task, params, layout="robot", device_arrays=True).run(
        phenotypes, poses, steps=600, trace=True
    )
    for field in FIELDS:
        assert np.array_equal(getattr(ref, field), getattr(other, field)), field
    assert np.array_equal(ref.trace.pose, other.trace.pose)


@pytest.mark.parametrize("local", [True, False])
def test_a_batch_cut_into_launches_equals_one_launch(taichi_cpu, monkeypatch, local) -> None:
    """The world layout run as launches of 170 steps (the state goes back to the arrays and is
    loaded again at every cut, also mid-sensor-period) gives the one launch's results."""
    task = get_task("sharing")
    rng = np.random.default_rng(11)
    phenotypes = [compile_genome(random_complex(task.n_inputs, rng, drive=d)) for d in (0.0, 4.0)]
    poses = random_poses(3, task.n_robots, SimParams(), rng, energy=True)
    if not local:
        _state_in_arrays(monkeypatch)
    one = TaichiSimulator(task).run(phenotypes, poses, steps=1100, trace=True)
    cut = TaichiSimulator(task, launch_steps=170).run(phenotypes, poses, steps=1100, trace=True)
    for field in FIELDS:
        assert np.array_equal(getattr(one, field), getattr(cut, field)), field
    assert np.array_equal(one.trace.inputs, cut.trace.inputs, equal_nan=True)
    assert np.any(one.death_step > 0)


@pytest.mark.parametrize("trace", [False, True])
def test_layouts_agree_on_wide_turns(taichi_cpu, trace) -> None:
    """Fast wheels (1 m/s) turn a robot by more than SERIES_TURN (0.5 rad) in half a step, up
    to 1.9 rad, where the arc takes the library's sine and cosine (the series would be off by
    1e-6 at 1.5 rad): the swarm's lanes (the world layout's act_swarm) take them for just those
    lanes and move every robot as the robot layout does, traced or not."""
    from swarmtai.kernels.geometry import SERIES_TURN

    task = get_task("aggregation")
    params = dataclasses.replace(SimParams(), max_speed=1.0)
    rng = np.random.default_rng(11)
    phenotypes = [compile_genome(random_complex(task.n_inputs, rng, drive=4.0)) for _ in range(3)]
    poses = random_poses(2, task.n_robots, params, rng, energy=False)
    traced = TaichiSimulator(task, params).run(phenotypes, poses, steps=300, trace=True)
    out = traced.trace.outputs
    half = params.dt * params.max_speed * (out[..., 1] - out[..., 0]) / params.wheel_base
    stopped = out[..., 2] > STOP_THRESHOLD
    assert np.any((np.abs(half) > 3 * SERIES_TURN) & ~stopped)
    assert np.any((np.abs(half) <= SERIES_TURN) & ~stopped)
    world = TaichiSimulator(task, params).run(phenotypes, poses, steps=300, trace=trace)
    robot = TaichiSimulator(task, params, layout="robot").run(
        phenotypes, poses, steps=300, trace=trace
    )
    assert_same(world, robot)
    assert np.array_equal(world.final_pose, traced.final_pose)


def test_launch_steps_must_be_positive(taichi_cpu) -> None:
    with pytest.raises(ValueError, match="launch_steps"):
        TaichiSimulator(get_task("sharing"), launch_steps=0)


def feedforward(n_inputs: int, rng: np.random.Generator):
    """Four random inputs linked to each output with random weights: no recurrent link."""
    nodes = io_nodes(n_inputs, 3, [0.5, 0.5, -3.0])
    sources = [rng.choice(n_inputs, size=4, replace=False) for _ in range(3)]
    links = [
        ConnectionGene(4 * o + k, int(i), n_inputs + o, float(rng.uniform(-2, 2)))
        for o in range(3)
        for k, i in enumerate(sources[o])
    ]
    return make_genome(n_inputs, 3, nodes, links)


REVIVAL = {
    "energy_max": 100.0,
    "charge_distance": 3.0,
    "charge_tolerance": 10.0,
    "charge_delay": 150,
    "sensor_period": 3,
}
"""A station that holds the robot nearest it at the start for good (every robot is within 3 m,
none drifts 10 m) and charges it only from step 151: it dies first (E_max 100) and revives.
A sensor period of 3 lets the revival land on either parity of the node slots."""


@pytest.mark.parametrize(
    ("layout", "device"), [("robot", False), ("world", True), ("world-arrays", False)]
)
def test_layouts_agree_through_a_revival(taichi_cpu, monkeypatch, layout, device) -> None:
    """A robot that dies while held and is charged back to life resumes the network state it
    died with (recurrent and feedforward genomes) in every layout, bit for bit."""

    task = get_task("sharing")
    params = dataclasses.replace(SimParams(), **REVIVAL)
    rng = np.random.default_rng(5)
    genomes = [random_complex(task.n_inputs, rng, drive=d) for d in (0.0, 1.0)]
    genomes.append(feedforward(task.n_inputs, rng))  # copied between sensor updates
    phenotypes = [compile_genome(g) for g in genomes]
    poses = random_poses(3, task.n_robots, params, rng, energy=True)
    ref = TaichiSimulator(task, params).run(phenotypes, poses, steps=400, trace=True)
    if layout == "world-arrays":
        _state_in_arrays(monkeypatch)
        layout = "world"
    other = TaichiSimulator(task, params, layout=layout, device_arrays=device).run(
        phenotypes, poses, steps=400, trace=True
    )
    assert_same(ref, other)
    energy = ref.trace.energy
    revived = (energy[:, :, 151] == 0.0) & (energy[:, :, -1] > 0.0)
    assert revived.sum() >= 6  # in most of the 9 worlds the held robot came back
