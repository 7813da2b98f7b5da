"""``swarmtai reproduce``: the paper's study from one command, with its numbers beside ours.

A study is a set of presets x seeds at given sizes. ``reproduce`` runs it through the sweep
(resumably: a second call skips the finished runs and continues the others) into
``OUT/runs/``, then writes ``OUT/report/``: the figures and tables of ``swarmtai report`` and
``paper-comparison.md``, every number and claim of the paper (``analysis/paper.toml``) checked
against the runs (:mod:`swarmtai.analysis.comparison`). docs/reproduction.md describes both
studies and how the comparison reads.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

from swarmtai.errors import SwarmtaiError
from swarmtai.text import plural

if TYPE_CHECKING:
    from swarmtai.sweep import Resources

PAPER_PRESETS = (
    "aggregation-fit",
    "aggregation-random",
    "aggregation-ns-cm",
    "aggregation-ns-cl",
    "aggregation-ns-cmcl",
    "sharing-fit",
    "sharing-random",
    "sharing-ns",
    "sharing-ns-extra",
    "sharing-pmcns",
    "sharing-pmcns-extra",
    "sharing-scalarization",
    "sharing-scalarization-extra",
)
"""The paper's 13 configurations (§3.2, §4.2, §5.3)."""


@dataclass(frozen=True)
class Study:
    """Presets x seeds 0..seeds-1, each with the presets' values changed by ``overrides``
    (``section.key=value``, as ``--set``)."""

    name: str
    description: str
    presets: tuple[str, ...]
    seeds: int
    overrides: tuple[str, ...] = ()
    summary: str = ""
    """One line for ``reproduce --help``."""
    claims: str = "paper"
    """The claims file it is checked against: ``paper`` (the paper's numbers and claims,
    ``analysis/paper.toml``) or ``extensions`` (``analysis/extensions.toml``); the comparison is
    written to ``report/<claims>-comparison.md``."""
    stages: tuple[tuple[tuple[str, ...], int], ...] = ()
    """Groups of presets, each with its own seed count, run one group after the other (each
    seed-major); empty: ``presets`` x ``seeds``."""

    def plan(self) -> list[tuple[str, int]]:
        """The study's runs as (preset, seed), in the order the sweep starts them."""
        stages = self.stages or ((self.presets, self.seeds),)
        return [(p, s) for presets, seeds in stages for s in range(seeds) for p in presets]


QUICK_SIZE = (
    "run.generations=100",
    "neat.population=100",
    "run.trials=5",
    "run.post_trials=50",
)
"""The quick study's size per run; docs/reproduction.md shows how it was chosen (the power of
20 runs against 20 and the measured cost per generation)."""

EXTENSION_PRESETS = (
    "aggregation-ns-cmcl",
    "aggregation-ns-state-count",
    "aggregation-ns-average-state",
    "sharing-ns",
    "sharing-ns-state-count",
    "sharing-ns-average-state",
    "sharing-ns-extra",
    "sharing-ns-extra-scaled",
    "sharing-scalarization",
    "sharing-scalarization-linear",
    "sharing-scalarization-adaptive",
)
"""The extension study's configurations (docs/extensions.md)."""
VARIANT_PRESETS = (
    "sharing-mcns",
    "sharing-nsga-novelty",
    "sharing-nslc",
    "aggregation-nslc",
    "sharing-map-elites",
    "aggregation-map-elites",
)
"""The presets of the novelty-search variants the paper names but does not run (§2.2) and of
the quality-diversity methods that followed (docs/variants.md)."""
EXTENSION_SIZE = (
    "run.generations=60",
    "neat.population=100",
    "run.trials=5",
    "run.post_trials=20",
)
"""The extension study's size per run: 11 configurations x 8 seeds in about 1.5 hours on a
2-core CPU (docs/extensions.md)."""

VARIANT_STUDY = (
    "sharing-fit",
    "sharing-ns",
    "sharing-pmcns",
    "sharing-mcns",
    "sharing-nsga-novelty",
    "sharing-nslc",
    "sharing-map-elites",
)
"""The variants study's configurations: the paper's Fit, NS-simple and PMCNS beside the
variants it names and the quality-diversity methods (docs/variants.md)."""

