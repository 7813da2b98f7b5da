"""Compile genomes into phenotypes: flat arrays a kernel (or NumPy) evaluates every step.

Recurrent semantics (docs/evolution.md): a depth-first search over the enabled links, started
from the inputs in id order and then from any unvisited node in id order, children in ascending
id order, marks as *recurrent* every link that closes a cycle (a back edge, self-loops
included). Nodes are evaluated in the reverse post-order of that search, a topological order of
the network without its recurrent links. A recurrent link reads its source's value from the
previous step (0 at the start); every other link reads the value computed in this step.

Local node indices: inputs ``0..n-1``, outputs ``n..n+k-1``, hidden nodes after them in id order.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from swarmtai.neat.genome import ACTIVATIONS, Genome

TANH = ACTIVATIONS.index("tanh")


@dataclass(frozen=True)
class Phenotype:
    """One network as arrays; ``conn_start`` is CSR over the evaluation order."""

    n_inputs: int
    n_outputs: int
    n_nodes: int
    order: npt.NDArray[np.int32]
    """(E,) local index of each evaluated (non-input) node, in evaluation order."""
    bias: npt.NDArray[np.float64]
    """(E,) bias of each evaluated node."""
    steepness: npt.NDArray[np.float64]
    """(E,) steepness k of each evaluated node: it outputs act(k * (bias + sum w x))."""
    activation: npt.NDArray[np.int32]
    """(E,) activation code of each evaluated node (0 sigmoid, 1 tanh)."""
    conn_start: npt.NDArray[np.int32]
    """(E+1,) incoming links of evaluated node e are ``conn_start[e]:conn_start[e+1]``."""
    conn_src: npt.NDArray[np.int32]
    """(C,) local index of each link's source."""
    conn_weight: npt.NDArray[np.float64]
    conn_recurrent: npt.NDArray[np.int32]
    """(C,) 1 where the link reads its source's previous-step value."""


def recurrent_links(genome: Genome) -> tuple[list[int], set[tuple[int, int]]]:
    """Reverse post-order of node ids and the set of recurrent (back-edge) links ``(src, dst)``."""
    children: dict[int, list[int]] = {n.id: [] for n in genome.nodes}
    for c in genome.connections:
        if c.enabled:
            children[c.src].append(c.dst)
    for kids in children.values():
        kids.sort()
    state = dict.fromkeys(children, 0)  # 0 unvisited, 1 on the stack, 2 finished
    postorder: list[int] = []
    back: set[tuple[int, int]] = set()
    inputs = [n.id for n in genome.nodes if n.kind == "input"]
    others = sorted(n.id for n in genome.nodes if n.kind != "input")
    for root in inputs + others:
        if state[root]:
            continue
        state[root] = 1
        stack: list[tuple[int, int]] = [(root, 0)]
        while stack:
            node, i = stack[-1]
            if i < len(children[node]):
                stack[-1] = (node, i + 1)
                child = children[node][i]
                if state[child] == 1:
                    back.add((node, child))
                elif state[child] == 0:
                    state[child] = 1
                    stack.append((child, 0))
            else:
                stack.pop()
                state[node] = 2
                postorder.append(node)
    return postorder[::-1], back


def compile_genome(genome: Genome) -> Phenotype:
    """Compile one genome (docs/evolution.md semantics; see the module docstring)."""
    n_in, n_out = genome.n_inputs, genome.n_outputs
    hidden = sorted(n.id for n in genome.nodes if n.kind == "hidden")
    local = {i: i for i in range(n_in + n_out)}
    local.update({h: n_in + n_out + k for k, h in enumerate(hidden)})
    order, back = recurrent_links(genome)
    incoming: dict[int, list[tuple[int, float, int]]] = {n.id: [] for n in genome.nodes}
    for c in genome.connections:
        if c.enabled:
            incoming[c.dst].append((local[c.src], c.weight, int((c.src, c.dst) in back)))
    evaluated = [nid for nid in order if genome.node(nid).kind != "input"]
    conn_start = [0]
    src: list[int] = []
    weight: list[float] = []
    rec: list[int] = []
    for nid in evaluated:
        for s, w, r in incoming[nid]:
            src.append(s)
            weight.append(w)
            rec.append(r)
        conn_start.append(len(src))
    return Phenotype(
        n_inputs=n_in,
        n_outputs=n_out,
        n_nodes=len(genome.nodes),
        order=np.array([local[n] for n in evaluated], np.int32),
        bias=np.array([genome.node(n).bias for n in evaluated], np.float64),
        steepness=np.array([genome.node(n).steepness for n in evaluated], np.float64),
        activation=np.array(
            [ACTIVATIONS.index(genome.node(n).activation) for n in evaluated], np.int32
        ),
        conn_start=np.array(conn_start, np.int32),
        conn_src=np.array(src, np.int32),
        conn_weight=np.array(weight, np.float64),
        conn_recurrent=np.array(rec, np.int32),
    )


