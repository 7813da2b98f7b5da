"""Step 2, network: each robot's neural controller, evaluated in topological order (paper
§2; docs/evolution.md: ``act(k (b + sum w x))`` with steepness k; recurrent links read the
previous step).

Node values are addressed flat. Node ``i`` has two slots, ``k = 2 i + parity`` (parity = step % 2):
this step's and the previous step's. In each slot a world's robots lie side by side
(:func:`robot_values`), in ``lanes`` places (the swarm's size rounded up to :data:`LANES`), and
the array stores them as vectors of :data:`LANES` floats: flat place ``i`` is component
``i % LANES`` of vector ``i // LANES`` (:func:`value`, :func:`set_value`). So in a swarm of up
to LANES robots a slot is one vector, and one genome's network runs for the whole swarm as
vector arithmetic (:func:`evaluate_swarm`: one load, multiply and add per link for all robots).
A link's code ``2 src + recurrent`` selects its source's slot by ``code ^ parity``: this step's
value for a forward link, the previous step's for a recurrent one (one XOR instead of a branch
per link; get it wrong and every agreement test with the reference fails,
tests/sim/test_agreement.py).

Every path adds a node's links one by one in link order, and Taichi runs without fast-math
(:mod:`swarmtai.sim.backend`), so no compiler may reorder a sum: the swarm's vector sums and a
lone robot's scalar sums give the same floats (tests/sim/test_layouts.py).

Sensor steps compute every node (:func:`evaluate`, :func:`evaluate_swarm`); the held steps in
between compute only the nodes that move and copy the others (:func:`evaluate_held`,
:func:`evaluate_swarm_held`), starting each moving node from the partial sum of its held links
kept at the sensor step (:mod:`swarmtai.sim.held`: which links and nodes those are, and why the
floats are the same; tests/sim/test_held.py).
"""

import taichi as ti

from swarmtai.kernels.activation import squash
from swarmtai.kernels.state import LOCAL_ROBOTS

f32, i32 = ti.f32, ti.i32

LANE_BITS = 3
LANES = 1 << LANE_BITS
"""Floats per stored vector of node values (8: one AVX register of float32). A world's slot
holds ``lanes`` places, the swarm's size rounded up to a multiple of LANES."""
LaneVector = ti.types.vector(LANES, f32)


def lanes_for(n_robots):
    """The places of a world's slot: ``n_robots`` rounded up to a multiple of :data:`LANES`
    (plain Python or a Taichi expression)."""
    return (n_robots + LANES - 1) // LANES * LANES


@ti.func
def lane_get(array: ti.template(), i: i32) -> f32:
    """Flat place ``i`` of an array of lane vectors (the node values or the partial sums)."""
    return array[i >> LANE_BITS][i & (LANES - 1)]


@ti.func
def lane_set(array: ti.template(), i: i32, x: f32):
    """Set flat place ``i`` of an array of lane vectors."""
    array[i >> LANE_BITS][i & (LANES - 1)] = x


@ti.func
def value(A: ti.template(), i: i32) -> f32:
    """Node value at flat place ``i`` (see the module docstring)."""
    return lane_get(A.values, i)


@ti.func
def set_value(A: ti.template(), i: i32, x: f32):
    """Set the node value at flat place ``i``."""
    lane_set(A.values, i, x)


@ti.func
def robot_values(C: ti.template(), w: i32, r: i32) -> i32:
    """Where robot ``r`` of world ``w`` keeps its node values: slot ``k`` (node ``k // 2``, parity
    ``k % 2``) at flat place ``robot_values + k * lanes``. A world's robots lie side by side in
    every slot, so one genome's network can run for the whole swarm at once
    (:func:`evaluate_swarm`)."""
    return w * C.node_stride * C.lanes + r


@ti.func
def world_vectors(C: ti.template(), w: i32) -> i32:
    """World ``w``'s first stored vector of node values: with ``lanes == LANES`` (a swarm of up
    to LANES robots) its slot ``k`` is vector ``world_vectors + k``, all its robots at once."""
    return robot_values(C, w, 0) >> LANE_BITS


@ti.func
def robot_partials(C: ti.template(), w: i32, r: i32) -> i32:
    """Where robot ``r`` of world ``w`` keeps its nodes' partial sums: node ``i``'s at
    ``robot_partials + i * lanes`` (one slot per node, robots side by side as in the values)."""
    return w * C.partial_stride + r


@ti.func
def set_input(A: ti.template(), C: ti.template(), me: i32, i: i32, reading: f32):
    """Write input ``i``'s reading into both of its slots, this step's and the other one: until
    the next sensor update every input holds its last reading (the original code's 5 Hz
    sensors), and the steps in between, whichever parity, find it in place."""
    set_value(A, me + 2 * i * C.lanes, reading)
    set_value(A, me + (2 * i + 1) * C.lanes, reading)


@ti.func
def link_sum(A: ti.template(), C: ti.template(), me: i32, cur: i32, start: f32, q0: i32, q1: i32):
    """``start`` plus links ``q0 .. q1 - 1`` of one robot (``me``), in order."""
    total = start
    for q in range(q0, q1):
        total = total + A.conn_weight[q] * value(A, me + (A.conn_code[q] ^ cur) * C.lanes)
    return total


