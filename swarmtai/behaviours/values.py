"""The two forms a behaviour takes: a dense (G, D) array, one vector per genome, or
:class:`SparseCounts`, one variable-length map of state -> count per genome (the combined state
count). Both are stored in a run's population and archive files by :func:`to_arrays`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TypeAlias

import numpy as np
import numpy.typing as npt


@dataclass(frozen=True)
class SparseCounts:
    """Per row (genome), the states it visited and their counts, in CSR form: row ``i`` holds
    ``keys[indptr[i]:indptr[i + 1]]`` (sorted) with ``counts[...]``."""

    indptr: npt.NDArray[np.int64]
    keys: npt.NDArray[np.int64]
    counts: npt.NDArray[np.float64]

    def __len__(self) -> int:
        return int(self.indptr.shape[0] - 1)

    @classmethod
    def empty(cls) -> SparseCounts:
        return cls(np.zeros(1, np.int64), np.zeros(0, np.int64), np.zeros(0))

    @classmethod
    def from_rows(cls, rows: Sequence[Mapping[int, float]]) -> SparseCounts:
        """From one ``{key: count}`` per row (tests, hand-made counts)."""
        keys = [np.array(sorted(r), np.int64) for r in rows]
        counts = [np.array([r[k] for k in sorted(r)], np.float64) for r in rows]
        indptr = np.concatenate([[0], np.cumsum([k.size for k in keys])]).astype(np.int64)
        flat_keys = np.concatenate(keys) if keys else np.zeros(0, np.int64)
        flat_counts = np.concatenate(counts) if counts else np.zeros(0)
        return cls(indptr, flat_keys.astype(np.int64), flat_counts.astype(np.float64))

    def row(self, i: int) -> dict[int, float]:
        """Row ``i`` as ``{key: count}``."""
        a, b = self.indptr[i], self.indptr[i + 1]
        return {int(k): float(c) for k, c in zip(self.keys[a:b], self.counts[a:b], strict=True)}

    def totals(self) -> npt.NDArray[np.float64]:
        """(rows,) the sum of each row's counts."""
        return np.bincount(self.row_of_entries(), self.counts, minlength=len(self)).astype(float)

    def row_of_entries(self) -> npt.NDArray[np.int64]:
        """(entries,) the row each stored entry belongs to."""
        return np.repeat(np.arange(len(self)), np.diff(self.indptr))

    def take(self, mask: npt.NDArray[np.bool_]) -> SparseCounts:
        """The rows where ``mask`` is True, in order."""
        rows = np.flatnonzero(mask)
        lengths = np.diff(self.indptr)[rows]
        pieces = [np.arange(self.indptr[i], self.indptr[i + 1]) for i in rows]
        at = np.concatenate(pieces) if pieces else np.zeros(0, np.int64)
        indptr = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64)
        return SparseCounts(indptr, self.keys[at], self.counts[at])

    def concat(self, other: SparseCounts) -> SparseCounts:
        """These rows, then ``other``'s."""
        indptr = np.concatenate([self.indptr, other.indptr[1:] + self.indptr[-1]])
        return SparseCounts(
            indptr.astype(np.int64),
            np.concatenate([self.keys, other.keys]),
            np.concatenate([self.counts, other.counts]),
        )


Values: TypeAlias = "npt.NDArray[np.float64] | SparseCounts"
"""A behaviour of G genomes: (G, D) vectors or G sparse counts."""

SPARSE_FIELDS = ("indptr", "keys", "counts")


def n_rows(values: Values) -> int:
    return len(values) if isinstance(values, SparseCounts) else int(values.shape[0])


def take(values: Values, mask: npt.NDArray[np.bool_]) -> Values:
    return values.take(mask) if isinstance(values, SparseCounts) else values[mask]


def concat(first: Values, second: Values) -> Values:
    if isinstance(first, SparseCounts) and isinstance(second, SparseCounts):
        return first.concat(second)
    return np.concatenate([np.asarray(first), np.asarray(second)])


def to_arrays(values: Values, prefix: str) -> dict[str, npt.NDArray[np.generic]]:
    """The arrays a file stores ``values`` as: ``prefix`` itself for vectors,
    ``prefix__indptr``, ``prefix__keys`` and ``prefix__counts`` for sparse counts."""
    if isinstance(values, SparseCounts):
        return {f"{prefix}__{name}": getattr(values, name) for name in SPARSE_FIELDS}
    return {prefix: np.asarray(values, np.float64)}


def from_arrays(arrays: Mapping[str, npt.NDArray[np.generic]], prefix: str) -> Values | None:
    """The inverse of :func:`to_arrays`; None if ``arrays`` holds neither form."""
    if prefix in arrays:
        return np.asarray(arrays[prefix], np.float64)
    names = [f"{prefix}__{name}" for name in SPARSE_FIELDS]
    if all(n in arrays for n in names):
        indptr, keys, counts = (np.asarray(arrays[n]) for n in names)
        if indptr.ndim != 1 or indptr.size < 1 or keys.shape != counts.shape:
            return None
        if indptr[0] != 0 or np.any(np.diff(indptr) < 0) or indptr[-1] != keys.size:
            return None
        return SparseCounts(indptr.astype(np.int64), keys.astype(np.int64), counts.astype(float))
    return None
