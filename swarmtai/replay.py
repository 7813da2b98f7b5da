"""``swarmtai replay``: re-simulate a genome and log every trial to a rerun recording.

For each trial ``k`` the recording holds, on a ``time`` timeline (simulated seconds):

- ``trial_k/arena``: the walls and the station (static), the robots as discs (coloured by
  robot; grey once dead, outlined in yellow while charging), their headings as arrows, and
  fading trails (the last 5 s bright, 5-15 s dim, 15-30 s faint; sampled every 0.5 s);
- ``trial_k/energy/robot_i``, ``trial_k/charging/robot_i``, ``trial_k/alive/robot_i``;
- ``trial_k/outputs/robot_i/{left,right,stop}`` and ``trial_k/inputs/robot_i/<sensor>``
  (NaN once the robot is dead).

The blueprint shows one tab per trial: the arena beside the energy, output and input plots.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from swarmtai.neat.genome import Genome
from swarmtai.palette import DEAD, ROBOT_COLOURS
from swarmtai.tasks.base import Task
from swarmtai.world.params import SimParams
from swarmtai.world.result import Trace

TRAIL_EVERY = 5
"""Trails are sampled every 5 steps (0.5 s)."""
TRAIL_WINDOWS = ((0, 50, 255), (50, 150, 130), (150, 300, 50))
"""(from, to, alpha) in steps before now: the trail's three fading segments."""


@dataclass(frozen=True)
class ReplaySummary:
    path: Path
    trials: int
    steps: int
    trial_fitness: npt.NDArray[np.float64]
    fitness: float


REPLAY_TRACE_COPIES = 3
"""What a replay holds per traced value, in units of the trace: the float32 trace itself and
the float64 columns logged to the recording from it."""


def _trails(pose: npt.NDArray[np.float32], t: int) -> list[npt.NDArray[np.float32]]:
    """The fading trail segments of every robot at step ``t`` (robot-major, window-minor)."""
    out = []
    for r in range(pose.shape[1]):
        for lo, hi, _ in TRAIL_WINDOWS:
            a, b = max(t - hi, 0), max(t - lo, 0)
            idx = np.arange(a, b + 1, TRAIL_EVERY)
            if idx.size == 0 or idx[-1] != b:
                idx = np.append(idx, b)
            out.append(pose[idx, r, :2])
    return out


