"""Step 2, network: each robot's neural controller, evaluated in topological order (paper
§2; docs/evolution.md: ``act(k (b + sum w x))`` with steepness k; recurrent links read the
previous step).

Node values are flat. Node ``i`` has two slots, ``k = 2 i + parity`` (parity = step % 2): this
step's and the previous step's. In each slot a world's robots lie side by side
(:func:`robot_values`), so one genome's network runs for a whole swarm at once
(:func:`evaluate_swarm`). A link's code ``2 src + recurrent`` selects its source's slot by
``code ^ parity``: this step's value for a forward link, the previous step's for a recurrent one
(one XOR instead of a branch per link; get it wrong and every agreement test with the reference
fails, tests/sim/test_agreement.py).

Sensor steps compute every node (:func:`evaluate`, :func:`evaluate_swarm`); the held steps in
between compute only the nodes that move and copy the others (:func:`evaluate_held`,
:func:`evaluate_swarm_held`), starting each moving node from the partial sum of its held links
kept at the sensor step (:mod:`swarmtai.sim.held`: which links and nodes those are, and why the
floats are the same; tests/sim/test_held.py).
"""

import taichi as ti

from swarmtai.kernels.activation import squash

f32, i32 = ti.f32, ti.i32


@ti.func
def robot_values(C: ti.template(), w: i32, r: i32) -> i32:
    """Where robot ``r`` of world ``w`` keeps its node values: slot ``k`` (node ``k // 2``, parity
    ``k % 2``) at ``robot_values + k * lanes``. A world's robots lie side by side in every
    slot (``lanes``: the swarm's size), so one genome's network can run for the whole swarm at
    once (:func:`evaluate_swarm`)."""
    return w * C.node_stride * C.lanes + r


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
    A.values[me + 2 * i * C.lanes] = reading
    A.values[me + (2 * i + 1) * C.lanes] = reading


@ti.func
def link_sum(A: ti.template(), C: ti.template(), me: i32, cur: i32, start: f32, q0: i32, q1: i32):
    """``start`` plus links ``q0 .. q1 - 1`` of one robot (``me``), in order."""
    total = start
    for q in range(q0, q1):
        total = total + A.conn_w[q] * A.values[me + (A.conn_code[q] ^ cur) * C.lanes]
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
            A.partial[mp + node * C.lanes] = total
        total = link_sum(A, C, me, cur, total, A.conn_split[e], A.conn_start[e + 1])
        A.values[me + (2 * node + cur) * C.lanes] = squash(A.act[e], A.steep[e] * total)


@ti.func
def evaluate_held(A: ti.template(), C: ti.template(), g: i32, me: i32, mp: i32, cur: i32):
    """Step 2 on a held step, for one robot: a node that does not move takes the value it had
    in the previous step; a moving one adds its changing links to its partial sum."""
    for e in range(A.eval_start[g], A.eval_start[g + 1]):
        node = A.order[e]
        slot = me + 2 * node * C.lanes
        if A.moving[e]:
            start = A.partial[mp + node * C.lanes]
            total = link_sum(A, C, me, cur, start, A.conn_split[e], A.conn_start[e + 1])
            A.values[slot + cur * C.lanes] = squash(A.act[e], A.steep[e] * total)
        else:
            A.values[slot + cur * C.lanes] = A.values[slot + (1 - cur) * C.lanes]


@ti.func
def swarm_link_sum(
    A: ti.template(), C: ti.template(), me: i32, cur: i32, total: ti.template(), q0: i32, q1: i32
):
    """Add links ``q0 .. q1 - 1`` to the ``C.swarm`` lanes of ``total`` (a local vector): each
    link's weight and source are read once and applied to the lanes side by side. ``C.swarm``,
    the swarm's size, is a compile-time constant: a lane per robot and no more (8 lanes for the
    sharing task's 5 robots ran at 0.87 of 5, docs/performance.md)."""
    lanes = ti.static(C.swarm)
    for q in range(q0, q1):
        weight = A.conn_w[q]
        source = me + (A.conn_code[q] ^ cur) * lanes
        for r in ti.static(range(lanes)):
            total[r] = total[r] + weight * A.values[source + r]


@ti.func
def store_living(
    A: ti.template(), C: ti.template(), S: ti.template(), at: i32, e: i32, total: ti.template()
):
    """Node ``e``'s activation of each living robot's lane of ``total`` into its slot ``at``."""
    act = A.act[e]
    steep = A.steep[e]
    for r in ti.static(range(C.swarm)):
        if r < C.n_robots and S.death[r] < 0:
            A.values[at + r] = squash(act, steep * total[r])


@ti.func
def evaluate_swarm(A: ti.template(), C: ti.template(), S: ti.template(), g: i32, w: i32, cur: i32):
    """Step 2 on a sensor step for every living robot of world ``w`` at once (the WORLD layout):
    its robots share genome ``g``, so each link is applied to the lanes side by side
    (:func:`swarm_link_sum`). Each lane adds its links in the order :func:`evaluate` does, so
    every robot gets the same floats."""
    lanes = ti.static(C.swarm)
    me = robot_values(C, w, 0)
    mp = robot_partials(C, w, 0)
    for e in range(A.eval_start[g], A.eval_start[g + 1]):
        node = A.order[e]
        total = ti.Vector([A.bias[e]] * lanes, dt=f32)
        swarm_link_sum(A, C, me, cur, total, A.conn_start[e], A.conn_split[e])
        if A.moving[e]:
            for r in ti.static(range(lanes)):
                A.partial[mp + node * lanes + r] = total[r]
        swarm_link_sum(A, C, me, cur, total, A.conn_split[e], A.conn_start[e + 1])
        store_living(A, C, S, me + (2 * node + cur) * lanes, e, total)


@ti.func
def evaluate_swarm_held(
    A: ti.template(), C: ti.template(), S: ti.template(), g: i32, w: i32, cur: i32
):
    """Step 2 on a held step for world ``w``'s swarm at once: :func:`evaluate_held` lane by
    lane."""
    lanes = ti.static(C.swarm)
    me = robot_values(C, w, 0)
    mp = robot_partials(C, w, 0)
    for e in range(A.eval_start[g], A.eval_start[g + 1]):
        node = A.order[e]
        slot = me + 2 * node * lanes
        if A.moving[e]:
            total = ti.Vector([0.0] * lanes, dt=f32)
            for r in ti.static(range(lanes)):
                total[r] = A.partial[mp + node * lanes + r]
            swarm_link_sum(A, C, me, cur, total, A.conn_split[e], A.conn_start[e + 1])
            store_living(A, C, S, slot + cur * lanes, e, total)
        else:
            for r in ti.static(range(lanes)):
                A.values[slot + cur * lanes + r] = A.values[slot + (1 - cur) * lanes + r]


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
        A.values[node + (1 - cur) * C.lanes] = A.values[node + cur * C.lanes]
