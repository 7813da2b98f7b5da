"""A hand-made resource-sharing controller: a NEAT genome built from rules a reader can follow.

It checks that the task's upper end is reachable by a controller the evolved networks can
express (26 inputs, 3 sigmoid outputs, tanh hidden nodes, no recurrent link), and gives users a
baseline to compare evolved controllers with. The rules, each one or two hidden nodes:

1. **hungry** while the energy input is below ``HUNGRY`` (energy under 85 %);
2. **seek** while hungry: turn towards the side whose station sectors read nearer (sectors 1-4
   on the left, 5-7 on the right), and slow down as the front sector nears the station (the
   last 5 cm, where every station ray starts inside the station, are driven straight and slow);
3. **stop** while the charging input reads +1 and the energy is not yet full (``FULL``);
4. **leave** when full: with the charging input still on but the energy full, drive on, away;
5. **park**: a robot that is not hungry and sees no station near (all sectors summed above
   ``8 - NEAR``) stops, spending the idle 5 units/s instead of 10;
6. **wait**: a hungry robot near the station with a robot close ahead (4 cm: the one
   charging, as a rule) stops instead of pushing it;
7. **keep clear** of walls and robots: turn away from the side whose sectors read nearer.

Run from the repository root; it writes ``examples/sharing-handmade.json`` and prints its
fitness and survivors over 100 trials under the default model and under swarmtai 0.1's rules:

    python scripts/handmade_sharing.py [--trials 100] [--seed 0] [--out FILE]
"""

from __future__ import annotations

import argparse
import dataclasses
import json

import numpy as np

from swarmtai.neat.genome import ConnectionGene, Genome, NodeGene, io_nodes, make_genome
from swarmtai.world.layout import CHARGING, ENERGY, OBSTACLE, ROBOT, STATION

N_IN, N_OUT = 26, 3
LEFT, RIGHT, STOP = N_IN, N_IN + 1, N_IN + 2
G = 20.0
"""Gain of a rule's hidden node: tanh(20 x) is +-1 once |x| > 0.15 (a threshold)."""
HUNGRY = 0.7
"""Energy input (2 E / E_max - 1) below which a robot seeks the station: E < 850."""
FULL = 0.99
"""Energy input above which a charging robot leaves: E > 995."""
NEAR = 1.0
"""The station is near when its 8 sectors sum to less than 8 - NEAR (one reads below 0)."""
CRUISE, SLOW = 2.5, 0.9
"""Wheel net input: CRUISE + SLOW x (front station sector): about 0.94 vmax with the station
far ahead or unseen, 0.66 vmax touching it."""
STEER, SEARCH = 3.0, 0.15
"""Steering towards the station while hungry, and the slow left turn that sweeps for it."""
AVOID_FRONT, AVOID_SIDE, AVOID_ROBOT = 1.5, 2.0, 0.5

(
    HUNGRY_NODE,
    CHARGE_NODE,
    FAR_NODE,
    PARK_NODE,
    TOWARD_NODE,
    AWAY_NODE,
    SEARCH_NODE,
    AHEAD_NODE,
    WAIT_NODE,
) = range(29, 38)
AHEAD = -0.68
"""Robot-sensor reading below which a robot straight ahead is close (4 cm from the perimeter)."""


