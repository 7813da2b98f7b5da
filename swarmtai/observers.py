"""Observers of the evolution loop: the rerun recording and the progress line.

Both are optional: the loop (``swarmtai.evolve``) never imports rerun, and runs the same with
no observer at all.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any, TextIO

import numpy as np
import numpy.typing as npt

from swarmtai.behaviours import BEHAVIOURS
from swarmtai.evolve import GenerationData, RunInfo, Summary
from swarmtai.palette import ROBOT_COLOURS
from swarmtai.progress import duration
from swarmtai.runs.layout import RECORDING
from swarmtai.tasks import get_task


def projection(dimension: int) -> npt.NDArray[np.float64]:
    """The fixed (D, 2) map of a D-dimensional behaviour onto the plane used in the recording.

    Two dimensions are shown as they are. For more, the first axis is the mean of the first half
    of the vector and the second the mean of the second half: for b_cm and b_cl that is the
    early and the late part of the trial, for b_cmcl mean b_cm and mean b_cl, for b_extra
    (survivors + energy)/2 and (speed + distance)/2. It never depends on the data, so points of
    different generations and runs are comparable.
    """
    if dimension <= 2:
        return np.eye(dimension, 2)
    half = dimension // 2
    out = np.zeros((dimension, 2))
    out[:half, 0] = 1.0 / half
    out[half:, 1] = 1.0 / (dimension - half)
    return out


class RerunObserver:
    """Writes ``run.rrd``: fitness curves, archive size and species on a ``generation``
    timeline, the population's behaviours as points, and the best genome's trajectories."""

    wants_trajectories = True

    def __init__(self, run_dir: Path) -> None:
        import rerun as rr
        import rerun.blueprint as rrb

        self.rr = rr
        self.path = run_dir / RECORDING
        self.rec = rr.RecordingStream("swarmtai", recording_id=f"run-{run_dir.resolve().name}")
        self.started = False
        self.blueprint = rrb.Blueprint(
            rrb.Horizontal(
                rrb.Vertical(
                    rrb.TimeSeriesView(origin="/fitness", name="Fitness"),
                    rrb.TimeSeriesView(origin="/search", name="Archive and species"),
                ),
                rrb.Vertical(
                    rrb.Spatial2DView(origin="/behaviour", name="Behaviours (population)"),
                    rrb.Spatial2DView(origin="/trajectories", name="Best genome, one trial"),
                ),
            ),
            collapse_panels=True,
        )

    def start(self, info: RunInfo) -> None:
        """Open run.rrd only now, after a resume has been validated, and log the history
        (trajectories included, re-simulated by the loop)."""
        rr, rec = self.rr, self.rec
        rec.save(str(self.path), default_blueprint=self.blueprint)
        self.started = True
        rec.log("fitness/best", rr.SeriesLines(names="best (population)"), static=True)
        rec.log("fitness/mean", rr.SeriesLines(names="mean (population)"), static=True)
        rec.log("fitness/post", rr.SeriesLines(names="post-evaluated best"), static=True)
        rec.log("fitness/best_so_far", rr.SeriesLines(names="best so far"), static=True)
        rec.log("fitness/mc", rr.SeriesLines(names="minimal criterion"), static=True)
        rec.log("search/archive_size", rr.SeriesLines(names="archive size"), static=True)
        rec.log("search/species", rr.SeriesLines(names="species"), static=True)
        rec.log("search/cells", rr.SeriesLines(names="grid cells filled"), static=True)
        cfg = info.config
        rec.log(
            "description",
            rr.TextDocument(
                f"# {cfg.preset or 'run'}\n\n{cfg.description}\n\n"
                f"task {cfg.run.task}, mode {cfg.search.mode}, behaviour b_{cfg.search.behaviour}, "
                f"seed {cfg.run.seed}",
                media_type="text/markdown",
            ),
            static=True,
        )
        half = cfg.sim.arena_half
        walls = [[-half, -half], [half, -half], [half, half], [-half, half], [-half, -half]]
        rec.log(
            "trajectories/arena", rr.LineStrips2D([walls], colors=[[120, 120, 120]]), static=True
        )
        if get_task(cfg.run.task).energy:  # the station
            rec.log(
                "trajectories/station",
                rr.Points2D([[0.0, 0.0]], radii=[cfg.sim.station_radius], colors=[[250, 200, 0]]),
                static=True,
            )
        self.behaviour = cfg.search.behaviour
        self.measure = BEHAVIOURS[self.behaviour]
        for data in info.history:
            self.generation(data)

    def generation(self, data: GenerationData) -> None:
        rr, rec, r = self.rr, self.rec, data.record
        rec.set_time("generation", sequence=int(r["generation"]))
        for key, entity in (
            ("best_fitness", "fitness/best"),
            ("mean_fitness", "fitness/mean"),
            ("post_fitness", "fitness/post"),
            ("best_so_far", "fitness/best_so_far"),
            ("mc", "fitness/mc"),
            ("rho", "search/rho"),
            ("archive_size", "search/archive_size"),
            ("species", "search/species"),
            ("cells", "search/cells"),
        ):
            if r.get(key) is not None:
                rec.log(entity, rr.Scalars(float(r[key])))
        points = self.measure.points(data.behaviours[self.behaviour])
        if points is not None:  # sparse counts have no points to draw
            flat = points @ projection(points.shape[1])
            fitness = data.fitness
            span = float(fitness.max() - fitness.min()) or 1.0
            shade = ((fitness - fitness.min()) / span * 200 + 55).astype(np.uint8)
            colours = np.stack([shade, 80 * np.ones_like(shade), 255 - shade], axis=-1)
            rec.log("behaviour/population", rr.Points2D(flat, colors=colours, radii=0.005))
        if data.trajectory is not None:
            strips = [data.trajectory[:, i, :2] for i in range(data.trajectory.shape[1])]
            n = len(strips)
            colours = ROBOT_COLOURS[np.arange(n) % len(ROBOT_COLOURS)]
            rec.log("trajectories/paths", rr.LineStrips2D(strips, colors=colours, radii=0.004))
            rec.log(
                "trajectories/robots",
                rr.Points2D(data.trajectory[-1, :, :2], radii=0.04, colors=colours),
            )

    def finish(self, summary: Summary) -> None:
        pass

    def close(self) -> None:
        """Flush what was logged into run.rrd and close it (a stopped run's recording keeps
        its generations; a resume rebuilds it from the run's files)."""
        if self.started:
            self.rec.flush()
            self.rec.disconnect()
            self.started = False


class ProgressObserver:
    """One status line per generation on stderr (rewritten in place on a terminal) with the
    best and post-evaluated fitness, archive size and an ETA. Generations are counted from 0,
    as the run's files and ``--generation`` number them: ``gen 12/399`` is the 13th of 400."""

    wants_trajectories = False

    def __init__(self, stream: TextIO | None = None) -> None:
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()

    def start(self, info: RunInfo) -> None:
        self.total = info.config.run.generations
        self.first = info.start_generation
        self.began = time.perf_counter()
        if info.start_generation:
            self._line(f"resuming {info.run_dir} at generation {info.start_generation}", end="\n")
        self._line(self.first_line(info))

    @staticmethod
    def first_line(info: RunInfo) -> str:
        """What the first generation does while nothing else is printed: the simulator
        compiles (a few seconds on a CPU), then the population is evaluated, with the
        configuration's rough time per generation on one core."""
        from swarmtai.resources import generation_seconds

        c = info.config
        each = generation_seconds(c)
        per = "under a second" if each < 1 else f"about {duration(each)}"
        return (
            f"gen {info.start_generation}/{c.run.generations - 1}: compiling the simulator, then "
            f"{c.neat.population} genomes x {c.run.trials} trials x {c.sim.steps} steps "
            f"({per} a generation on one core, once compiled)"
        )

    def generation(self, data: GenerationData) -> None:
        r = data.record
        g = int(r["generation"])
        done = g + 1 - self.first
        left = self.total - g - 1
        eta = (time.perf_counter() - self.began) / done * left
        mc = f" mc {r['mc']:.4f}" if r.get("mc") is not None else ""
        grid = f"  cells {r['cells']}" if r.get("cells") is not None else ""  # a grid's elites
        species = f"  species {r['species']}" if r.get("species") is not None else ""
        self._line(
            f"gen {g}/{self.total - 1}  best {r['best_fitness']:.4f}  post {r['post_fitness']:.4f}"
            f"  best-so-far {r['best_so_far']:.4f}{mc}  archive {r['archive_size']}{grid}"
            f"{species}  ETA {duration(eta)}"
        )

    def finish(self, summary: Summary) -> None:
        if self.tty:
            self.stream.write("\n")
        self.stream.flush()

    def close(self) -> None:
        pass

    def _line(self, text: str, end: str | None = None) -> None:
        if self.tty and end is None:
            self.stream.write("\r\x1b[K" + text)
        else:
            self.stream.write(text + (end or "\n"))
        self.stream.flush()


def make_observers(config: Any, run_dir: Path, *, progress: bool = True) -> list[Any]:
    """The observers a run asks for; without rerun-sdk installed the recording is skipped with
    a note on stderr."""
    observers: list[Any] = []
    if config.log.rerun:
        try:
            observers.append(RerunObserver(run_dir))
        except ImportError:
            print("note: rerun-sdk is not installed; no run.rrd is written", file=sys.stderr)
    if progress and config.log.progress:
        observers.append(ProgressObserver())
    return observers