STUDIES = {
    "paper": Study(
        "paper",
        "the paper's study: its 13 configurations x 30 seeds at full size (population 200, "
        "10 trials, 100 post-evaluation trials, 250 aggregation and 400 sharing generations)",
        PAPER_PRESETS,
        30,
        summary="the 13 configurations x 30 seeds at full size",
    ),
    "quick": Study(
        "quick",
        "the paper's central contrast -- novelty search (NS-simple) against fitness-based "
        "NEAT (Fit) on resource sharing -- sized to be able to answer within an hour on a "
        "2-core CPU (20 minutes measured): 20 seeds each, 100 generations, population 100, "
        "5 trials, 50 post-evaluation trials (trials keep the paper's 2500 steps)",
        ("sharing-fit", "sharing-ns"),
        20,
        QUICK_SIZE,
        summary="NS-simple vs Fit on sharing, 20 seeds, about 20 minutes on 2 cores",
    ),
    "medium": Study(
        "medium",
        "the paper's other contrasts at the quick study's size per run: PMCNS and linear "
        "scalarization against Fit on sharing, and novelty search (NS-cmcl) against Fit on "
        "aggregation; 10 seeds each, 200 generations, population 100, 5 trials, 50 "
        "post-evaluation trials (about 3 hours on a 2-core CPU)",
        (
            "sharing-fit",
            "sharing-pmcns",
            "sharing-scalarization",
            "aggregation-fit",
            "aggregation-ns-cmcl",
        ),
        10,
        ("run.generations=200", *QUICK_SIZE[1:]),
        summary="PMCNS, scalarization and the aggregation contrast at that size",
    ),
    "paper-size": Study(
        "paper-size",
        "the central contrasts at the paper's full size (population 200, 10 trials, 100 "
        "post-evaluation trials): first Fit against NS-simple on sharing, 10 seeds each, 400 "
        "generations; then Fit against NS-cmcl on aggregation, 5 seeds each, 250 generations "
        "(about 16 core-hours, measured on a 2-core CPU)",
        ("sharing-fit", "sharing-ns", "aggregation-fit", "aggregation-ns-cmcl"),
        10,
        summary="the central contrasts at full size: 10 + 10 sharing, then 5 + 5 aggregation",
        stages=(
            (("sharing-fit", "sharing-ns"), 10),
            (("aggregation-fit", "aggregation-ns-cmcl"), 5),
        ),
    ),
    "station": Study(
        "station",
        "the charging station's upper-end calibration (docs/model.md, \"Calibrating the "
        "station\"): Fit against NS-simple on sharing at the paper's size, 2 seeds each, 250 "
        "generations, once per candidate setting given with --set (sim.charge_distance, "
        "sim.charge_delay)",
        ("sharing-fit", "sharing-ns"),
        2,
        ("run.generations=250",),
        summary="the station's calibration: Fit vs NS-simple at full size, 2 seeds, 250 "
        "generations, per setting given with --set",
    ),
    "extensions": Study(
        "extensions",
        "beyond the paper (its §6.1): the generic behaviour measures (combined state count, "
        "sampled average state; Gomes & Christensen, GECCO 2013) against the task-specific "
        "b_cmcl and b_simple on both tasks, b_extra against b_extra scaled, and constant "
        "against linear and adaptive scalarization on sharing; 8 seeds each, 60 generations, "
        "population 100, 5 trials of the paper's 2500 steps, 20 post-evaluation trials",
        EXTENSION_PRESETS,
        8,
        EXTENSION_SIZE,
        summary="the generic measures, b_extra scaled and dynamic rho, 8 seeds each",
        claims="extensions",
    ),
    "variants": Study(
        "variants",
        "the novelty-search variants the paper names in §2.2 (MCNS, novelty-based "
        "multiobjectivisation) and the quality-diversity methods that followed (NSLC, "
        "MAP-Elites) against Fit, NS-simple and PMCNS on resource sharing, with QD-score and "
        "coverage for every method; 10 seeds each, 60 generations, population 100, 5 trials "
        "of the paper's 2500 steps, 20 post-evaluation trials",
        VARIANT_STUDY,
        10,
        EXTENSION_SIZE,
        summary="MCNS, multiobjectivisation, NSLC and MAP-Elites beside Fit, NS and PMCNS",
        claims="variants",
    ),
}

