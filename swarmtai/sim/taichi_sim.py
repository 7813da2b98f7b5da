"""The Taichi simulator: builds a batch's arrays, launches the step kernel, returns records.

Buffers are allocated once at capacity and grown geometrically when a larger batch arrives, so a
new generation of the same world reuses them; the kernel takes arrays as ndarrays and so is never
recompiled for a new batch or network size (docs/performance.md).

Two layouts (:mod:`swarmtai.kernels.launch`): on the CPU one launch runs all steps, parallel
over worlds, on NumPy arrays the kernel reads in place; on a GPU the robot-parallel layout runs
three launches per step on Taichi ndarrays that stay on the device until the batch is done. Both
give the same results (``tests/sim/test_layouts.py``); ``layout=`` and ``device_arrays=`` choose
explicitly.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from swarmtai.interrupt import deferred_interrupt
from swarmtai.neat.phenotype import Phenotype, PhenotypeBatch, flatten
from swarmtai.sim import backend, held
from swarmtai.sim.levels import by_levels
from swarmtai.world import layout
from swarmtai.world.layout import HasWorldSpec, WorldSpec, world_spec
from swarmtai.world.params import KERNEL_PARAMS, SimParams, choice_codes
from swarmtai.world.result import STAT_NAMES, SimResult, Trace
from swarmtai.world.states import StateSampling, vector_size


def pack_params(p: SimParams) -> npt.NDArray[np.float64]:
    """The kernel's float64 parameter vector, in the order of :data:`KERNEL_PARAMS`."""
    return np.array([getattr(p, name) for name in KERNEL_PARAMS], np.float64)


def ray_table(p: SimParams) -> npt.NDArray[np.float32]:
    """(rays, 2) cos/sin of every ray angle: obstacle, then robot, then station rings."""
    angles = np.concatenate(
        [layout.ray_angles(n) for n in (p.obstacle_rays, p.robot_rays, p.station_rays)]
    )
    return np.ascontiguousarray(np.stack([np.cos(angles), np.sin(angles)], -1), np.float32)


GRID_FROM = 16
"""Swarms of at least this many robots use the neighbour grid; smaller ones one cell."""


CELLS_PER_ROBOT = 8
"""The grid never has more cells than this many per robot: every step clears each cell, so a
huge arena (``sim.arena_half = 1000``) would otherwise spend its time, and a world's memory
(tens of millions of cells), on empty cells. Fewer, wider cells give the same results, only
more pairs to test (the paper's 3 m arena stays at 9 x 9 for 16 robots and more)."""


def grid_size(p: SimParams, robots: int) -> int:
    """Cells per side of the neighbour grid: as many as fit with cells at least as wide as the
    farthest robot-robot interaction (2 r + robot range, or the count range), and at most
    :data:`CELLS_PER_ROBOT` cells per robot."""
    if robots < GRID_FROM:
        return 1
    reach = max(2 * p.robot_radius + max(p.robot_range, p.obstacle_range), p.count_range)
    fits = int(np.floor(2 * p.arena_half / reach))
    return max(1, min(fits, math.isqrt(CELLS_PER_ROBOT * robots)))