def handmade() -> Genome:
    """The controller as a genome (node ids 29-34 are the rules' hidden nodes)."""
    links: list[tuple[int, int, float]] = []
    bias: dict[int, float] = {}

    def node(nid: int, b: float, inputs: dict[int, float]) -> None:
        bias[nid] = b
        links.extend((src, nid, w) for src, w in inputs.items())

    left = [STATION + k for k in (1, 2, 3)]
    right = [STATION + k for k in (5, 6, 7)]
    station = [STATION + k for k in range(8)]
    # 1. hungry: tanh(G (HUNGRY - energy)) = +1 below the threshold
    node(HUNGRY_NODE, G * HUNGRY, {ENERGY: -G})
    # 3. charging and not full: charging - 1 + 0.9 (FULL - energy) > 0 only with charging = +1
    node(CHARGE_NODE, G * (0.9 * FULL - 1.0), {CHARGING: G, ENERGY: -0.9 * G})
    # 5. park: not hungry and no station near
    node(FAR_NODE, -G * (8.0 - NEAR), dict.fromkeys(station, G))
    node(PARK_NODE, -G, {HUNGRY_NODE: -G, FAR_NODE: G})
    # 2. seek: the steering signal, passed only while hungry (else both nodes sit at -1)
    steer = {**dict.fromkeys(left, 1.0), **dict.fromkeys(right, -1.0)}
    node(TOWARD_NODE, -G, {**steer, HUNGRY_NODE: G})
    node(AWAY_NODE, -G, {**{k: -w for k, w in steer.items()}, HUNGRY_NODE: G})
    # sweep: hungry and no station near
    node(SEARCH_NODE, -G, {HUNGRY_NODE: G, FAR_NODE: G})
    # wait: hungry, the station near and a robot close ahead (the one charging)
    node(AHEAD_NODE, G * AHEAD, {ROBOT: -G})
    node(WAIT_NODE, -2 * G, {HUNGRY_NODE: G, FAR_NODE: -G, AHEAD_NODE: G})
    # stop output: stop if charging-and-not-full, park or wait
    node(STOP, 2 * G, {CHARGE_NODE: G, PARK_NODE: G, WAIT_NODE: G})
    # wheels: cruise, slowing near the station ahead; steer; sweep; keep clear
    for wheel, sign in ((LEFT, 1.0), (RIGHT, -1.0)):
        inputs = {
            STATION: SLOW,
            TOWARD_NODE: sign * STEER / 2,
            AWAY_NODE: -sign * STEER / 2,
            SEARCH_NODE: -sign * SEARCH / 2,
            OBSTACLE: -sign * AVOID_FRONT,
            OBSTACLE + 1: -sign * AVOID_SIDE,
            OBSTACLE + 2: -sign * AVOID_SIDE,
            OBSTACLE + 6: sign * AVOID_SIDE,
            OBSTACLE + 7: sign * AVOID_SIDE,
            ROBOT + 1: -sign * AVOID_ROBOT,
            ROBOT + 7: sign * AVOID_ROBOT,
        }
        node(wheel, CRUISE + sign * (AVOID_FRONT - SEARCH / 2), inputs)
    nodes = io_nodes(N_IN, N_OUT, [bias[LEFT], bias[RIGHT], bias[STOP]])
    nodes += [NodeGene(h, "hidden", bias[h], "tanh") for h in range(HUNGRY_NODE, WAIT_NODE + 1)]
    genes = [ConnectionGene(i, s, d, w) for i, (s, d, w) in enumerate(links)]
    return make_genome(N_IN, N_OUT, nodes, genes)


def evaluate_handmade(genome: Genome, trials: int, seed: int, legacy: bool) -> dict:
    from swarmtai.evaluation import evaluate
    from swarmtai.sim.taichi_sim import TaichiSimulator
    from swarmtai.tasks import get_task
    from swarmtai.tasks.placement import random_poses
    from swarmtai.world.params import LEGACY_STATION, SimParams

    task = get_task("sharing")
    params = dataclasses.replace(SimParams(), **LEGACY_STATION) if legacy else SimParams()
    rng = np.random.default_rng(seed)
    poses = random_poses(trials, task.n_robots, params, rng, energy=True)
    ev = evaluate(task, TaichiSimulator(task, params), [genome], poses)
    survivors = ev.result.survivors[0]
    return {
        "rules": "swarmtai 0.1" if legacy else "default",
        "fitness": float(ev.fitness[0]),
        "mean_survivors": float(survivors.mean()),
        "survivor_counts": np.bincount(survivors, minlength=6).tolist(),
    }


def main() -> None:
    from swarmtai.neat.genome_json import save_genome
    from swarmtai.sim import backend

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default="examples/sharing-handmade.json")
    args = parser.parse_args()
    backend.init("cpu")
    genome = handmade()
    save_genome(args.out, genome)
    rows = [evaluate_handmade(genome, args.trials, args.seed, legacy) for legacy in (False, True)]
    print(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
