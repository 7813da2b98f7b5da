"""The NumPy reference simulator: the model of docs/model.md written for clarity, not speed.

It runs one world at a time, one robot at a time, in float64, and returns the same
:class:`~swarmtai.world.result.SimResult` as the Taichi kernels. The tests compare the two; the
benchmark uses it as the baseline.

One step of one world, numbered and named as in docs/model.md and the kernels
(:mod:`swarmtai.kernels`: ``sense``, ``network``, ``motion``, ``collide``, ``station``,
``energy``, ``record``, put together by ``world``):

1. ``sense``: every living robot senses (from the poses at the start of the step) on every
   ``sensor_period``-th step, and holds its last readings in between;
2. ``network``: its network runs once;
3. ``actuate``: ``vl = (2 o0 - 1) vmax``, ``vr = (2 o1 - 1) vmax``, both 0 when the stop output
   is above STOP_THRESHOLD;
4. ``propose_move``: every robot proposes its differential-drive move (exact arc);
5. ``collide``: the stop rule accepts a proposal only if it overlaps no wall and neither the
   previous nor the proposed position of any other robot (the robot keeps its position, its
   heading still turns); or the sequential ``slide`` rule;
6. ``apply``: accepted moves and every new heading take effect;
7. ``station`` (sharing): the station is claimed, kept or released;
8. ``energy`` (sharing): energy is drained and charged, robots die;
9. ``record`` (in :func:`simulate`): the step's statistics, samples and trace.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from swarmtai.neat.phenotype import Phenotype, activate
from swarmtai.world import layout
from swarmtai.world import result as rec
from swarmtai.world.layout import HasWorldSpec, WorldSpec, world_spec
from swarmtai.world.params import SimParams
from swarmtai.world.result import SimResult, Trace
from swarmtai.world.states import StateSampling, state_keys, state_vectors, vector_size

INF = math.inf
SMALL_TURN = 1e-4
"""Below this half-turn angle (rad) the arc's sin(h)/h is replaced by its series 1 - h^2/6."""


def ray_disc(ox: float, oy: float, ux: float, uy: float, cx: float, cy: float, r: float) -> float:
    """Distance along the ray (o, u) to the disc (c, r); 0 if o is inside it, inf if missed."""
    mx, my = ox - cx, oy - cy
    cc = mx * mx + my * my - r * r
    if cc <= 0.0:
        return 0.0
    b = mx * ux + my * uy
    if b >= 0.0:
        return INF
    disc = b * b - cc
    if disc < 0.0:
        return INF
    return -b - math.sqrt(disc)


def ray_walls(ox: float, oy: float, ux: float, uy: float, half: float) -> float:
    """Distance along the ray (o, u) to the arena's walls at +-half."""
    t = INF
    if ux > 0.0:
        t = min(t, (half - ox) / ux)
    elif ux < 0.0:
        t = min(t, (-half - ox) / ux)
    if uy > 0.0:
        t = min(t, (half - oy) / uy)
    elif uy < 0.0:
        t = min(t, (-half - oy) / uy)
    return max(t, 0.0)


def arc_move(
    x: float, y: float, theta: float, vl: float, vr: float, p: SimParams
) -> tuple[float, float, float]:
    """Differential drive, exact arc integration over one step (docs/model.md).

    v = (vl + vr)/2, w = (vr - vl)/L; the robot travels the chord 2 (v/w) sin(w dt / 2) in the
    direction theta + w dt / 2 (a straight line when w = 0). The heading is wrapped to [-pi, pi).
    """
    v = 0.5 * (vl + vr)
    omega = (vr - vl) / p.wheel_base
    half = 0.5 * omega * p.dt
    sinc = 1.0 - half * half / 6.0 if abs(half) < SMALL_TURN else math.sin(half) / half
    chord = v * p.dt * sinc
    heading = theta + omega * p.dt
    heading -= 2.0 * math.pi * math.floor((heading + math.pi) / (2.0 * math.pi))
    return x + chord * math.cos(theta + half), y + chord * math.sin(theta + half), heading


def drain(vl: float, vr: float, p: SimParams) -> float:
    """Energy spent in one step: (5 + 5 (|vl| + |vr|) / (2 vmax)) dt (§4.1)."""
    return (p.drain_idle + p.drain_motor * (abs(vl) + abs(vr)) / (2.0 * p.max_speed)) * p.dt


