"""What a random initial population scores: the paper's empirical anchors for the model.

The paper reports two numbers about random genomes that pin parameters neither it nor the
original code publishes:

- aggregation (§3.3): "the highest fitness of an initial random population is on average
  approximately 0.55";
- resource sharing (§4.2, footnote): the probability "of randomly generating a solution where at
  least one robot survives until the end (in any of the 10 trials)" is "approximately 1%".

:func:`random_population` measures both exactly as a run's generation 0 is evaluated: the
initial NEAT population of seed s (``default_rng([s, 0])``) in the trials of generation 0
(``default_rng([s, 0, 0])``, per individual unless ``run.placements = "shared"``). The station's
charging distance and delay are calibrated with it at the lower end
(``scripts/charge_distance_curve.py``, docs/model.md).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from swarmtai.config import Config, build_config
from swarmtai.evaluation import evaluate
from swarmtai.evolve import seed_rng, trial_poses
from swarmtai.neat.population import Population
from swarmtai.tasks import get_task


def random_population(
    task_name: str,
    *,
    seeds: Sequence[int] = (0, 1, 2),
    genomes: int = 200,
    trials: int = 10,
    overrides: Sequence[str] = (),
    arch: str = "cpu",
) -> dict[str, Any]:
    """Best and mean fitness, and the share of genomes with a survivor (some robot alive at the
    end of at least one trial), of each seed's random initial population.

    ``overrides`` are ``section.key=value`` settings applied to the task's fitness preset.
    """
    from swarmtai.sim.taichi_sim import TaichiSimulator

    def seeded(seed: int) -> Config:
        sizes = [f"neat.population={genomes}", f"run.trials={trials}", f"run.seed={seed}"]
        return build_config(get_task(task_name).fit_preset, [*overrides, *sizes])

    first = seeded(seeds[0])
    task = get_task(task_name, first.run.robots)
    simulator = TaichiSimulator(task, first.sim, arch=arch)
    rows = []
    for seed in seeds:
        config = seeded(seed)
        population = Population(task.n_inputs, task.n_outputs, config.neat, seed_rng(seed, 0))
        members = population.ask()
        poses = trial_poses(config, task, 0, len(members))
        ev = evaluate(task, simulator, members, poses)
        survived = np.any(ev.result.death_step == -1, axis=(1, 2))
        rows.append(
            {
                "seed": seed,
                "best_fitness": float(ev.fitness.max()),
                "mean_fitness": float(ev.fitness.mean()),
                "survivor_share": float(survived.mean()),
            }
        )
    return {
        "task": task_name,
        "fit_preset": get_task(task_name).fit_preset,
        "genomes": genomes,
        "trials": trials,
        "overrides": list(overrides),
        "seeds": rows,
        "best_fitness": float(np.mean([r["best_fitness"] for r in rows])),
        "survivor_share": float(np.mean([r["survivor_share"] for r in rows])),
    }


def format_random_population(result: dict[str, Any]) -> str:
    """One line per seed and the mean, for a terminal."""
    lines = [
        f"random initial populations, {get_task(result['task']).label} "
        f"({result['fit_preset']}): {result['genomes']} genomes x "
        f"{result['trials']} trials {' '.join(result['overrides'])}".rstrip(),
        f"{'seed':<6}{'best fitness':>14}{'mean fitness':>14}{'with a survivor':>17}",
    ]
    energy = get_task(result["task"]).energy  # without energy every robot survives

    def share(value: float) -> str:
        return f"{100 * value:>16.1f}%" if energy else f"{'-':>17}"

    for row in result["seeds"]:
        lines.append(
            f"{row['seed']:<6}{row['best_fitness']:>14.3f}{row['mean_fitness']:>14.3f}"
            f"{share(row['survivor_share'])}"
        )
    lines.append(
        f"{'mean':<6}{result['best_fitness']:>14.3f}{'':>14}{share(result['survivor_share'])}"
    )
    return "\n".join(lines)