class _Buffers:
    """Per-world state and record arrays for ``worlds`` worlds and ``nodes`` nodes per network,
    as NumPy arrays or, with ``device``, Taichi ndarrays."""

    def __init__(
        self,
        worlds: int,
        robots: int,
        nodes: int,
        samples: int,
        cells: int,
        device: bool,
    ) -> None:
        self.worlds, self.robots, self.nodes, self.samples = worlds, robots, nodes, samples
        self.cells, self.device = cells, device
        from swarmtai.kernels.network import LANES, lanes_for
        from swarmtai.kernels.state import N_SCRATCH, N_WORLD

        make = _device_zeros if device else _host_zeros
        lanes = lanes_for(robots)
        self.pose = make((worlds, robots, 3), np.float32)
        self.energy = make((worlds, robots), np.float64)
        self.death = make((worlds, robots), np.int32)
        # a world's robots side by side in every node slot (kernels.network.robot_values),
        # stored as vectors of LANES floats
        self.values = make((worlds * 2 * nodes * lanes // LANES, LANES), np.float32, vector=True)
        self.partial = make((worlds * nodes * lanes // LANES, LANES), np.float32, vector=True)
        self.scratch = make((worlds, robots, N_SCRATCH), np.float32)
        self.world = make((worlds, N_WORLD), np.float64)
        self.grid_start = make((worlds, cells + 1), np.int32)
        self.grid_fill = make((worlds, cells), np.int32)
        self.grid_items = make((worlds, robots), np.int32)
        self.grid_cell = make((worlds, robots), np.int32)
        self.sample = make((worlds, max(samples, 1), robots, 2), np.float32)
        self.stats = make((worlds, len(STAT_NAMES)), np.float64)

    def state(self) -> dict[str, Any]:
        """The state and record arrays under the kernel's argument names."""
        return {
            "pose": self.pose,
            "robot_energy": self.energy,
            "death": self.death,
            "values": self.values,
            "partial": self.partial,
            "scratch": self.scratch,
            "world": self.world,
            "grid_start": self.grid_start,
            "grid_fill": self.grid_fill,
            "grid_items": self.grid_items,
            "grid_cell": self.grid_cell,
            "samples": self.sample,
            "stats": self.stats,
        }

    def fits(self, worlds: int, robots: int, nodes: int, samples: int, cells: int) -> bool:
        return (
            worlds <= self.worlds
            and robots == self.robots
            and nodes <= self.nodes
            and samples <= self.samples
            and cells <= self.cells
        )


TI_DTYPES = {"float32": "f32", "float64": "f64", "int32": "i32", "int64": "i64", "int8": "i8"}


def _device_zeros(shape: tuple[int, ...], dtype: Any, vector: bool = False) -> Any:
    """A Taichi ndarray of zeros; with ``vector`` its last axis is the elements' vector."""
    import taichi as ti

    element = getattr(ti, TI_DTYPES[np.dtype(dtype).name])
    if vector:
        return ti.Vector.ndarray(shape[-1], element, shape[:-1])
    return ti.ndarray(element, shape)


def _host_zeros(shape: tuple[int, ...], dtype: Any, vector: bool = False) -> Any:
    """A NumPy array of zeros (``vector``: its last axis is read as the elements' vector)."""
    return np.zeros(shape, dtype)


def _to_device(array: npt.NDArray[Any]) -> Any:
    """A Taichi ndarray holding a copy of ``array``."""
    out = _device_zeros(array.shape, array.dtype)
    out.from_numpy(np.ascontiguousarray(array))
    return out


def _host(array: Any) -> npt.NDArray[Any]:
    return array if isinstance(array, np.ndarray) else array.to_numpy()


def _grow(have: int, need: int) -> int:
    return have if need <= have else max(need, 2 * have)


class TaichiSimulator:
    """Simulates batches of phenotypes in one kind of world (a :class:`WorldSpec`, or a task
    holding one) with the Taichi step kernel."""

    @deferred_interrupt()  # Taichi's Python layer: the kernel's argument types, first arrays
    def __init__(
        self,
        world: WorldSpec | HasWorldSpec,
        params: SimParams | None = None,
        arch: str = "cpu",
        *,
        grid: int | None = None,
        layout: str = "auto",
        device_arrays: bool | None = None,
        launch_steps: int | None = None,
        held_steps: bool = True,
        states: StateSampling | None = None,
    ) -> None:
        """``grid`` forces the neighbour grid's cells per side (1: all pairs; by default
        :func:`grid_size` chooses); ``layout`` is ``world``, ``robot`` or ``auto`` (world on the
        CPU, robot on a GPU); ``device_arrays`` keeps the state in Taichi ndarrays (default: on
        a GPU); ``launch_steps`` cuts the world layout's one launch into launches of that many
        steps (the state waits in the arrays between them; the results are the same);
        ``held_steps=False`` computes every network on every step instead of only what moves
        between two sensor updates (:mod:`swarmtai.sim.held`; the results are the same);
        ``states`` asks for the sampled sensor-effector states (:mod:`swarmtai.world.states`)."""
        backend.init(arch)
        from swarmtai.kernels import launch  # imported after ti.init, on first use

        if layout not in ("auto", "world", "robot"):
            raise ValueError(f"unknown layout {layout!r}")
        self.kernels = launch
        """The kernel's launch module (:mod:`swarmtai.kernels.launch`): its phases, its argument
        pack and the step kernel."""
        self.spec = world_spec(world)
        self.params = params or SimParams()
        self.arch = arch
        self.layout = ("world" if arch == "cpu" else "robot") if layout == "auto" else layout
        self.device = arch != "cpu" if device_arrays is None else device_arrays
        self._params = pack_params(self.params)
        self._rays = ray_table(self.params)
        self._buffers: _Buffers | None = None
        self._grid = grid
        if launch_steps is not None and launch_steps < 1:
            raise ValueError(f"launch_steps must be at least 1, not {launch_steps}")
        self._launch_steps = launch_steps
        self._every_step = int(not held_steps)
        self.states = states
        self._state_buffers: dict[str, Any] = {}
        self._untraced = self._trace_arrays(1, 1, 1, trace=False)

    def _buffers_for(
        self, worlds: int, robots: int, nodes: int, samples: int, cells: int
    ) -> _Buffers:
        """The buffers, reallocated (geometrically larger) only when this batch does not fit."""
        b = self._buffers
        if b is None or b.robots != robots:
            b = _Buffers(worlds, robots, nodes, samples, cells, self.device)
        elif not b.fits(worlds, robots, nodes, samples, cells):
            b = _Buffers(
                _grow(b.worlds, worlds),
                robots,
                _grow(b.nodes, nodes),
                _grow(b.samples, samples),
                max(b.cells, cells),
                self.device,
            )
        self._buffers = b
        return b

    @deferred_interrupt()
    def run(
        self,
        phenotypes: Sequence[Phenotype] | PhenotypeBatch,
        poses: npt.NDArray[np.float64],
        *,
        steps: int | None = None,
        trace: bool = False,
    ) -> SimResult:
        """Simulate every genome in every trial. ``poses`` is (T, R, 3), the same T trials for
        every genome, or (G, T, R, 3), each genome's own trials (see :func:`world_poses`).
        A Ctrl-C arrives when the batch is done, never inside Taichi's Python layer
        (:mod:`swarmtai.interrupt`)."""
        batch = phenotypes if isinstance(phenotypes, PhenotypeBatch) else flatten(phenotypes)
        p, spec = self.params, self.spec
        if batch.n_inputs != spec.n_inputs or batch.n_outputs != spec.n_outputs:
            raise ValueError(
                f"{spec.name} networks need {spec.n_inputs} inputs and {spec.n_outputs} outputs"
            )
        steps = p.steps if steps is None else steps
        n_g = batch.n_genomes
        starts = layout.world_poses(poses, n_g)
        n_w, n_r, _ = starts.shape
        n_t = n_w // n_g
        n_s = steps // p.sample_every
        grid_n = self._grid if self._grid is not None else grid_size(p, n_r)
        if grid_n < 1:
            raise ValueError(f"the neighbour grid needs at least one cell per side, not {grid_n}")
        kernels = self.kernels
        local = n_r <= kernels.LOCAL_ROBOTS  # a thread keeps the swarm's state in its own variables
        buf = self._buffers_for(n_w, n_r, batch.max_nodes, n_s, grid_n * grid_n)
        batch = by_levels(batch)  # nodes of one level side by side (the same floats)
        links = held.held_links(batch)  # which links change between sensor updates
        code = 2 * batch.conn_src + batch.conn_recurrent
        inputs: dict[str, Any] = {
            "params": self._params,
            "rays": self._rays,
            "init_pose": np.ascontiguousarray(starts, np.float32),
            "eval_start": batch.eval_start,
            "order": batch.order,
            "bias": batch.bias,
            "steepness": batch.steepness,
            "activation": batch.activation,
            "moving": links.moving,
            "conn_start": batch.conn_start,
            "conn_split": links.conn_split,
            "conn_code": np.ascontiguousarray(code[links.link_order], np.int32),
            "conn_weight": np.ascontiguousarray(batch.conn_weight[links.link_order]),
        }
        if self.device:
            inputs = {name: _to_device(x) for name, x in inputs.items()}
        tr = self._trace_arrays(n_w, steps, n_r, trace) if trace else self._untraced
        sampled = self._state_arrays(n_w, steps, n_r)
        scalars = {
            "n_trials": n_t,
            "n_inputs": spec.n_inputs,
            "sample_every": p.sample_every,
            "n_obstacle_rays": p.obstacle_rays,
            "n_robot_rays": p.robot_rays,
            "n_station_rays": p.station_rays,
            "node_stride": 2 * buf.nodes,
            "grid_n": grid_n,
            "sensor_period": p.sensor_period,
            **choice_codes(p),  # collision, charge_select, charging_input, energy_order
            "charge_delay": p.charge_delay,
            "revive": int(p.revive),
            "every_step": self._every_step,
            **sampled["scalars"],
        }
        ints = np.array([scalars[name] for name in kernels.SCALARS], np.int32)
        arrays = {
            "ints": _to_device(ints) if self.device else ints,
            **inputs,
            **buf.state(),
            **sampled["arrays"],
            "trace_pose": tr["pose"],
            "trace_energy": tr["energy"],
            "trace_inputs": tr["inputs"],
            "trace_outputs": tr["outputs"],
            "trace_charging": tr["charging"],
        }
        pack = kernels.pack_arrays(**arrays)  # built once: every launch of the run passes these
        kernel = kernels.run_step

        def launch(phase: int, t0: int, t1: int) -> None:
            kernel(
                energy=spec.energy,
                trace=trace,
                phase=phase,
                grid=grid_n > 1,
                swarm=n_r if phase == kernels.WORLD else 0,  # compiled once per swarm size
                states=sampled["flags"],
                t0=t0,
                t1=t1,
                n_worlds=n_w,
                n_robots=n_r,
                A=pack,
            )

        if self.layout == "world":
            phase = kernels.WORLD if local else kernels.WORLD_ARRAYS
            chunk = self._launch_steps or steps
            for t0 in range(0, steps, chunk):
                launch(phase, t0, min(t0 + chunk, steps))
        else:
            launch(kernels.START, 0, 0)
            for t in range(steps):
                launch(kernels.THINK, t, t + 1)
                launch(kernels.COLLIDE, t, t + 1)
                launch(kernels.SETTLE, t, t + 1)
        shape = (n_g, n_t)
        traced = None
        if trace:
            host = {name: _host(a) for name, a in tr.items()}
            traced = Trace(
                **{
                    field: host[field].reshape(*shape, *host[field].shape[1:])
                    for field in ("pose", "energy", "inputs", "outputs", "charging")
                }
            )
        return SimResult(
            final_pose=_host(buf.pose)[:n_w].astype(np.float64).reshape(*shape, n_r, 3),
            final_energy=_host(buf.energy)[:n_w].copy().reshape(*shape, n_r),
            death_step=_host(buf.death)[:n_w].copy().reshape(*shape, n_r),
            samples=_host(buf.sample)[:n_w, :n_s].astype(np.float64).reshape(*shape, n_s, n_r, 2),
            stats=_host(buf.stats)[:n_w].copy().reshape(*shape, len(STAT_NAMES)),
            trace=traced,
            state_keys=sampled["keys"](shape),
            state_windows=sampled["windows"](shape),
        )

    def _state_arrays(self, worlds: int, steps: int, robots: int) -> dict[str, Any]:
        """The state accumulators' kernel arrays and scalars (1-element stand-ins for those not
        kept), their compile-time flags, and how to read each back as a (G, T, ...) array (None
        when not kept)."""
        from swarmtai.kernels.constants import STATE_KEYS, STATE_WINDOWS

        states = self.states or StateSampling()
        n_e = states.samples(steps)
        if states.windows and (n_e == 0 or n_e % states.windows):
            raise ValueError(
                f"{states.windows} state windows need a multiple of {states.windows} samples, "
                f"not {n_e} ({steps} steps, one sample every {states.every})"
            )
        keys_on, windows_on = self.states is not None and states.bins, states.windows
        keys = self._state_buffer("keys", (worlds, n_e, robots) if keys_on else (1, 1, 1), np.int64)
        windows = self._state_buffer(
            "windows",
            (worlds, states.windows, vector_size(self.spec)) if windows_on else (1, 1, 1),
            np.float64,
        )
        cuts = states.cuts() if keys_on else np.zeros(1)

        def read(array: Any, on: Any) -> Any:
            if not on:
                return lambda shape: None
            return lambda shape: _host(array)[:worlds].copy().reshape(*shape, *array.shape[1:])

        return {
            "arrays": {
                "state_cuts": _to_device(cuts) if self.device else cuts,
                "state_keys": keys,
                "state_windows": windows,
            },
            "scalars": {
                "state_every": states.every,
                "state_bins": max(states.bins, 1),
                "state_per_window": n_e // states.windows if windows_on else 1,
            },
            "flags": (STATE_KEYS if keys_on else 0) | (STATE_WINDOWS if windows_on else 0),
            "keys": read(keys, keys_on),
            "windows": read(windows, windows_on),
        }

    def _state_buffer(self, name: str, shape: tuple[int, ...], dtype: Any) -> Any:
        """A state accumulator of at least ``shape[0]`` worlds, kept between batches and grown
        geometrically like the other buffers (the kernel writes every key of a batch's worlds
        and zeroes their windows at the start, so a reused buffer needs no clearing)."""
        cache = self._state_buffers
        have = cache.get(name)
        if have is None or tuple(have.shape[1:]) != shape[1:] or have.shape[0] < shape[0]:
            worlds = shape[0] if have is None else _grow(have.shape[0], shape[0])
            make = _device_zeros if self.device else np.zeros
            have = cache[name] = make((worlds, *shape[1:]), dtype)
        return have

    def _trace_arrays(self, worlds: int, steps: int, robots: int, trace: bool) -> dict[str, Any]:
        """Fresh trace arrays (1-element stand-ins when not tracing, made once in __init__);
        inputs and outputs start as NaN, since dead robots never write them."""
        spec = self.spec
        if trace:
            arrays: dict[str, npt.NDArray[Any]] = {
                "pose": np.zeros((worlds, steps + 1, robots, 3), np.float32),
                "energy": np.zeros((worlds, steps + 1, robots), np.float64),
                "inputs": np.full((worlds, steps, robots, spec.n_inputs), np.nan, np.float32),
                "outputs": np.full((worlds, steps, robots, spec.n_outputs), np.nan, np.float32),
                "charging": np.zeros((worlds, steps, robots), np.int8),
            }
        else:
            arrays = {
                "pose": np.zeros((1, 1, 1, 3), np.float32),
                "energy": np.zeros((1, 1, 1), np.float64),
                "inputs": np.zeros((1, 1, 1, 1), np.float32),
                "outputs": np.zeros((1, 1, 1, 1), np.float32),
                "charging": np.zeros((1, 1, 1), np.int8),
            }
        if self.device:
            return {name: _to_device(a) for name, a in arrays.items()}
        return arrays
