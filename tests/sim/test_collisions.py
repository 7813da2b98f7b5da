"""The deterministic collision rules (stop, slide): robots never overlap each other or the walls
(docs/model.md, "Collisions")."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from swarmtai.neat.phenotype import compile_genome
from swarmtai.tasks.placement import random_poses
from swarmtai.world.params import SimParams
from tests.genomes import full_speed, random_complex
from tests.sim.test_energy import poses_with

TOL = 1e-6  # float32 positions, checked in float64


def assert_no_overlap(pose: np.ndarray, radius: float = 0.04, half: float = 1.5) -> None:
    """pose (..., steps, R, 3)."""
    xy = pose[..., :2].astype(np.float64)
    assert np.all(np.abs(xy) <= half - radius + TOL)
    delta = xy[..., :, None, :] - xy[..., None, :, :]
    dist = np.linalg.norm(delta, axis=-1)
    n = xy.shape[-2]
    dist[..., np.arange(n), np.arange(n)] = np.inf
    assert dist.min() >= 2 * radius - TOL


@pytest.mark.parametrize("task", ["aggregation", "sharing"])
def test_long_random_runs_never_overlap(taichi_sims, task: str) -> None:
    sim = taichi_sims[task]
    rng = np.random.default_rng(11)
    genomes = [random_complex(sim.spec.n_inputs, rng) for _ in range(12)]
    poses = random_poses(4, sim.spec.robots, sim.params, rng, energy=sim.spec.energy)
    result = sim.run([compile_genome(g) for g in genomes], poses, trace=True)
    assert_no_overlap(result.trace.pose)
    # the runs are not trivial: robots moved and ran into each other or the walls
    travelled = np.abs(np.diff(result.trace.pose[..., :2], axis=2)).sum()
    assert travelled > 100.0


def test_head_on_collision_keeps_previous_positions(make_sim) -> None:
    """Two robots driving at each other stop where the next step would overlap: the gap closes
    by 2 x 12 mm per step, 0.21 m -> 0.09 m after 5 steps; the 6th (0.066 m) is refused."""
    from tests.genomes import full_speed

    sim = make_sim("aggregation")
    far = [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0), (0.0, 1.0)]
    poses = np.array([[[-0.105, 0.0, 0.0], [0.105, 0.0, np.pi], *[[x, y, 0.0] for x, y in far]]])
    result = sim.run([compile_genome(full_speed(17))], poses, steps=20, trace=True)
    gap = np.abs(result.trace.pose[0, 0, :, 1, 0] - result.trace.pose[0, 0, :, 0, 0])
    assert gap[5] == pytest.approx(0.21 - 5 * 0.024, abs=1e-6)
    assert np.all(gap[5:] == gap[5])
    assert_no_overlap(result.trace.pose)


SLIDE = dataclasses.replace(SimParams(), collision="slide")
STEP = 0.12 * 0.1  # full speed, one step


@pytest.mark.parametrize("rule", ["stop", "slide"])
def test_full_speed_into_a_wall_at_45_degrees(make_sim, rule: str) -> None:
    """A robot 5 mm from the wall limit (x = 1.455, limit 1.46) drives at 45 degrees into it.
    Step 1 would reach x = 1.455 + 0.012 cos 45 = 1.4635 > 1.46. The stop rule keeps it where it
    is for good; the slide rule drops the blocked x component and slides along the wall by
    0.3 * 0.012 sin 45 = 2.5456 mm per step (Simbad's mean wall factor)."""
    sim = make_sim("sharing", dataclasses.replace(SimParams(), collision=rule))
    poses = poses_with([(1.455, 0.0, math.pi / 4)])
    pose = sim.run([compile_genome(full_speed(26))], poses, steps=10, trace=True).trace.pose
    x, y = pose[0, 0, :, 0, 0], pose[0, 0, :, 0, 1]
    assert x.tolist() == pytest.approx([1.455] * 11, abs=1e-6)
    slide = 0.3 * STEP * math.sin(math.pi / 4) if rule == "slide" else 0.0
    assert y.tolist() == pytest.approx([k * slide for k in range(11)], abs=2e-6)


def test_slide_around_a_robot_by_hand(make_sim) -> None:
    """Robot 0 at the origin drives along +x; robot 1 stands at (0.07, 0.045), 0.0832 m away.
    The full step to (0.012, 0) would overlap robot 1 (0.0734 < 0.08), so the slide rule
    removes the step's component towards robot 1 along n = (p0 - p1) / |p0 - p1| and scales
    the rest by 0.75: d' = 0.75 (d - (d.n) n). The stop rule does not move robot 0 at all."""
    p1 = np.array([0.07, 0.045])
    first = [(0.0, 0.0, 0.0), (0.07, 0.045, math.pi / 2)]
    d = np.array([STEP, 0.0])
    n = -p1 / np.linalg.norm(p1)
    expected = 0.75 * (d - (d @ n) * n)
    assert np.linalg.norm(expected - p1) > 0.08  # the slide is free
    for rule, want in (("slide", expected), ("stop", np.zeros(2))):
        sim = make_sim("sharing", dataclasses.replace(SimParams(), collision=rule))
        pose = sim.run([compile_genome(full_speed(26))], poses_with(first), steps=1, trace=True)
        got = pose.trace.pose[0, 0, 1, 0, :2].astype(np.float64)
        assert got.tolist() == pytest.approx(want.tolist(), abs=1e-6)
        # robot 1 moved after robot 0, straight up, unhindered
        assert pose.trace.pose[0, 0, 1, 1, 1] == pytest.approx(0.045 + STEP, abs=1e-6)


@pytest.mark.parametrize("task", ["aggregation", "sharing"])
def test_slide_runs_never_overlap_and_match_the_reference_start(taichi_sims, task: str) -> None:
    """Long random runs under the slide rule never overlap, robots do slide (a robot at a wall
    moves along it), and the kernel agrees with the reference over the first steps."""
    from swarmtai.sim.reference import ReferenceSimulator
    from swarmtai.sim.taichi_sim import TaichiSimulator

    tk = taichi_sims[task].spec
    sim = TaichiSimulator(tk, SLIDE)
    rng = np.random.default_rng(12)
    genomes = [compile_genome(random_complex(tk.n_inputs, rng, drive=3.0)) for _ in range(6)]
    poses = random_poses(3, tk.robots, SLIDE, rng, energy=tk.energy)
    pose = sim.run(genomes, poses, steps=1500, trace=True).trace.pose
    assert_no_overlap(pose)
    ref = ReferenceSimulator(tk, SLIDE).run(genomes[:2], poses[:2], steps=30, trace=True)
    assert np.abs(ref.trace.pose[..., :2] - pose[:2, :2, :31, :, :2]).max() < 1e-4
