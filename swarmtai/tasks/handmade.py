"""A hand-made resource-sharing controller: a NEAT genome built from rules a reader can follow.

It checks that the task's upper end is reachable by a controller the evolved networks can
express (the task's 26 inputs, 3 sigmoid outputs, tanh hidden nodes, no recurrent link), and
gives users a baseline to compare evolved controllers with. The rules, each one or two hidden nodes:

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

``examples/sharing-handmade.json`` is :func:`handmade_sharing` saved
(``tests/tasks/test_handmade.py`` checks it); evaluate it with ``swarmtai evaluate
examples/sharing-handmade.json --task sharing --trials 100`` (docs/model.md, "Calibrating the
station", gives its figures under the default model and under swarmtai 0.1's station).
"""

from __future__ import annotations

from swarmtai.errors import SwarmtaiError
from swarmtai.neat.genome import ConnectionGene, Genome, NodeGene, io_nodes, make_genome
from swarmtai.tasks.sharing import Sharing
from swarmtai.world.layout import SECTORS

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

RULE_NODES = 9
"""Hidden nodes, numbered after the outputs: hungry, charging, far, park, toward, away,
search, ahead, wait."""
AHEAD = -0.68
"""Robot-sensor reading below which a robot straight ahead is close (4 cm from the perimeter)."""


def handmade_sharing(task: Sharing | None = None) -> Genome:
    """The controller as a genome for ``task``'s network (the paper's sharing task by default):
    its inputs and outputs from the task's world, the rules' hidden nodes numbered after the
    outputs. The rules read 8-sector rings, so the world must have them."""
    spec = (task or Sharing()).spec
    n_in, n_out = spec.n_inputs, spec.n_outputs
    rings = {slot.name: slot.width for slot in spec.inputs}
    if n_out != 3 or any(rings.get(n) != SECTORS for n in ("obstacle", "robot", "station")):
        raise SwarmtaiError(
            "the hand-made controller needs 8-sector obstacle, robot and station rings and "
            f"the 3 outputs; {spec.name} has {rings} and {n_out} outputs"
        )
    obstacle, robot, station_at = (spec.offset(n) for n in ("obstacle", "robot", "station"))
    energy, charging = spec.offset("energy"), spec.offset("charging")
    left_wheel, right_wheel, stop = n_in, n_in + 1, n_in + 2
    (hungry, charge, far, park, toward, away, search, ahead, wait) = range(
        n_in + n_out, n_in + n_out + RULE_NODES
    )
    links: list[tuple[int, int, float]] = []
    bias: dict[int, float] = {}

    def node(nid: int, b: float, inputs: dict[int, float]) -> None:
        bias[nid] = b
        links.extend((src, nid, w) for src, w in inputs.items())

    left = [station_at + k for k in (1, 2, 3)]
    right = [station_at + k for k in (5, 6, 7)]
    station = [station_at + k for k in range(SECTORS)]
    # 1. hungry: tanh(G (HUNGRY - energy)) = +1 below the threshold
    node(hungry, G * HUNGRY, {energy: -G})
    # 3. charging and not full: charging - 1 + 0.9 (FULL - energy) > 0 only with charging = +1
    node(charge, G * (0.9 * FULL - 1.0), {charging: G, energy: -0.9 * G})
    # 5. park: not hungry and no station near
    node(far, -G * (8.0 - NEAR), dict.fromkeys(station, G))
    node(park, -G, {hungry: -G, far: G})
    # 2. seek: the steering signal, passed only while hungry (else both nodes sit at -1)
    steer = {**dict.fromkeys(left, 1.0), **dict.fromkeys(right, -1.0)}
    node(toward, -G, {**steer, hungry: G})
    node(away, -G, {**{k: -w for k, w in steer.items()}, hungry: G})
    # sweep: hungry and no station near
    node(search, -G, {hungry: G, far: G})
    # wait: hungry, the station near and a robot close ahead (the one charging)
    node(ahead, G * AHEAD, {robot: -G})
    node(wait, -2 * G, {hungry: G, far: -G, ahead: G})
    # stop output: stop if charging-and-not-full, park or wait
    node(stop, 2 * G, {charge: G, park: G, wait: G})
    # wheels: cruise, slowing near the station ahead; steer; sweep; keep clear
    for wheel, sign in ((left_wheel, 1.0), (right_wheel, -1.0)):
        inputs = {
            station_at: SLOW,
            toward: sign * STEER / 2,
            away: -sign * STEER / 2,
            search: -sign * SEARCH / 2,
            obstacle: -sign * AVOID_FRONT,
            obstacle + 1: -sign * AVOID_SIDE,
            obstacle + 2: -sign * AVOID_SIDE,
            obstacle + 6: sign * AVOID_SIDE,
            obstacle + 7: sign * AVOID_SIDE,
            robot + 1: -sign * AVOID_ROBOT,
            robot + 7: sign * AVOID_ROBOT,
        }
        node(wheel, CRUISE + sign * (AVOID_FRONT - SEARCH / 2), inputs)
    nodes = io_nodes(n_in, n_out, [bias[left_wheel], bias[right_wheel], bias[stop]])
    nodes += [NodeGene(h, "hidden", bias[h], "tanh") for h in range(hungry, wait + 1)]
    genes = [ConnectionGene(i, s, d, w) for i, (s, d, w) in enumerate(links)]
    return make_genome(n_in, n_out, nodes, genes)
