"""Options several commands share: the Taichi backend, the tasks a benchmark measures, the
seed of the placements."""

from __future__ import annotations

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
