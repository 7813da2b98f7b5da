"""Live progress of a sweep: runs done, running and left, each running run's generation and best
so far, and an ETA (``swarmtai sweep`` and ``swarmtai reproduce`` print it on stderr).

The state is plain data, fed by the sweep's driver from what the runs report (a Ray actor
collects their generations); :meth:`SweepProgress.line` formats it, so it can be tested without
Ray or a clock.
"""

from __future__ import annotations

from dataclasses import dataclass, field


def duration(seconds: float) -> str:
    """``1h05m``, ``4m07s``."""
    seconds = round(max(seconds, 0.0))
    hours, rest = divmod(seconds, 3600)
    minutes, secs = divmod(rest, 60)
    return f"{hours}h{minutes:02d}m" if hours else f"{minutes}m{secs:02d}s"


@dataclass
class RunProgress:
    """One run as last reported: its latest finished generation (-1 before any) and best so
    far, out of ``generations``."""

    name: str
    generations: int
    generation: int = -1
    best_so_far: float | None = None
    first: int | None = None
    """The first generation this sweep computed (later than 0 for a resumed run)."""
    timed_seconds: float = 0.0
    timed: int = 0
    """Seconds and number of the generations this sweep computed after the first (whose time
    holds Ray's start and the kernels' compilation), as the run measured them."""


@dataclass
class SweepProgress:
    """What the sweep knows: every run's progress, which are done, and when it began."""

    runs: dict[str, RunProgress]
    began: float
    done: set[str] = field(default_factory=set)
    seconds_per_generation: float | None = None
    """The mean time of one run's generation as stored by earlier sweeps, or failing that
    estimated from the configurations (None: neither); the ETA uses it until this sweep has
    timed WARMUP generations per slot, and weighs it in after."""
    slots: int = 1
    """How many runs compute at once."""
    startup: float = 0.0
    """What a run spends before its first generation (imports, the kernels' compilation),
    added for every run not started yet."""

    WARMUP = 5

    @classmethod
    def start(
        cls,
        names_and_budgets: list[tuple[str, int]],
        now: float,
        *,
        seconds_per_generation: float | None = None,
        slots: int = 1,
        startup: float = 0.0,
    ) -> SweepProgress:
        runs = {n: RunProgress(n, g) for n, g in names_and_budgets}
        return cls(
            runs, now, seconds_per_generation=seconds_per_generation, slots=slots, startup=startup
        )

    def report(
        self,
        name: str,
        generation: int,
        best_so_far: float | None,
        first: int | None = None,
        timed: tuple[float, int] = (0.0, 0),
    ) -> None:
        """A run finished ``generation``, having started this sweep at ``first`` (default: the
        first generation it reported), and timed ``timed`` = (seconds, generations) of the
        later ones. Reports may arrive late or twice: the latest wins."""
        run = self.runs[name]
        if run.first is None:
            run.first = generation if first is None else first
        if generation >= run.generation:
            run.generation, run.best_so_far = generation, best_so_far
            if timed[1] >= run.timed:
                run.timed_seconds, run.timed = float(timed[0]), int(timed[1])

    def finish(self, name: str, generation: int, best_so_far: float | None) -> None:
        """A run is complete (or was already: then it computed nothing in this sweep)."""
        run = self.runs[name]
        if generation >= run.generation:
            run.generation, run.best_so_far = generation, best_so_far
        self.done.add(name)

    @property
    def running(self) -> list[RunProgress]:
        return [r for n, r in self.runs.items() if n not in self.done and r.first is not None]

    def eta(self, now: float) -> float | None:
        """Seconds left: 0 when nothing is left, else the generations left x the time of one
        run's generation / the runs that can compute at once (``slots``, or fewer when fewer
        runs are left). The time of a generation is the runs' own (each run's first generation
        in this sweep left out: Ray's start and the kernels' compilation would weigh on it as
        they did on a rate taken from the clock) from WARMUP of them per slot on, averaged
        with the stored (or estimated) one, which counts as WARMUP x slots generations; before
        that the stored or estimated one; None when there is none of them. Every run not
        started yet adds its ``startup``."""
        left = sum(r.generations - 1 - r.generation for r in self.runs.values())
        if left <= 0:
            return 0.0
        seconds = sum(r.timed_seconds for r in self.runs.values())
        timed = sum(r.timed for r in self.runs.values())
        prior, weight = self.seconds_per_generation, self.WARMUP * self.slots
        if prior is not None and timed < weight:
            each = prior
        elif prior is not None:
            each = (seconds + prior * weight) / (timed + weight)
        elif timed:
            each = seconds / timed
        else:
            return None
        unfinished = sum(r.generation < r.generations - 1 for r in self.runs.values())
        waiting = sum(
            r.first is None and n not in self.done and r.generation < r.generations - 1
            for n, r in self.runs.items()
        )
        return (left * each + waiting * self.startup) / max(1, min(self.slots, unfinished))

    def line(self, now: float) -> str:
        """``sweep 12m30s: 3 done, 2 running, 13 left | sharing-fit-s3 gen 45/199 best 0.2130 |
        ... | ETA 25m10s`` (generations counted from 0, as the run files number them)."""
        running = self.running
        left = len(self.runs) - len(self.done) - len(running)
        parts = [
            f"sweep {duration(now - self.began)}: {len(self.done)} done, "
            f"{len(running)} running, {left} left"
        ]
        for r in running:
            best = "-" if r.best_so_far is None else f"{r.best_so_far:.4f}"
            parts.append(f"{r.name} gen {r.generation}/{r.generations - 1} best {best}")
        eta = self.eta(now)
        parts.append("ETA " + ("-" if eta is None else duration(eta)))
        return " | ".join(parts)
