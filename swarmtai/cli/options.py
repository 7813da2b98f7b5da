"""Options several commands share: the Taichi backend, the tasks a benchmark measures, the
seed of the placements, and the path type of every path argument."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from swarmtai.sim.backend import ARCHS
from swarmtai.tasks import TASKS

ARCH = click.option(
    "--arch",
    type=click.Choice(ARCHS),
    default="cpu",
    show_default=True,
    help="Taichi backend.",
)

ONLY_TASKS = click.option(
    "--task",
    "tasks",
    multiple=True,
    type=click.Choice(list(TASKS)),
    help="Only these tasks (default both).",
)
"""A benchmark's choice of the registered tasks it measures."""


PLACEMENT_SEED = click.option(
    "--seed",
    type=click.IntRange(min=0),
    default=0,
    show_default=True,
    help="Seed of the placements.",
)


class GivenPath(click.Path):
    """A path argument, as a :class:`pathlib.Path`, that must not be empty.

    Click reads ``""`` as ``Path("")``, which is the current folder: ``swarmtai report "$RUNS"
    --out "$OUT"`` with a variable unset would report on every run below wherever the shell
    stands (a whole checkout, committed studies included) or write there. An empty path is
    refused with one line; the current folder is spelled ``.``."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(path_type=Path, **kwargs)

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        if isinstance(value, str) and not value:
            self.fail("an empty path (the current folder is written '.')", param, ctx)
        return super().convert(value, param, ctx)