CLAIMS_FILES = ("paper", "extensions", "variants")


def select(
    study: str,
    seeds: int | None = None,
    presets: Sequence[str] = (),
    overrides: Sequence[str] = (),
) -> Study:
    """A study by name, with its seed count or presets replaced when given (either makes it
    one group: every preset with seeds 0..seeds-1, the study's largest count by default), and
    ``overrides`` (``section.key=value``) applied after its own."""
    if study not in STUDIES:
        raise SwarmtaiError(f"unknown study '{study}' (known: {', '.join(STUDIES)})")
    chosen = STUDIES[study]
    if overrides:
        chosen = replace(chosen, overrides=(*chosen.overrides, *overrides))
    if seeds is None and not presets:
        return chosen
    return replace(
        chosen,
        presets=tuple(presets) or chosen.presets,
        seeds=chosen.seeds if seeds is None else seeds,
        stages=(),
    )


def what_was_run(study: Study, runs_dir: Path, command: str) -> list[str]:
    """The comparison's opening: the command, the study, and per preset the sizes read back from
    the runs themselves, with the unfinished runs named."""
    from swarmtai.analysis.collection import method_label
    from swarmtai.runs.layout import CONFIG
    from swarmtai.runs.read import load_run

    lines = [
        f"Command: `{command}`",
        "",
        f"Study `{study.name}`: {study.description}.",
        "",
        "| preset | method | runs (finished) | seeds | generations | population | trials | "
        "post-evaluation trials | steps per trial |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    unfinished: list[str] = []
    seconds = 0.0
    for preset in study.presets:
        runs = [
            load_run(p.parent)
            for p in sorted(runs_dir.glob(f"{preset}-s*/{CONFIG}"))
            if p.parent.name[len(preset) + 2 :].isdigit()
        ]
        if not runs:
            lines.append(f"| {preset} | | 0 | | | | | | |")
            continue
        config = runs[0].config
        done = [r for r in runs if r.finished]
        unfinished += [
            f"{r.path.name} ({r.generations} of {r.config['run']['generations']})"
            for r in runs
            if not r.finished
        ]
        seconds += sum(float(x["seconds"]["total"]) for r in runs for x in r.records)
        seeds = sorted(int(r.config["run"]["seed"]) for r in runs)
        lines.append(
            f"| {preset} | {method_label(config)} | {len(runs)} ({len(done)}) | "
            f"{_ranges(seeds)} | {config['run']['generations']} | "
            f"{config['neat']['population']} | {config['run']['trials']} | "
            f"{config['run']['post_trials']} | {config['sim']['steps']} |"
        )
    lines.append("")
    if unfinished:
        lines.append(
            "Unfinished runs, left out of the comparison and the report's curves: "
            + ", ".join(unfinished)
            + "."
        )
    else:
        lines.append("Every run finished.")
    lines.append(
        f"Compute: {seconds / 3600:.2f} h of run time (the sum of every generation's time in "
        "every run; runs share the machine's cores)."
    )
    return lines


def _ranges(values: Sequence[int]) -> str:
    """``0-4, 7``."""
    out: list[str] = []
    for v in values:
        if out and v == int(out[-1].split("-")[-1]) + 1:
            out[-1] = f"{out[-1].split('-')[0]}-{v}"
        else:
            out.append(str(v))
    return ", ".join(out)


def reproduce(
    study: Study,
    out: Path,
    *,
    command: str,
    resources: Resources | None = None,
    progress_stream: TextIO | None = None,
    progress_every: float = 30.0,
    compact: bool = False,
    report_only: bool = False,
) -> dict[str, Any]:
    """Run (or continue) ``study`` into ``out/runs`` and write ``out/report``; return the sweep's
    rows, the files written and the verdict counts. With ``compact`` every run is packed
    (:mod:`swarmtai.runs.compact`) as soon as it finishes, and the rest when the sweep ends or is
    stopped: a study folder small enough to commit, which the same call continues anywhere; a
    machine lost mid-study costs at most its runs in progress. With ``report_only`` nothing is
    run: the report and the comparison are written from the runs as they stand (the unfinished
    ones named and left out)."""
    from swarmtai.analysis.collection import RunSet, load_tasks
    from swarmtai.analysis.comparison import (
        compare,
        comparison_markdown,
        table_notes,
        verdict_counts,
    )
    from swarmtai.analysis.paper import PAPER, load_paper
    from swarmtai.analysis.report import check_report_dir, write_report
    from swarmtai.fileio import check_out_path, write_text_atomic
    from swarmtai.sweep import Resources, sweep

    paper = load_paper(PAPER.with_name(f"{study.claims}.toml"))  # found broken before the runs
    check_out_path(out)
    if out.is_dir():
        foreign = sorted(p.name for p in out.iterdir() if p.name not in ("runs", "report"))
        if foreign:
            raise SwarmtaiError(
                f"{out} holds files that are not a reproduction's ({', '.join(foreign[:3])}"
                f"{', ...' if len(foreign) > 3 else ''}); give reproduce a new or empty folder, "
                "or one it wrote before"
            )
    runs_dir, report_dir = out / "runs", out / "report"
    check_report_dir(report_dir)  # a folder of the user's is refused before anything runs
    rows: list[dict[str, Any]] = []
    if report_only:
        if not runs_dir.is_dir():
            raise SwarmtaiError(f"{runs_dir} does not exist: nothing to report yet")
    else:
        try:
            rows = sweep(
                study.presets,
                list(range(study.seeds)),
                runs_dir,
                order=study.plan(),
                overrides=study.overrides,
                resources=resources or Resources(),
                progress_stream=progress_stream,
                progress_every=progress_every,
                on_ended=(lambda run: pack_ended(run, progress_stream)) if compact else None,
            )
        finally:  # stopped too: what the stop kept is packed
            if compact and runs_dir.is_dir():
                packed = pack_study(runs_dir)
                if progress_stream is not None and packed:
                    progress_stream.write(f"packed {plural(packed, 'run')} in {runs_dir}\n")
                    progress_stream.flush()
    loaded = load_tasks(runs_dir)  # read once, for the report and the comparison
    written = write_report(runs_dir, report_dir, loaded=loaded)
    checks = compare(paper, {t: r for t, r in loaded.items() if isinstance(r, RunSet)})
    title = "Our study beside the paper" if study.claims == "paper" else "Beyond the paper"
    text = comparison_markdown(
        checks, what_was_run(study, runs_dir, command), table_notes(paper), title=title
    )
    path = report_dir / f"{study.claims}-comparison.md"
    write_text_atomic(path, text)
    everything = [c for group in checks.values() for c in group]
    return {
        "rows": rows,
        "written": [str(p) for p in [*written, path]],
        "verdicts": {k: verdict_counts(v) for k, v in checks.items()},
        "all": verdict_counts(everything),
    }


def pack_ended(run: Path, stream: TextIO | None) -> None:
    """Pack a run the moment its sweep worker returns, so that a finished run is in its
    committable form even if the study is then cut off without a chance to pack (a machine
    shut down, a session's end). A run that cannot be packed now is left loose and named: the
    study's closing :func:`pack_study` tries it again."""
    from swarmtai.runs.compact import pack_run
    from swarmtai.runs.packed import is_packed

    try:
        if not is_packed(run):
            pack_run(run, wait=30.0)
    except SwarmtaiError as exc:
        if stream is not None:
            stream.write(f"{run.name} left unpacked for now: {exc}\n")
            stream.flush()


def pack_study(runs_dir: Path) -> int:
    """Pack every run of a study's ``runs/`` folder that is not packed yet (a stopped sweep's
    workers may hold a run's lock for a moment: :func:`swarmtai.runs.compact.pack_run` waits for
    it); return how many were packed now."""
    from swarmtai.runs.compact import pack_run, run_dirs_below
    from swarmtai.runs.packed import is_packed

    try:
        runs = run_dirs_below(runs_dir)
    except SwarmtaiError:  # no run yet
        return 0
    count = 0
    for run in runs:
        if not is_packed(run) and pack_run(run, wait=30.0):
            count += 1
    return count
