"""Fitness and behaviour characterisations (paper Eq. 2-8) and the harmonic mean."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swarmtai.neat.phenotype import compile_genome
from swarmtai.tasks import get_task
from swarmtai.tasks.aggregation import cluster_counts
from swarmtai.tasks.base import harmonic_mean
from swarmtai.world.params import SimParams
from tests.genomes import always_stop

D_MAX = math.hypot(1.5, 1.5)


@pytest.mark.parametrize(
    ("points", "clusters"),
    [
        ([(0, 0), (0.2, 0), (0.4, 0)], 1),  # a chain: single linkage joins it
        ([(0, 0), (0.3, 0)], 2),
        ([(0, 0), (0.25, 0)], 2),  # exactly 0.25 apart is not "closer than"
        ([(0, 0), (1, 1), (0.1, 0.1), (1.1, 1.0), (-1, 1)], 3),
        ([(0, 0), (0.2, 0), (0.2, 0.2), (0, 0.2), (0.1, 0.1), (0.3, 0.3), (0.45, 0.45)], 1),
    ],
)
def test_cluster_counts(points, clusters) -> None:
    assert cluster_counts(np.array(points, float), 0.25) == clusters


def test_harmonic_mean_with_floor() -> None:
    assert harmonic_mean(np.array([[0.5, 0.25]]))[0] == pytest.approx(2 / (2 + 4))
    assert harmonic_mean(np.array([[0.0, 1.0]]))[0] == pytest.approx(2 / (1e4 + 1))


GRID = [(-1.0, -1.0), (-0.5, -1.0), (0.0, -1.0), (0.5, -1.0), (1.0, -1.0), (-1.0, -0.5), (1.0, 0.5)]


def test_still_robots_half_a_metre_apart(make_sim) -> None:
    """7 stopped robots, every pair >= 0.5 m apart: every sample has 7 clusters, b_cl = 1;
    b_cm and F_a follow from the fixed positions (Eq. 2-5)."""
    sim = make_sim("aggregation")
    poses = np.array([[[x, y, 0.0] for x, y in GRID]])
    result = sim.run([compile_genome(always_stop(17))], poses)
    task = get_task("aggregation")
    b = task.behaviours(result, sim.params)
    assert b["cl"].shape == (1, 50)
    assert np.all(b["cl"] == 1.0)
    xy = np.array(GRID)
    mean_dist = np.linalg.norm(xy - xy.mean(axis=0), axis=1).mean()
    assert np.allclose(b["cm"], mean_dist / D_MAX, rtol=1e-6)
    assert np.array_equal(b["cmcl"], np.concatenate([b["cm"], b["cl"]], axis=1))
    assert task.trial_fitness(result, sim.params)[0, 0] == pytest.approx(
        1 - mean_dist / D_MAX, rel=1e-6
    )


def test_aggregation_samples_every_five_seconds(taichi_sims) -> None:
    sim = taichi_sims["aggregation"]
    poses = np.array([[[x, y, 0.0] for x, y in GRID]])
    result = sim.run([compile_genome(always_stop(17))], poses, steps=120)
    assert result.samples.shape == (1, 1, 2, 7, 2)  # after steps 50 and 100


def test_sharing_fitness_formula_on_synthetic_records() -> None:
    """F_s = 0.9 |a_T|/N + 0.1 sum e / (T N emax) with 2 of 5 surviving (Eq. 6)."""
    from swarmtai.world.result import SimResult

    death = np.array([[[-1, -1, 10, 20, 30]]], np.int32)
    stats = np.zeros((1, 1, 5))
    stats[..., 0] = 0.5 * 2500 * 5 * 1000  # half the maximum energy integral
    stats[..., 1] = 2500
    stats[..., 2] = 2500 * 800.0
    stats[..., 3] = 2500 * 0.25
    stats[..., 4] = 2500 * 1.0
    r = SimResult(
        np.zeros((1, 1, 5, 3)), np.zeros((1, 1, 5)), death, np.zeros((1, 1, 0, 5, 2)), stats
    )
    task, params = get_task("sharing"), SimParams()
    assert task.trial_fitness(r, params)[0, 0] == pytest.approx(0.9 * 2 / 5 + 0.1 * 0.5)
    b = task.behaviours(r, params)
    assert b["simple"][0] == pytest.approx([0.4, 0.8])
    assert b["extra"][0] == pytest.approx([0.4, 0.8, 0.25, 1.0 / D_MAX])


def test_arithmetic_trial_mean_by_hand() -> None:
    """run.trial_mean = "arithmetic": (0.2 + 0.4 + 0) / 3 = 0.2, unfloored; the harmonic mean
    of the same trials is 3 / (5 + 2.5 + 1e4) (the zero trial floored at 1e-4)."""
    from swarmtai.tasks.base import combine_trials

    trials = np.array([[0.2, 0.4, 0.0], [1.0, 0.5, 0.5]])
    assert combine_trials(trials, "arithmetic").tolist() == pytest.approx(
        [0.2, 2.0 / 3.0], abs=1e-15
    )
    assert combine_trials(trials, "harmonic")[0] == pytest.approx(3 / (5 + 2.5 + 1e4), rel=1e-12)
    assert combine_trials(trials, "harmonic")[1] == pytest.approx(3 / (1 + 2 + 2), rel=1e-12)
    with pytest.raises(ValueError, match="unknown trial mean"):
        combine_trials(trials, "geometric")


def test_evaluate_combines_the_trials_as_configured(taichi_sims) -> None:
    """The same simulated trials, combined both ways: the arithmetic mean is the mean of the
    trial fitnesses, the harmonic mean at most that (equal only when every trial is alike)."""
    from swarmtai.evaluation import evaluate
    from swarmtai.tasks.placement import random_poses
    from tests.genomes import full_speed

    task = get_task("sharing")
    sim = taichi_sims["sharing"]
    genomes = [always_stop(task.n_inputs), full_speed(task.n_inputs)]
    poses = random_poses(4, task.n_robots, sim.params, np.random.default_rng(3), energy=True)
    arithmetic = evaluate(task, sim, genomes, poses, trial_mean="arithmetic")
    harmonic = evaluate(task, sim, genomes, poses)
    assert np.array_equal(arithmetic.trial_fitness, harmonic.trial_fitness)
    assert arithmetic.fitness.tolist() == arithmetic.trial_fitness.mean(axis=1).tolist()
    assert harmonic.fitness.tolist() == harmonic_mean(harmonic.trial_fitness).tolist()
    assert np.all(harmonic.fitness <= arithmetic.fitness + 1e-15)


def test_trial_mean_is_a_checked_configuration_key() -> None:
    from swarmtai.config import build_config
    from swarmtai.errors import SwarmtaiError

    assert build_config("sharing-fit").run.trial_mean == "harmonic"  # the paper's, the default
    config = build_config("sharing-fit", ["run.trial_mean=arithmetic"])
    assert config.run.trial_mean == "arithmetic"
    assert config.to_dict()["run"]["trial_mean"] == "arithmetic"
    with pytest.raises(SwarmtaiError, match=r"run\.trial_mean must be one of harmonic, arithmetic"):
        build_config("sharing-fit", ["run.trial_mean=geometric"])