def _ring(
    x: float,
    y: float,
    theta: float,
    angles: npt.NDArray[np.float64],
    reach: float,
    start: float,
    hit: object,
) -> list[float]:
    """The 8 sector readings 2 d / reach - 1 of a ring whose rays start ``start`` from the
    robot's centre (its perimeter, or the station ring's 0.01 m)."""
    n = len(angles) // layout.SECTORS
    readings = []
    for sector in range(layout.SECTORS):
        d = reach
        for a in angles[sector * n : (sector + 1) * n]:
            ux, uy = math.cos(theta + a), math.sin(theta + a)
            ox, oy = x + start * ux, y + start * uy
            d = min(d, hit(ox, oy, ux, uy))  # type: ignore[operator]
        readings.append(layout.reading(d, reach))
    return readings


class _World:
    """One trial of one genome, stepped by :func:`simulate`."""

    def __init__(
        self, spec: WorldSpec, p: SimParams, phenotype: Phenotype, start: npt.NDArray
    ) -> None:
        self.spec, self.p, self.net = spec, p, phenotype
        self.n = start.shape[0]
        self.x, self.y, self.theta = (start[:, k].astype(np.float64).copy() for k in range(3))
        self.energy = np.full(self.n, p.energy_max)
        self.alive = np.ones(self.n, bool)
        self.death = np.full(self.n, -1, np.int32)
        self.memory = [np.zeros(phenotype.n_nodes) for _ in range(self.n)]
        self.readings = np.zeros((self.n, phenotype.n_inputs))
        self.owner = -1
        self.anchor = (0.0, 0.0)
        self.permanence = 0
        self.charged = -1
        self.angles = {
            "obstacle": layout.ray_angles(p.obstacle_rays),
            "robot": layout.ray_angles(p.robot_rays),
            "station": layout.ray_angles(p.station_rays),
        }

    def sense(self, r: int) -> list[float]:
        """The network inputs of robot r (docs/model.md sensor table and input order)."""
        p, x, y, th = self.p, self.x[r], self.y[r], self.theta[r]
        rad = p.robot_radius
        # robots farther than 2 r + range cannot be hit by any ray: leave them out
        reach = 2 * rad + max(p.obstacle_range, p.robot_range)
        others = [
            j for j in range(self.n) if j != r and math.hypot(self.x[j] - x, self.y[j] - y) < reach
        ]

        def obstacle(ox: float, oy: float, ux: float, uy: float) -> float:
            d = ray_walls(ox, oy, ux, uy, p.arena_half)
            for j in others:
                d = min(d, ray_disc(ox, oy, ux, uy, self.x[j], self.y[j], rad))
            return d

        def robot(ox: float, oy: float, ux: float, uy: float) -> float:
            return min(
                (ray_disc(ox, oy, ux, uy, self.x[j], self.y[j], rad) for j in others), default=INF
            )

        inputs = _ring(x, y, th, self.angles["obstacle"], p.obstacle_range, rad, obstacle)
        inputs += _ring(x, y, th, self.angles["robot"], p.robot_range, rad, robot)
        if not self.spec.energy:
            near = sum(
                1
                for j in range(self.n)
                if j != r and math.hypot(self.x[j] - x, self.y[j] - y) < p.count_range
            )
            inputs.append(layout.reading(near, self.n - 1))
            return inputs

        def station(ox: float, oy: float, ux: float, uy: float) -> float:
            return ray_disc(ox, oy, ux, uy, 0.0, 0.0, p.station_radius)

        start = p.station_ray_start  # the station ring sees only the station, never occluded
        inputs += _ring(x, y, th, self.angles["station"], p.station_range, start, station)
        inputs.append(layout.reading(self.energy[r], p.energy_max))
        flag = self.owner if p.charging_input == "selected" else self.charged
        inputs.append(1.0 if flag == r else -1.0)
        return inputs

    def step(self, t: int) -> tuple[npt.NDArray, npt.NDArray, npt.NDArray]:
        """Steps 1-8; return (inputs, outputs, wheels), NaN rows for dead robots."""
        p, n = self.p, self.n
        inputs = np.full((n, self.net.n_inputs), np.nan)
        outputs = np.full((n, self.net.n_outputs), np.nan)
        wheels = np.zeros((n, 2))
        for r in np.flatnonzero(self.alive).tolist():
            if t % p.sensor_period == 0:  # 1. sense, else hold the last readings
                self.readings[r] = self.sense(r)
            inputs[r] = self.readings[r]
            outputs[r] = self.network(r, inputs[r])  # 2.
            wheels[r] = self.actuate(outputs[r])  # 3.
        proposed = [self.propose_move(r, wheels[r]) for r in range(n)]  # 4.
        old_x, old_y = self.x.copy(), self.y.copy()
        if p.collision == "slide":  # 5. (the slide rule moves the robots itself)
            self._slide(proposed)
        else:
            self.apply(proposed, self.collide(proposed))  # 5., 6.
        for r in range(n):
            self.theta[r] = proposed[r][2]
        if self.spec.energy:
            self.station(old_x, old_y)  # 7.
            self.energy_step(t, wheels)  # 8.
        return inputs, outputs, wheels

    def network(self, r: int, inputs: npt.NDArray) -> npt.NDArray:
        """Step 2: robot ``r``'s network, once; returns its outputs."""
        self.memory[r] = activate(self.net, inputs, self.memory[r])
        return self.memory[r][self.net.n_inputs : self.net.n_inputs + self.net.n_outputs]

    def actuate(self, outputs: npt.NDArray) -> npt.NDArray:
        """Step 3 (§3.1): the wheel speeds; a stop output above STOP_THRESHOLD stops both."""
        if outputs[2] > layout.STOP_THRESHOLD:
            return np.zeros(2)
        return layout.wheel_speed(outputs[:2], self.p.max_speed)

    def propose_move(self, r: int, wheels: npt.NDArray) -> tuple[float, float, float]:
        """Step 4: robot ``r``'s exact-arc move."""
        return arc_move(self.x[r], self.y[r], self.theta[r], wheels[0], wheels[1], self.p)

    def collide(self, proposed: list[tuple[float, float, float]]) -> list[bool]:
        """Step 5, the stop rule: which proposals overlap no wall and neither the previous nor
        the proposed position of any other robot."""
        p, n = self.p, self.n
        limit, two_r_sq = p.arena_half - p.robot_radius, (2.0 * p.robot_radius) ** 2

        def free(r: int) -> bool:
            qx, qy, _ = proposed[r]
            if abs(qx) > limit or abs(qy) > limit:
                return False
            for j in range(n):
                if j == r:
                    continue
                if (qx - self.x[j]) ** 2 + (qy - self.y[j]) ** 2 < two_r_sq:
                    return False
                if (qx - proposed[j][0]) ** 2 + (qy - proposed[j][1]) ** 2 < two_r_sq:
                    return False
            return True

        return [free(r) for r in range(n)]

    def apply(self, proposed: list[tuple[float, float, float]], accepted: list[bool]) -> None:
        """Step 6: the accepted moves take effect (headings are set by the caller)."""
        for r in range(self.n):
            if accepted[r]:
                self.x[r], self.y[r] = proposed[r][0], proposed[r][1]

    def _blocker(self, r: int, qx: float, qy: float) -> int:
        """The first obstacle robot ``r`` at (qx, qy) would overlap: -2 a wall, j a robot (at
        its position so far this step), -1 none."""
        p = self.p
        limit = p.arena_half - p.robot_radius
        if abs(qx) > limit or abs(qy) > limit:
            return -2
        for j in range(self.n):
            if j != r and (qx - self.x[j]) ** 2 + (qy - self.y[j]) ** 2 < (2 * p.robot_radius) ** 2:
                return j
        return -1

    def _slide(self, proposed: list[tuple[float, float, float]]) -> None:
        """Step 5 with ``collision = slide`` (see :func:`swarmtai.kernels.collide.slide`): robots in
        index order; a blocked move slides along the wall (x wall_slide) or loses its component
        towards the robot in the way (x robot_slide); a slide that still overlaps is dropped."""
        p = self.p
        limit = p.arena_half - p.robot_radius
        for r in range(self.n):
            px, py = self.x[r], self.y[r]
            qx, qy = proposed[r][0], proposed[r][1]
            hit = self._blocker(r, qx, qy)
            if hit != -1:
                dx, dy = qx - px, qy - py
                if hit == -2:
                    dx = 0.0 if abs(qx) > limit else dx
                    dy = 0.0 if abs(qy) > limit else dy
                    dx, dy = dx * p.wall_slide, dy * p.wall_slide
                else:
                    nx, ny = px - self.x[hit], py - self.y[hit]
                    norm = math.hypot(nx, ny)
                    if norm > 0.0:
                        nx, ny = nx / norm, ny / norm
                    along = dx * nx + dy * ny
                    if along < 0.0:
                        dx, dy = dx - along * nx, dy - along * ny
                    dx, dy = dx * p.robot_slide, dy * p.robot_slide
                qx, qy = px + dx, py + dy
                if self._blocker(r, qx, qy) != -1:
                    qx, qy = px, py
            self.x[r], self.y[r] = qx, qy

    def station(self, old_x: npt.NDArray, old_y: npt.NDArray) -> None:
        """Step 7 (§4.1, the original's ``StaticPointOfCharge``; see
        :func:`swarmtai.kernels.station.update_station`): release the held robot if it left the
        charging distance or drifted more than the tolerance from where it was selected (or, without
        ``revive``, died); a free station selects the nearest robot in range (``nearest``) or the
        lowest-index living robot in range that moved less than the tolerance in this step and was
        not just released (``still``); the held robot is charged once its permanence exceeds the
        delay."""
        p = self.p
        tol_sq, charge_distance_sq = p.charge_tolerance**2, p.charge_distance**2
        released = -1
        if self.owner >= 0:
            o = self.owner
            in_zone = self.x[o] ** 2 + self.y[o] ** 2 <= charge_distance_sq
            still = (self.x[o] - self.anchor[0]) ** 2 + (self.y[o] - self.anchor[1]) ** 2 <= tol_sq
            dead = not p.revive and not self.alive[o]
            if not (in_zone and still) or dead:
                released, self.owner, self.permanence = o, -1, 0
        if self.owner < 0:
            nearest = INF
            for r in range(self.n):
                d_sq = self.x[r] ** 2 + self.y[r] ** 2
                if p.charge_select == "nearest":
                    if (
                        (p.revive or self.alive[r])
                        and d_sq <= charge_distance_sq
                        and d_sq < nearest
                    ):
                        self.owner, nearest = r, d_sq
                    continue
                moved_sq = (self.x[r] - old_x[r]) ** 2 + (self.y[r] - old_y[r]) ** 2
                if (
                    self.alive[r]
                    and r != released
                    and moved_sq < tol_sq
                    and d_sq <= charge_distance_sq
                ):
                    self.owner = r
                    break
            if self.owner >= 0:
                self.anchor = (self.x[self.owner], self.y[self.owner])
        self.charged = -1
        if self.owner >= 0:
            if self.permanence > p.charge_delay:
                self.charged = self.owner
            else:
                self.permanence += 1

    def energy_step(self, t: int, wheels: npt.NDArray) -> None:
        """Step 8 (§4.1; see :func:`swarmtai.kernels.energy.update_energy`): the charged robot
        gains, the living drain (``charge-first``: the capped charge, then the drain of a robot
        above 0; ``together``: min(E_max, E - drain + charge)); a robot at 0 dies at step t + 1, a
        dead one lifted above 0 lives again."""
        p = self.p
        for r in range(self.n):
            gain = self.charged == r
            if not (self.alive[r] or gain):
                continue
            spent = drain(wheels[r, 0], wheels[r, 1], p)
            e = self.energy[r]
            if p.energy_order == "charge-first":
                if gain:
                    e = min(p.energy_max, e + p.charge_rate * p.dt)
                if e > 0.0:
                    e -= spent
            else:
                e = min(p.energy_max, e - spent + (p.charge_rate * p.dt if gain else 0.0))
            if e <= 0.0:
                if self.alive[r]:
                    self.alive[r], self.death[r] = False, t + 1
                e = 0.0
            elif not self.alive[r]:
                self.alive[r], self.death[r] = True, -1
            self.energy[r] = e


