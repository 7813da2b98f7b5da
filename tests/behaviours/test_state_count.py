"""The combined state count (swarmtai.behaviours.state_count) by hand, and its sparse novelty
against a brute-force reference."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

from swarmtai.behaviours import BEHAVIOURS
from swarmtai.behaviours.state_count import bray_curtis, count_states, euclidean
from swarmtai.behaviours.values import SparseCounts, concat, from_arrays, take, to_arrays
from swarmtai.search.novelty import measure_novelty
from swarmtai.world.layout import AGGREGATION
from swarmtai.world.states import StateSampling, from_trace

STILL = 2 * sum(3**j for j in range(8)) + 3**9 + 3**10
"""Nothing seen (8 x level 2), count -1 (0), wheels 0 (1, 1), not stopped (0)."""
STOPPED = STILL + 2 * 3**11
"""The same, stopped (stop level 2)."""


def constructed_trace():
    """Aggregation, 2 robots, 3 steps sampled every step: robot 0 drives nowhere for all three,
    robot 1 is stopped at step 0 and dead from step 1 on (energies after steps 0, 1, 2 at index
    1, 2, 3)."""
    inputs = np.ones((1, 1, 3, 2, AGGREGATION.n_inputs), np.float32)
    inputs[..., 16] = -1.0  # count sensor: nobody near
    outputs = np.zeros((1, 1, 3, 2, 3), np.float32)
    outputs[..., 0, :] = [0.5, 0.5, 0.2]  # wheels 2 o - 1 = 0, not stopped
    outputs[..., 1, :] = [0.9, 0.1, 0.9]  # stopped
    energy = np.full((1, 1, 4, 2), 500.0)
    energy[..., 2:, 1] = 0.0  # after steps 1 and 2 robot 1 has no energy: dead
    return inputs, outputs, energy


def test_state_count_of_a_two_robot_three_sample_trace() -> None:
    inputs, outputs, energy = constructed_trace()
    keys, _ = from_trace(AGGREGATION, inputs, outputs, energy, StateSampling(every=1, bins=3))
    assert keys is not None
    assert keys[0, 0].tolist() == [[STILL, STOPPED], [STILL, -1], [STILL, -1]]
    counts = count_states(keys, cutoff=0.0)
    # each robot and sample counts 1/N = 1/2; the counts sum to the 3 samples
    assert counts.row(0) == {-1: 1.0, STILL: 1.5, STOPPED: 0.5}


def test_the_cutoff_drops_states_below_its_share_of_the_total() -> None:
    inputs, outputs, energy = constructed_trace()
    keys, _ = from_trace(AGGREGATION, inputs, outputs, energy, StateSampling(every=1, bins=3))
    assert keys is not None
    # total 3: a cutoff of 0.2 keeps counts >= 0.6, so 0.5 goes and nothing is renormalised
    assert count_states(keys, cutoff=0.2).row(0) == {-1: 1.0, STILL: 1.5}
    # exactly at the cutoff is kept (the original drops only counts strictly below it)
    assert count_states(keys, cutoff=1.0 / 3.0).row(0) == {-1: 1.0, STILL: 1.5}
    assert count_states(keys, cutoff=0.5).row(0) == {STILL: 1.5}


def test_trials_merge_by_the_mean_count() -> None:
    keys = np.array([[[[5, 5], [7, -1]], [[7, 7], [7, 7]]]], np.int64)  # 1 genome, 2 trials
    # trial 1: 5 -> 1.0, 7 -> 0.5, -1 -> 0.5; trial 2: 7 -> 2.0; mean of the two
    assert count_states(keys, cutoff=0.0).row(0) == {-1: 0.25, 5: 0.5, 7: 1.25}


def test_bray_curtis_and_euclidean_between_constructed_counts() -> None:
    a = SparseCounts.from_rows([{1: 2.0, 2: 1.0}, {}])
    b = SparseCounts.from_rows([{2: 3.0, 3: 1.0}, {}])
    # sum |a - b| = 2 + 2 + 1 = 5 over 3 + 4: 5/7; an empty count against B: 1; two empty: 0
    np.testing.assert_allclose(bray_curtis(a, b), [[5 / 7, 1.0], [1.0, 0.0]])
    np.testing.assert_allclose(euclidean(a, b), [[3.0, np.sqrt(5.0)], [np.sqrt(10.0), 0.0]])


def test_sparse_counts_survive_the_files_and_the_archive_operations() -> None:
    a = SparseCounts.from_rows([{1: 2.0}, {}, {4: 1.0, 9: 0.5}])
    back = from_arrays(to_arrays(a, "behaviours"), "behaviours")
    assert isinstance(back, SparseCounts)
    assert [back.row(i) for i in range(3)] == [a.row(i) for i in range(3)]
    kept = take(a, np.array([True, False, True]))
    assert [kept.row(i) for i in range(2)] == [{1: 2.0}, {4: 1.0, 9: 0.5}]
    both = concat(kept, a)
    assert len(both) == 5
    assert both.row(4) == {4: 1.0, 9: 0.5}
    assert a.totals().tolist() == [2.0, 0.0, 1.5]
    assert from_arrays({"behaviours__indptr": np.array([0, 5])}, "behaviours") is None


def brute_force_novelty(rows: list[dict[int, float]], archive: list[dict[int, float]], k: int):
    """Novelty by the definition, one pair at a time, in plain Python."""

    def bc(a: dict[int, float], b: dict[int, float]) -> float:
        total = sum(a.values()) + sum(b.values())
        diff = sum(abs(a.get(s, 0.0) - b.get(s, 0.0)) for s in set(a) | set(b))
        return diff / total if total > 0 else 0.0

    out = []
    for i, a in enumerate(rows):
        d = [bc(a, b) for j, b in enumerate(rows) if j != i] + [bc(a, b) for b in archive]
        d.sort()
        out.append(float(np.mean(d[:k])) if d else 0.0)
    return out


count_maps = hs.lists(
    hs.dictionaries(hs.integers(-1, 30), hs.floats(0.01, 5.0), max_size=6), min_size=1, max_size=8
)


@settings(max_examples=60, deadline=None)
@given(
    rows=count_maps,
    archive=hs.lists(
        hs.dictionaries(hs.integers(-1, 30), hs.floats(0.01, 5.0), max_size=6), max_size=5
    ),
    k=hs.integers(1, 6),
)
def test_novelty_over_state_counts_equals_a_brute_force_reference(rows, archive, k) -> None:
    measure = BEHAVIOURS["state-count"]
    options = measure.options({})
    got = measure_novelty(
        measure,
        options,
        SparseCounts.from_rows(rows),
        SparseCounts.from_rows(archive),
        k,
    )
    np.testing.assert_allclose(got, brute_force_novelty(rows, archive, k), atol=1e-12)


def test_state_count_options_are_checked() -> None:
    from swarmtai.errors import SwarmtaiError

    measure = BEHAVIOURS["state-count"]
    assert measure.options({}).bins == 3
    for bad in ({"bins": 1}, {"cutoff": 1.0}, {"distance": "cosine"}, {"every": 0}, {"x": 1}):
        with pytest.raises(SwarmtaiError, match="behaviour_options"):
            measure.options(bad)
