"""Shared fixtures: one Taichi session (ti.init once) and one simulator per task."""

from __future__ import annotations

import pytest

from swarmtai.sim import backend
from swarmtai.sim.reference import ReferenceSimulator
from swarmtai.tasks import get_task
from swarmtai.world.params import SimParams


@pytest.fixture(scope="session")
def taichi_cpu() -> str:
    backend.init("cpu")
    return "cpu"


@pytest.fixture(scope="session")
def taichi_sims(taichi_cpu: str) -> dict:
    """One Taichi simulator per task, reused by every test (kernels compile once)."""
    from swarmtai.sim.taichi_sim import TaichiSimulator

    return {
        name: TaichiSimulator(get_task(name), SimParams()) for name in ("aggregation", "sharing")
    }


@pytest.fixture(params=["taichi", "reference"])
def make_sim(request: pytest.FixtureRequest, taichi_sims: dict):
    """A factory ``make_sim(task_name, params=None)`` for both simulators.

    The Taichi simulator for non-default parameters is built fresh (parameters are run-time
    arguments of the kernel, so this does not recompile).
    """
    from swarmtai.sim.taichi_sim import TaichiSimulator

    def factory(name: str, params: SimParams | None = None):
        if request.param == "reference":
            return ReferenceSimulator(get_task(name), params or SimParams())
        if params is None:
            return taichi_sims[name]
        return TaichiSimulator(get_task(name), params)

    factory.kind = request.param  # type: ignore[attr-defined]
    return factory