def simulate(
    world: WorldSpec | HasWorldSpec,
    params: SimParams,
    phenotypes: Sequence[Phenotype],
    poses: npt.NDArray[np.float64],
    *,
    steps: int | None = None,
    trace: bool = False,
    states: StateSampling | None = None,
) -> SimResult:
    """Simulate every genome in every trial; ``poses`` is (T, R, 3), shared by all genomes, or
    (G, T, R, 3), each genome's own trials; ``states``: the sampled sensor-effector states to
    keep (:mod:`swarmtai.world.states`)."""
    p, spec = params, world_spec(world)
    steps = p.steps if steps is None else steps
    n_g = len(phenotypes)
    starts = layout.world_poses(poses, n_g)
    n_t = starts.shape[0] // n_g
    n_r = starts.shape[1]
    starts = starts.reshape(n_g, n_t, n_r, 3)
    n_s = steps // p.sample_every
    final_pose = np.zeros((n_g, n_t, n_r, 3))
    final_energy = np.zeros((n_g, n_t, n_r))
    death = np.zeros((n_g, n_t, n_r), np.int32)
    samples = np.zeros((n_g, n_t, n_s, n_r, 2))
    stats = np.zeros((n_g, n_t, len(rec.STAT_NAMES)))
    n_in = spec.n_inputs
    sampling = states or StateSampling()
    n_e = sampling.samples(steps)
    if sampling.windows and (n_e == 0 or n_e % sampling.windows):
        raise ValueError(f"{sampling.windows} state windows need a multiple of them in samples")
    keys = np.zeros((n_g, n_t, n_e, n_r), np.int64) if states and states.bins else None
    windows = None
    if states and states.windows:
        windows = np.zeros((n_g, n_t, states.windows, vector_size(spec)))
    if trace:
        t_pose = np.zeros((n_g, n_t, steps + 1, n_r, 3), np.float32)
        t_energy = np.zeros((n_g, n_t, steps + 1, n_r))
        t_in = np.zeros((n_g, n_t, steps, n_r, n_in), np.float32)
        t_out = np.zeros((n_g, n_t, steps, n_r, spec.n_outputs), np.float32)
        t_charge = np.zeros((n_g, n_t, steps, n_r), np.int8)
    for g, net in enumerate(phenotypes):
        for trial in range(n_t):
            w = _World(spec, p, net, starts[g, trial])
            if trace:
                t_pose[g, trial, 0] = np.stack([w.x, w.y, w.theta], -1)
                t_energy[g, trial, 0] = w.energy
            for t in range(steps):
                inputs, outputs, wheels = w.step(t)
                if spec.energy:  # 9. record
                    record(stats[g, trial], w, wheels, p)
                if (t + 1) % p.sample_every == 0:
                    samples[g, trial, (t + 1) // p.sample_every - 1] = np.stack([w.x, w.y], -1)
                if states and (t + 1) % states.every == 0:
                    i = (t + 1) // states.every - 1
                    vectors = state_vectors(
                        spec, np.nan_to_num(inputs), np.nan_to_num(outputs), w.alive
                    )
                    if keys is not None:
                        keys[g, trial, i] = state_keys(vectors, w.alive, states.bins)
                    if windows is not None:
                        window = windows[g, trial, i // (n_e // states.windows)]
                        for r in range(n_r):  # robot by robot, as the kernel adds
                            window += vectors[r]
                if trace:
                    t_pose[g, trial, t + 1] = np.stack([w.x, w.y, w.theta], -1)
                    t_energy[g, trial, t + 1] = w.energy
                    t_in[g, trial, t], t_out[g, trial, t] = inputs, outputs
                    t_charge[g, trial, t, :] = 0
                    if w.charged >= 0:
                        t_charge[g, trial, t, w.charged] = 1
            final_pose[g, trial] = np.stack([w.x, w.y, w.theta], -1)
            final_energy[g, trial] = w.energy
            death[g, trial] = w.death
    traced = Trace(t_pose, t_energy, t_in, t_out, t_charge) if trace else None
    return SimResult(final_pose, final_energy, death, samples, stats, traced, keys, windows)


def record(stats: npt.NDArray, w: _World, wheels: npt.NDArray, p: SimParams) -> None:
    """Step 9: accumulate one step of the sharing statistics (F_s Eq. 6, b_simple Eq. 7,
    b_extra Eq. 8)."""
    stats[rec.ENERGY_SUM] += w.energy.sum()
    alive = np.nonzero(w.alive)[0]
    if alive.size == 0:
        return
    stats[rec.ALIVE_STEPS] += 1.0
    stats[rec.ALIVE_ENERGY] += w.energy[alive].sum() / alive.size
    speed = np.abs(0.5 * (wheels[alive, 0] + wheels[alive, 1])) / p.max_speed
    stats[rec.ALIVE_SPEED] += speed.sum() / alive.size
    stats[rec.ALIVE_DISTANCE] += np.hypot(w.x[alive], w.y[alive]).sum() / alive.size


class ReferenceSimulator:
    """The reference simulator behind the same interface as the Taichi one."""

    def __init__(
        self,
        world: WorldSpec | HasWorldSpec,
        params: SimParams | None = None,
        *,
        states: StateSampling | None = None,
    ) -> None:
        self.spec = world_spec(world)
        self.params = params or SimParams()
        self.states = states

    def run(
        self,
        phenotypes: Sequence[Phenotype],
        poses: npt.NDArray[np.float64],
        *,
        steps: int | None = None,
        trace: bool = False,
    ) -> SimResult:
        """Simulate every genome in every trial; see :func:`simulate`."""
        return simulate(
            self.spec, self.params, phenotypes, poses, steps=steps, trace=trace, states=self.states
        )