@ti.func
def evaluate(A: ti.template(), C: ti.template(), g: i32, me: i32, mp: i32, cur: i32):
    """Step 2 on a sensor step, for one robot (``me``: :func:`robot_values`, ``mp``:
    :func:`robot_partials`): genome ``g``'s nodes in topological order, each
    ``act(k (b + sum w x))`` with its steepness k (docs/evolution.md), keeping the partial sum
    of a moving node's held links for the held steps."""
    for e in range(A.eval_start[g], A.eval_start[g + 1]):
        node = A.order[e]
        total = link_sum(A, C, me, cur, A.bias[e], A.conn_start[e], A.conn_split[e])
        if A.moving[e]:
            lane_set(A.partial, mp + node * C.lanes, total)
        total = link_sum(A, C, me, cur, total, A.conn_split[e], A.conn_start[e + 1])
        out = squash(A.activation[e], A.steepness[e] * total)
        set_value(A, me + (2 * node + cur) * C.lanes, out)


@ti.func
def evaluate_held(A: ti.template(), C: ti.template(), g: i32, me: i32, mp: i32, cur: i32):
    """Step 2 on a held step, for one robot: a node that does not move takes the value it had
    in the previous step; a moving one adds its changing links to its partial sum."""
    for e in range(A.eval_start[g], A.eval_start[g + 1]):
        node = A.order[e]
        slot = me + 2 * node * C.lanes
        if A.moving[e]:
            start = lane_get(A.partial, mp + node * C.lanes)
            total = link_sum(A, C, me, cur, start, A.conn_split[e], A.conn_start[e + 1])
            set_value(A, slot + cur * C.lanes, squash(A.activation[e], A.steepness[e] * total))
        else:
            set_value(A, slot + cur * C.lanes, value(A, slot + (1 - cur) * C.lanes))


@ti.func
def swarm_link_sum(A: ti.template(), base: i32, cur: i32, total: ti.template(), q0: i32, q1: i32):
    """Add links ``q0 .. q1 - 1`` to ``total``, a vector of the swarm's lanes (``base``: the
    world's first stored vector, whose slot ``k`` is vector ``base + k``): each link's weight
    scales its source slot's vector, one load, multiply and add for every robot at once."""
    for q in range(q0, q1):
        total += A.conn_weight[q] * A.values[base + (A.conn_code[q] ^ cur)]


@ti.func
def living_lanes(C: ti.template(), S: ti.template()):
    """Which lanes hold a living robot (1) this step: a dead robot's and the spare lanes (0)
    keep their values. Read from all LANES slots of the thread-local state (a spare slot's death
    is 0: never alive), not only the swarm's: with lanes known to be 0 at compile time the
    compiler drops them and finishes the odd lane in slow scalar code (docs/performance.md)."""
    ti.static_assert(LANES == LOCAL_ROBOTS)
    living = ti.Vector([0] * LANES, dt=i32)
    for r in ti.static(range(LANES)):
        living[r] = 1 if S.death[r] < 0 else 0
    return living


@ti.func
def store_living(A: ti.template(), at: i32, e: i32, total: ti.template(), living: ti.template()):
    """Node ``e``'s activation of ``total`` into stored vector ``at``, in the ``living`` lanes
    only: every lane is computed (one vector activation, no lane left to scalar code)."""
    A.values[at] = ti.select(living, squash(A.activation[e], A.steepness[e] * total), A.values[at])


@ti.func
def evaluate_swarm(A: ti.template(), C: ti.template(), S: ti.template(), g: i32, w: i32, cur: i32):
    """Step 2 on a sensor step for every living robot of world ``w`` at once (the WORLD layout,
    ``C.swarm <= LANES`` robots, so each slot is one stored vector): its robots share genome
    ``g``, so each link is applied to all lanes at once (:func:`swarm_link_sum`). Each lane adds
    its links in the order :func:`evaluate` does, so every robot gets the same floats."""
    base = world_vectors(C, w)
    pbase = robot_partials(C, w, 0) >> LANE_BITS
    living = living_lanes(C, S)
    for e in range(A.eval_start[g], A.eval_start[g + 1]):
        node = A.order[e]
        total = LaneVector([A.bias[e]] * LANES)
        swarm_link_sum(A, base, cur, total, A.conn_start[e], A.conn_split[e])
        if A.moving[e]:
            A.partial[pbase + node] = total
        swarm_link_sum(A, base, cur, total, A.conn_split[e], A.conn_start[e + 1])
        store_living(A, base + 2 * node + cur, e, total, living)


@ti.func
def evaluate_swarm_held(
    A: ti.template(), C: ti.template(), S: ti.template(), g: i32, w: i32, cur: i32
):
    """Step 2 on a held step for world ``w``'s swarm at once: :func:`evaluate_held` for all
    lanes at once (a node that does not move copies its whole vector)."""
    base = world_vectors(C, w)
    pbase = robot_partials(C, w, 0) >> LANE_BITS
    living = living_lanes(C, S)
    for e in range(A.eval_start[g], A.eval_start[g + 1]):
        node = A.order[e]
        slot = base + 2 * node
        if A.moving[e]:
            total = A.partial[pbase + node]
            swarm_link_sum(A, base, cur, total, A.conn_split[e], A.conn_start[e + 1])
            store_living(A, slot + cur, e, total, living)
        else:
            A.values[slot + cur] = A.values[slot + 1 - cur]


@ti.func
def freeze(A: ti.template(), C: ti.template(), w: i32, r: i32, t: i32):
    """Robot ``r`` of world ``w`` died in step ``t``: its node values of this step are copied
    into the other parity's slots, so that a revived robot resumes from the state it died with
    however its next step's parity, its recurrent links and the copies of a held step read it:
    the reference's one memory per robot. Its partial sums stay valid: a dead robot does not
    sense, so its inputs hold."""
    g = w // C.n_trials
    me = robot_values(C, w, r)
    cur = t % 2
    for e in range(A.eval_start[g], A.eval_start[g + 1]):
        node = me + 2 * A.order[e] * C.lanes
        set_value(A, node + (1 - cur) * C.lanes, value(A, node + cur * C.lanes))