def log_trial(rec, rr, prefix: str, trace: Trace, k: int, task: Task, params: SimParams) -> None:
    """Log trial ``k`` of the first genome of ``trace`` under ``prefix``."""
    pose = trace.pose[0, k]  # (steps + 1, R, 3)
    energy = trace.energy[0, k]
    steps, robots = pose.shape[0] - 1, pose.shape[1]
    times = np.arange(steps + 1) * params.dt
    index = [rr.TimeColumn("time", duration=times)]
    step_index = [rr.TimeColumn("time", duration=times[1:])]
    half = params.arena_half
    walls = [[-half, -half], [half, -half], [half, half], [-half, half], [-half, -half]]
    rec.log(
        f"{prefix}/arena/walls",
        rr.LineStrips2D([walls], colors=[[90, 90, 90]], radii=0.01),
        static=True,
    )
    if task.energy:
        rec.log(
            f"{prefix}/arena/station",
            rr.Points2D([[0.0, 0.0]], radii=params.station_radius, colors=[[250, 200, 0]]),
            static=True,
        )
    alive = energy > 0  # (steps + 1, R): a robot that died in step t is dead from pose t on
    charging = np.zeros((steps + 1, robots), bool)
    charging[1:] = trace.charging[0, k] > 0
    colours = np.broadcast_to(
        ROBOT_COLOURS[np.arange(robots) % len(ROBOT_COLOURS)], (steps + 1, robots, 3)
    ).copy()
    colours[~alive] = DEAD
    labels = [f"r{i}" for i in range(robots)] * (steps + 1)
    n = steps + 1
    rec.send_columns(
        f"{prefix}/arena/robots",
        indexes=index,
        columns=rr.Points2D.columns(
            positions=pose[..., :2].reshape(-1, 2),
            radii=np.full(n * robots, params.robot_radius, np.float32),
            colors=colours.reshape(-1, 3),
            labels=labels,
        ).partition([robots] * n),
    )
    heading = np.stack([np.cos(pose[..., 2]), np.sin(pose[..., 2])], -1) * 2.0 * params.robot_radius
    rec.send_columns(
        f"{prefix}/arena/headings",
        indexes=index,
        columns=rr.Arrows2D.columns(
            origins=pose[..., :2].reshape(-1, 2),
            vectors=heading.reshape(-1, 2),
            colors=colours.reshape(-1, 3),
        ).partition([robots] * n),
    )
    ring = np.where(charging, 1.0, 0.0)
    rec.send_columns(
        f"{prefix}/arena/charging",
        indexes=index,
        columns=rr.Points2D.columns(
            positions=pose[..., :2].reshape(-1, 2),
            radii=(ring * params.robot_radius * 1.4).reshape(-1).astype(np.float32),
            colors=np.tile(np.array([[250, 220, 0, 160]], np.uint8), (n * robots, 1)),
        ).partition([robots] * n),
    )
    sampled = np.arange(0, n, TRAIL_EVERY)
    strips: list[npt.NDArray[np.float32]] = []
    trail_colours = []
    for t in sampled:
        strips += _trails(pose, int(t))
        for r in range(robots):
            base = ROBOT_COLOURS[r % len(ROBOT_COLOURS)] if alive[t, r] else DEAD
            trail_colours += [[*base, alpha] for _, _, alpha in TRAIL_WINDOWS]
    per_step = robots * len(TRAIL_WINDOWS)
    rec.send_columns(
        f"{prefix}/arena/trails",
        indexes=[rr.TimeColumn("time", duration=times[sampled])],
        columns=rr.LineStrips2D.columns(
            strips=strips,
            colors=np.array(trail_colours, np.uint8),
            radii=np.full(len(strips), 0.004, np.float32),
        ).partition([per_step] * len(sampled)),
    )
    names = task.spec.input_names()
    for r in range(robots):
        rec.send_columns(
            f"{prefix}/energy/robot_{r}",
            indexes=index,
            columns=rr.Scalars.columns(scalars=energy[:, r]),
        )
        rec.send_columns(
            f"{prefix}/alive/robot_{r}",
            indexes=index,
            columns=rr.Scalars.columns(scalars=alive[:, r].astype(np.float64)),
        )
        rec.send_columns(
            f"{prefix}/charging/robot_{r}",
            indexes=step_index,
            columns=rr.Scalars.columns(scalars=charging[1:, r].astype(np.float64)),
        )
        for j, name in enumerate(task.spec.outputs):
            rec.send_columns(
                f"{prefix}/outputs/robot_{r}/{name}",
                indexes=step_index,
                columns=rr.Scalars.columns(scalars=trace.outputs[0, k, :, r, j].astype(np.float64)),
            )
        for j, name in enumerate(names):
            rec.send_columns(
                f"{prefix}/inputs/robot_{r}/{name}",
                indexes=step_index,
                columns=rr.Scalars.columns(scalars=trace.inputs[0, k, :, r, j].astype(np.float64)),
            )


def blueprint(rrb, trials: int, task: Task, params: SimParams):
    """One tab per trial: the arena beside energy, outputs and robot 0's inputs."""
    half = params.arena_half + 0.05
    tabs = []
    for k in range(trials):
        p = f"/trial_{k}"
        plots = [
            rrb.TimeSeriesView(origin=f"{p}/outputs", name="Outputs (left, right, stop)"),
            rrb.TimeSeriesView(origin=f"{p}/inputs/robot_0", name="Robot 0 inputs"),
        ]
        if task.energy:
            plots.insert(0, rrb.TimeSeriesView(origin=f"{p}/energy", name="Energy"))
            plots.insert(1, rrb.TimeSeriesView(origin=f"{p}/charging", name="Charging"))
        else:
            plots.insert(0, rrb.TimeSeriesView(origin=f"{p}/alive", name="Alive"))
        tabs.append(
            rrb.Horizontal(
                rrb.Spatial2DView(
                    origin=f"{p}/arena",
                    name=f"Trial {k}",
                    visual_bounds=rrb.VisualBounds2D(x_range=[-half, half], y_range=[-half, half]),
                ),
                rrb.Vertical(*plots),
                column_shares=[3, 2],
                name=f"Trial {k}",
            )
        )
    return rrb.Blueprint(rrb.Tabs(*tabs), collapse_panels=True)


