"""Small wording helpers shared by the CLI, the sweep and the report."""

from __future__ import annotations


def plural(n: int, word: str) -> str:
    """``1 run``, ``2 runs``, ``0 trials``."""
    return f"{n} {word}" + ("" if n == 1 else "s")