def activate(
    phenotype: Phenotype,
    inputs: npt.ArrayLike,
    previous: npt.NDArray[np.float64] | None = None,
) -> npt.NDArray[np.float64]:
    """One network step in NumPy (float64): the node values after feeding ``inputs``.

    ``inputs`` is (..., n_inputs): leading dimensions are independent networks of the same
    phenotype (e.g. the four XOR cases). ``previous`` holds the node values of the previous step
    (zeros at the start); the returned (..., n_nodes) array is the ``previous`` of the next
    step. Outputs are ``values[..., n_inputs:n_inputs + n_outputs]``.
    """
    x = np.asarray(inputs, np.float64)
    shape = (*x.shape[:-1], phenotype.n_nodes)
    prev = np.zeros(shape) if previous is None else previous
    values = np.zeros(shape)
    values[..., : phenotype.n_inputs] = x
    for e, node in enumerate(phenotype.order):
        total = np.full(shape[:-1], phenotype.bias[e])
        for c in range(phenotype.conn_start[e], phenotype.conn_start[e + 1]):
            source = prev if phenotype.conn_recurrent[c] else values
            total = total + phenotype.conn_weight[c] * source[..., phenotype.conn_src[c]]
        values[..., node] = _squash(phenotype.activation[e], phenotype.steepness[e] * total)
    return values


def _squash(code: int, x: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Logistic sigmoid for outputs, tanh for hidden nodes (NEAT4J ``NEATNeuron``; the
    steepness has already multiplied ``x``)."""
    if code == TANH:
        return np.tanh(x)
    with np.errstate(over="ignore"):
        return 1.0 / (1.0 + np.exp(-x))


@dataclass(frozen=True)
class PhenotypeBatch:
    """Many phenotypes concatenated: genome ``g`` owns evaluated nodes
    ``eval_start[g]:eval_start[g+1]``; ``conn_start`` indexes the shared link arrays."""

    n_genomes: int
    n_inputs: int
    n_outputs: int
    max_nodes: int
    eval_start: npt.NDArray[np.int32]
    order: npt.NDArray[np.int32]
    bias: npt.NDArray[np.float32]
    steepness: npt.NDArray[np.float32]
    activation: npt.NDArray[np.int32]
    conn_start: npt.NDArray[np.int32]
    conn_src: npt.NDArray[np.int32]
    conn_weight: npt.NDArray[np.float32]
    conn_recurrent: npt.NDArray[np.int32]


def flatten(phenotypes: Sequence[Phenotype]) -> PhenotypeBatch:
    """Concatenate phenotypes with the same input and output counts into one batch."""
    if not phenotypes:
        raise ValueError("cannot flatten an empty batch of phenotypes")
    n_in, n_out = phenotypes[0].n_inputs, phenotypes[0].n_outputs
    if any(p.n_inputs != n_in or p.n_outputs != n_out for p in phenotypes):
        raise ValueError("all phenotypes of a batch need the same numbers of inputs and outputs")
    eval_sizes = np.array([len(p.order) for p in phenotypes])
    conn_sizes = np.array([len(p.conn_src) for p in phenotypes])
    eval_start = np.concatenate([[0], np.cumsum(eval_sizes)]).astype(np.int32)
    conn_offset = np.concatenate([[0], np.cumsum(conn_sizes)])
    conn_start = np.concatenate(
        [p.conn_start[:-1] + off for p, off in zip(phenotypes, conn_offset[:-1], strict=True)]
        + [[conn_offset[-1]]]
    ).astype(np.int32)
    return PhenotypeBatch(
        n_genomes=len(phenotypes),
        n_inputs=n_in,
        n_outputs=n_out,
        max_nodes=max(p.n_nodes for p in phenotypes),
        eval_start=eval_start,
        order=np.concatenate([p.order for p in phenotypes]).astype(np.int32),
        bias=np.concatenate([p.bias for p in phenotypes]).astype(np.float32),
        steepness=np.concatenate([p.steepness for p in phenotypes]).astype(np.float32),
        activation=np.concatenate([p.activation for p in phenotypes]).astype(np.int32),
        conn_start=conn_start,
        conn_src=_concat([p.conn_src for p in phenotypes], np.int32),
        conn_weight=_concat([p.conn_weight for p in phenotypes], np.float32),
        conn_recurrent=_concat([p.conn_recurrent for p in phenotypes], np.int32),
    )


def _concat(parts: list[npt.NDArray], dtype: type) -> npt.NDArray:
    """Concatenate, keeping at least one element so kernels never receive empty arrays."""
    joined: npt.NDArray[Any] = np.concatenate(parts).astype(dtype)
    return joined if joined.size else np.zeros(1, dtype)
