"""Step 2, network: each robot's neural controller, evaluated in topological order (paper
§2; docs/evolution.md: ``act(k (b + sum w x))`` with steepness k; recurrent links read the
previous step).

Node values are flat. Node ``i`` has two slots, ``k = 2 i + parity`` (parity = step % 2): this
step's and the previous step's. In each slot a world's robots lie side by side
(:func:`robot_values`), so one genome's network runs for a whole swarm at once
(:func:`evaluate_swarm`). A link's code ``2 src + recurrent`` selects its source's slot by
``code ^ parity``: this step's value for a forward link, the previous step's for a recurrent one.
Without that XOR the kernel would need a branch per link (what breaks if it is changed: every
agreement test with the reference, tests/sim/test_agreement.py).
"""

import taichi as ti

from swarmtai.kernels.activation import squash
from swarmtai.kernels.state import LOCAL_ROBOTS

f32, i32 = ti.f32, ti.i32

SWARM_LANES = LOCAL_ROBOTS
"""Robots side by side in the node values of a swarm that fits a thread-local state (and the
lanes :func:`evaluate_swarm` computes at once); larger swarms use as many as they have."""


@ti.func
def robot_values(C: ti.template(), w: i32, r: i32) -> i32:
    """Where robot ``r`` of world ``w`` keeps its node values: slot ``k`` (node ``k // 2``, parity
    ``k % 2``) at ``robot_values + k * lanes``. A world's robots lie side by side in every
    slot (``lanes`` = LOCAL_ROBOTS, or the swarm size beyond it), so one genome's network can run
    for the whole swarm at once (:func:`evaluate_swarm`)."""
    return w * C.node_stride * C.lanes + r


@ti.func
def set_input(A: ti.template(), C: ti.template(), me: i32, i: i32, reading: f32):
    """Write input ``i``'s reading into both of its slots, this step's and the other one: until
    the next sensor update every input holds its last reading (the original code's 5 Hz
    sensors), and the steps in between, whichever parity, find it in place."""
    A.values[me + 2 * i * C.lanes] = reading
    A.values[me + (2 * i + 1) * C.lanes] = reading


@ti.func
def evaluate(A: ti.template(), C: ti.template(), g: i32, me: i32, cur: i32):
    """Step 2, network, for one robot (``me``: :func:`robot_values`): genome ``g``'s nodes in
    topological order, each ``act(k (b + sum w x))`` with its steepness k (docs/evolution.md).
    A link's code is ``2 src + recurrent``, so slot ``code ^ cur`` holds this step's value of
    its source, or (recurrent) the previous step's."""
    for e in range(A.eval_start[g], A.eval_start[g + 1]):
        total = A.bias[e]
        for q in range(A.conn_start[e], A.conn_start[e + 1]):
            total = total + A.conn_w[q] * A.values[me + (A.conn_code[q] ^ cur) * C.lanes]
        A.values[me + (2 * A.order[e] + cur) * C.lanes] = squash(A.act[e], A.steep[e] * total)


@ti.func
def evaluate_swarm(A: ti.template(), C: ti.template(), S: ti.template(), g: i32, w: i32, cur: i32):
    """Step 2 for every living robot of world ``w`` at once (the WORLD layout): its robots share
    genome ``g``, so each link's weight and source are read once and applied to the LOCAL_ROBOTS
    lanes of values side by side, which the compiler turns into vector operations. Each lane
    adds its links in the order :func:`evaluate` does, so every robot gets the same floats."""
    lanes = ti.static(SWARM_LANES)
    me = robot_values(C, w, 0)
    for e in range(A.eval_start[g], A.eval_start[g + 1]):
        total = ti.Vector([A.bias[e]] * lanes, dt=f32)
        for q in range(A.conn_start[e], A.conn_start[e + 1]):
            weight = A.conn_w[q]
            source = me + (A.conn_code[q] ^ cur) * lanes
            for r in ti.static(range(lanes)):
                total[r] = total[r] + weight * A.values[source + r]
        node = me + (2 * A.order[e] + cur) * lanes
        act = A.act[e]
        steep = A.steep[e]
        for r in ti.static(range(lanes)):
            if r < C.n_robots and S.death[r] < 0:
                A.values[node + r] = squash(act, steep * total[r])


@ti.func
def repeat(A: ti.template(), C: ti.template(), g: i32, me: i32, cur: i32, n: i32):
    """Step 2 between two sensor updates for a network without recurrent links: its inputs are
    held, so every node takes exactly the value it had in the previous step; it is copied
    instead of computed again (the same floats, at a fraction of the cost), for the ``n``
    lanes from ``me`` (one robot, or a whole swarm)."""
    for e in range(A.eval_start[g], A.eval_start[g + 1]):
        node = me + 2 * A.order[e] * C.lanes
        for r in range(n):
            A.values[node + cur * C.lanes + r] = A.values[node + (1 - cur) * C.lanes + r]


@ti.func
def freeze(A: ti.template(), C: ti.template(), w: i32, r: i32, t: i32):
    """Robot ``r`` of world ``w`` died in step ``t``: its node values of this step are copied
    into the other parity's slots, so that a revived robot resumes from the state it died with
    however its next step's parity, its recurrent links and the copy of a feedforward network
    (:func:`repeat`) read it: the reference's one memory per robot."""
    g = w // C.n_trials
    me = robot_values(C, w, r)
    cur = t % 2
    for e in range(A.eval_start[g], A.eval_start[g + 1]):
        node = me + 2 * A.order[e] * C.lanes
        A.values[node + (1 - cur) * C.lanes] = A.values[node + cur * C.lanes]


@ti.func
def thinks(A: ti.template(), g: i32, sensing: i32) -> i32:
    """Whether genome ``g``'s network is computed this step (1), or copied (0: a network
    without recurrent links between two sensor updates, :func:`repeat`)."""
    return 1 if sensing or A.feedforward[g] == 0 else 0
