"""Strategies built as a run builds them, from ``[search]`` keys."""

from __future__ import annotations

from typing import Any

import numpy as np

from swarmtai.config import SearchSection
from swarmtai.search.strategies import Generation, Strategy


def make(mode: str, generations: int = 1, **keys: Any) -> Strategy:
    """The strategy of a ``[search]`` table with ``mode`` and ``keys``."""
    return SearchSection.from_dict({"mode": mode, **keys}).strategy(generations)


def score(
    strategy: Strategy, fitness: Any, behaviours: Any, number: int, rng: np.random.Generator
) -> np.ndarray:
    """``strategy``'s scores of one generation."""
    return strategy.score(
        Generation(number, np.asarray(fitness, np.float64), np.asarray(behaviours)), rng
    )