def replay(
    genome: Genome,
    task: Task,
    params: SimParams,
    poses: npt.NDArray[np.float64],
    out: Path,
    *,
    arch: str = "cpu",
    title: str = "swarmtai replay",
    trial_mean: str = "harmonic",
) -> ReplaySummary:
    """Simulate ``genome`` in the trials ``poses`` (T, R, 3) and write the recording ``out``;
    its fitness combines the trials by ``trial_mean`` (a run's ``run.trial_mean``)."""
    import rerun as rr
    import rerun.blueprint as rrb

    from swarmtai.evaluation import evaluate
    from swarmtai.fileio import write_atomic
    from swarmtai.sim.taichi_sim import TaichiSimulator

    simulator = TaichiSimulator(task, params, arch=arch)
    ev = evaluate(task, simulator, [genome], poses, trace=True, trial_mean=trial_mean)
    trace = ev.result.trace
    assert trace is not None
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.parent / f".{out.name}.partial"
    rec = rr.RecordingStream("swarmtai-replay", recording_id=title)
    rec.save(str(tmp), default_blueprint=blueprint(rrb, poses.shape[0], task, params))
    rec.log(
        "description",
        rr.TextDocument(f"# {title}\n\nfitness {ev.fitness[0]:.4f}", media_type="text/markdown"),
        static=True,
    )
    for k in range(poses.shape[0]):
        log_trial(rec, rr, f"trial_{k}", trace, k, task, params)
    rec.flush()
    rec.disconnect()
    data = tmp.read_bytes()
    tmp.unlink()
    write_atomic(out, lambda fh: fh.write(data))
    return ReplaySummary(
        out, poses.shape[0], params.steps, ev.trial_fitness[0], float(ev.fitness[0])
    )


@dataclass(frozen=True)
class ReplayTarget:
    """What ``swarmtai replay`` re-simulates: a genome, the task and physics it ran under, a
    title for the recording and the trial combination of its fitness."""

    genome: Genome
    task: Task
    params: SimParams
    title: str
    trial_mean: str


def replay_target(
    target: Path,
    *,
    generation: int | None = None,
    best: bool = False,
    task_name: str | None = None,
    steps: int | None = None,
) -> ReplayTarget:
    """The genome of a run directory (generation ``generation``'s best, by default the
    generation whose best post-evaluated highest; ``best`` is that default said explicitly),
    under the run's task and physics, or of a genome file under ``task_name`` and the default
    physics; ``steps`` replaces the steps per trial. Anything that does not fit is one
    SwarmtaiError."""
    import dataclasses

    from swarmtai.config import Config
    from swarmtai.errors import SwarmtaiError
    from swarmtai.neat.genome_json import load_genome
    from swarmtai.runs.read import load_run
    from swarmtai.tasks import TASKS, check_genome, get_task

    if generation is not None and best:
        raise SwarmtaiError("give --generation G or --best, not both")
    if not target.exists():
        raise SwarmtaiError(f"{target} does not exist")
    if target.is_dir():
        run = load_run(target)
        if not run.records:
            raise SwarmtaiError(f"{target} has no finished generation")
        config = Config.from_dict(run.config)
        if task_name is not None and task_name != config.run.task:
            raise SwarmtaiError(f"{target} is a {config.run.task} run, not {task_name}")
        task, params = get_task(config.run.task, config.run.robots), config.sim
        if generation is None:
            generation = int(np.argmax(run.column("post_fitness")))
        genome = run.best_genome(generation)
        title = f"{config.preset or target.name} seed {config.run.seed}, generation {generation}"
        trial_mean = config.run.trial_mean
    else:
        if generation is not None or best:
            raise SwarmtaiError("--generation and --best need a run directory")
        if task_name is None:
            raise SwarmtaiError(f"a genome file needs --task {'|'.join(TASKS)}")
        task, params = get_task(task_name), SimParams()
        genome = load_genome(target)
        title = target.stem
        trial_mean = "harmonic"
    check_genome(task, genome, target)
    if steps is not None:
        params = dataclasses.replace(params, steps=steps)
    return ReplayTarget(genome, task, params, title, trial_mean)
