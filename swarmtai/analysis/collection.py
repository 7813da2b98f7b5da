"""Folders of runs grouped by method."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from swarmtai.errors import SwarmtaiError
from swarmtai.runs.layout import CONFIG
from swarmtai.runs.read import Run, load_run, read_config_file
from swarmtai.search.strategies import STRATEGIES


def method_label(config: Mapping[str, Any]) -> str:
    """The paper's method names: the strategy's label (Fit, Random, NS, PMCNS, Scal), for a
    novelty-based one its behaviour (NS-cmcl), and for the extensions (docs/extensions.md) the
    behaviour's weighting (``-weighted``, ``-scaled``) and what the strategy adds of its options
    (a rho schedule other than the constant one: ``Scal-simple-linear``)."""
    search = config["search"]
    mode = search["mode"]
    strategy = STRATEGIES.get(mode)
    label = mode if strategy is None else strategy.label
    if strategy is not None and strategy.uses_behaviour:
        label += f"-{search['behaviour']}"
        if search.get("behaviour_weights"):
            label += "-weighted"
        if search.get("behaviour_scaling", "none") != "none":
            label += "-scaled"
    if strategy is not None:
        label += strategy.label_suffix(search)
    return label


@dataclass
class RunSet:
    """Runs of one task grouped by method label, each group in path order; ``left_out`` holds
    the unfinished runs that were not grouped."""

    groups: dict[str, list[Run]] = field(default_factory=dict)
    left_out: list[Run] = field(default_factory=list)

    def __getitem__(self, method: str) -> list[Run]:
        return self.groups[method]

    def __iter__(self) -> Iterator[str]:
        return iter(self.groups)

    def __len__(self) -> int:
        return len(self.groups)

    @property
    def methods(self) -> list[str]:
        return list(self.groups)

    def items(self) -> Iterator[tuple[str, list[Run]]]:
        return iter(self.groups.items())

    def __repr__(self) -> str:
        """One line: the runs per method and the unfinished ones left out."""
        methods = ", ".join(f"{m} {len(rs)}" for m, rs in self.groups.items()) or "no runs"
        left = f"; {len(self.left_out)} unfinished left out" if self.left_out else ""
        return f"RunSet({methods}{left})"

    def _repr_html_(self) -> str:
        """A notebook shows the set as a table: method, runs, seeds, generations."""
        import html

        rows = ["<tr><th>method</th><th>runs</th><th>seeds</th><th>generations</th></tr>"]
        for method, members in self.groups.items():
            seeds = ", ".join(str(r.config["run"]["seed"]) for r in members)
            gens = sorted({r.generations for r in members})
            rows.append(
                f"<tr><td>{html.escape(method)}</td><td>{len(members)}</td>"
                f"<td>{html.escape(seeds)}</td><td>{', '.join(map(str, gens))}</td></tr>"
            )
        if self.left_out:
            names = ", ".join(r.path.name for r in self.left_out)
            rows.append(f"<tr><td colspan=4>unfinished, left out: {html.escape(names)}</td></tr>")
        return "<table>" + "".join(rows) + "</table>"

    def listing(self) -> str:
        """Every run as a Markdown table: method, folder, seed and generations, the unfinished
        runs (left out of the figures and tests) marked as such, last."""
        rows = ["| method | run | seed | generations | |", "|---|---|---|---|---|"]
        for method, members in self.groups.items():
            for run in members:
                rows.append(
                    f"| {method} | {run.path.name} | {run.config['run']['seed']} | "
                    f"{run.generations} | |"
                )
        for run in self.left_out:
            rows.append(
                f"| {method_label(run.config)} | {run.path.name} | {run.config['run']['seed']} | "
                f"{run.generations} of {run.config['run']['generations']} | **unfinished: left "
                "out** |"
            )
        return "\n".join(rows)

    @property
    def task(self) -> str:
        tasks = {r.config["run"]["task"] for runs in self.groups.values() for r in runs}
        if len(tasks) != 1:
            raise SwarmtaiError(f"runs of several tasks mixed: {', '.join(sorted(tasks))}")
        return tasks.pop()


class NoFinishedRunsError(SwarmtaiError):
    """A folder whose runs of a task are all unfinished (or empty): nothing to analyse yet,
    which is no fault of the files."""


def tasks_under(folder: str | Path) -> list[str]:
    """The tasks of the runs below ``folder`` (any depth), sorted."""
    root = Path(folder)
    if not root.is_dir():
        raise SwarmtaiError(f"{root} is not a folder of runs")
    return sorted({read_config_file(c.parent)["run"]["task"] for c in root.rglob(CONFIG)})


def load_runs(folder: str | Path, *, task: str | None = None, unfinished: bool = False) -> RunSet:
    """Every run directory of one task below ``folder`` (any depth), grouped by
    :func:`method_label`.

    ``task`` picks the task; it may be left out only when the folder holds runs of a single
    task (the same method name, e.g. Fit, means different things in the two tasks). Unfinished
    runs -- fewer generations than their ``run.generations`` -- are left out (and listed in
    ``left_out``) unless ``unfinished=True``, so that a method's curves do not jump where a
    run stops. Runs with no finished generation are skipped.
    """
    root = Path(folder)
    if task is None:
        found = tasks_under(root)
        if len(found) > 1:
            raise SwarmtaiError(
                f"{root} holds runs of several tasks ({', '.join(found)}); pass "
                + " or ".join(f"task={name!r}" for name in found)
            )
    elif not root.is_dir():
        raise SwarmtaiError(f"{root} is not a folder of runs")
    groups: dict[str, list[Run]] = {}
    left_out: list[Run] = []
    for config_file in sorted(root.rglob(CONFIG)):
        run = load_run(config_file.parent)
        if not run.records or (task is not None and run.config["run"]["task"] != task):
            continue
        if not run.finished and not unfinished:
            left_out.append(run)
            continue
        groups.setdefault(method_label(run.config), []).append(run)
    if not groups:
        which = f"{task} runs" if task else "runs"
        raise NoFinishedRunsError(f"no finished {which} found under {root}")
    _check_comparable([r for members in groups.values() for r in members])
    return RunSet(dict(sorted(groups.items())), left_out)


def _check_comparable(runs: list[Run]) -> None:
    """Runs of one task are compared only if their trials are alike: same steps, sampling and
    swarm size (otherwise their behaviour vectors differ in meaning or length)."""
    first: dict[str, tuple[Any, ...]] = {}
    where: dict[str, Path] = {}
    for run in runs:
        task = run.config["run"]["task"]
        key = (
            run.config["sim"]["steps"],
            run.config["sim"]["sample_every"],
            run.config["run"].get("robots", 0),
        )
        if task not in first:
            first[task], where[task] = key, run.path
        elif key != first[task]:
            raise SwarmtaiError(
                f"runs that cannot be compared: {where[task]} and {run.path} differ in "
                "trial length, sampling or swarm size; analyse them separately"
            )


def load_tasks(
    folder: str | Path, *, unfinished: bool = False
) -> dict[str, RunSet | SwarmtaiError]:
    """Every task below ``folder``: its :func:`load_runs` result, or the error saying why there
    is nothing to analyse (e.g. no finished run)."""
    out: dict[str, RunSet | SwarmtaiError] = {}
    for task in tasks_under(folder):
        try:
            out[task] = load_runs(folder, task=task, unfinished=unfinished)
        except SwarmtaiError as exc:
            out[task] = exc
    return out
