"""The checkpoint (``checkpoint.json``): what a run needs to go on after a generation, in
its two formats (``swarmtai-checkpoint/2``, and the first, read for runs made before the
search-strategy registry)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from swarmtai.errors import SwarmtaiError
from swarmtai.runs.layout import (
    CHECKPOINT,
    CHECKPOINT_FORMAT,
    CHECKPOINT_FORMAT_1,
)
from swarmtai.runs.packed import is_packed, read_packed_checkpoint_text


@dataclass(frozen=True)
class Checkpoint:
    """What a run needs to go on after ``generation`` (``checkpoint.json``,
    ``swarmtai-checkpoint/2``): the NEAT population (its ``to_dict``), the scoring generator's
    state, how many rows of ``archive.npz`` count, the best post-evaluated fitness so far, the
    evaluations made, and the search strategy's state as one entry (its ``state()``:
    :mod:`swarmtai.search.strategies`). Read with :func:`read_checkpoint`, which also reads the
    first format (``/1``, whose strategy fields were ``mc`` and ``schedule``);
    :func:`validate_resume` checks every field."""

    generation: int
    population: dict[str, Any]
    scoring_rng: dict[str, Any]
    archive_size: int
    best_so_far: float | None
    evaluations: int
    strategy: dict[str, Any] = field(default_factory=dict)
    """The strategy's state; in a first-format checkpoint, its strategy fields as stored."""
    format_1: bool = False
    """True when read from a first-format file."""

    @property
    def next_generation(self) -> int:
        """The first generation a resume computes."""
        return self.generation + 1

    def strategy_state(self, strategy: Any) -> dict[str, Any]:
        """The state of the run's ``strategy`` (a :class:`~swarmtai.search.strategies.Strategy`
        class), converted from a first-format checkpoint's fields where need be."""
        if self.format_1:
            return dict(strategy.state_from_format_1(self.strategy))
        return dict(self.strategy)

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``checkpoint.json`` (keys in the file's order; always the
        present format)."""
        return {
            "format": CHECKPOINT_FORMAT,
            "generation": self.generation,
            "population": self.population,
            "scoring_rng": self.scoring_rng,
            "archive_size": self.archive_size,
            "best_so_far": self.best_so_far,
            "evaluations": self.evaluations,
            "strategy": self.strategy,
        }


CHECKPOINT_FIELDS: tuple[str, ...] = ("generation", "population", "scoring_rng", "archive_size")
CHECKPOINT_FIELDS += ("best_so_far", "evaluations")
"""The keys every checkpoint holds besides its format and strategy state."""


def read_checkpoint(run_dir: Path) -> Checkpoint | None:
    """The checkpoint, None if the run never finished a generation; corrupt -> SwarmtaiError.
    Its fields are as stored (JSON types); :func:`validate_resume` checks them. A packed run's
    is read from its packed copy (:mod:`swarmtai.runs.packed`)."""
    path = run_dir / CHECKPOINT
    try:
        if is_packed(run_dir):
            text = read_packed_checkpoint_text(run_dir)
            if text is None:
                return None
        elif not path.exists():
            return None
        else:
            text = path.read_text(encoding="utf-8")
        obj = json.loads(text)
    except (OSError, ValueError, RecursionError) as exc:
        raise SwarmtaiError(f"corrupt checkpoint {path}: {type(exc).__name__}") from exc
    formats = (CHECKPOINT_FORMAT, CHECKPOINT_FORMAT_1)
    if not isinstance(obj, dict) or obj.get("format") not in formats:
        raise SwarmtaiError(f"corrupt checkpoint {path}: not a {CHECKPOINT_FORMAT} file")
    first = obj["format"] == CHECKPOINT_FORMAT_1
    for key in (*CHECKPOINT_FIELDS, "mc" if first else "strategy"):
        if key not in obj:
            raise SwarmtaiError(f"corrupt checkpoint {path}: missing '{key}'")
    if first:
        strategy = {key: obj[key] for key in ("mc", "schedule") if key in obj}
    else:
        strategy = obj["strategy"]
    if not isinstance(strategy, dict):
        raise SwarmtaiError(f"corrupt checkpoint {path}: its strategy state is not an object")
    return Checkpoint(
        **{key: obj[key] for key in CHECKPOINT_FIELDS}, strategy=strategy, format_1=first
    )
