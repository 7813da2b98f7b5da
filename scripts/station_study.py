"""The station's upper-end calibration: paper-size sharing runs per candidate setting.

Neither the paper nor the original code gives the charging distance or the charging delay. The
lower end of their calibration is the share of random genomes with a survivor
(``scripts/charge_distance_curve.py``); this script measures the upper end, the climb of
evolution. Per run it gives our first-reach generation (the first generation whose best fitness
reaches 0.2 / 0.4 / 0.6 / 0.8, a lower bound of Table 3's generation by construction) and
Table 3 read over each generation's best individual (the generation and complexity of the least
complex generation-best at each level; the paper's means: generation Fit 65 / 150 / 192 / 213,
NS 21 / 69 / 135 / 192). For every setting (a charging distance and a delay, plus any other
``sim`` keys), preset and seed it runs ``swarmtai evolve`` at the paper's size into
``OUT/SETTING/PRESET-sSEED``, ``--jobs`` runs at a time with one Taichi thread each. It is
resumable: started again, it skips finished runs and resumes interrupted ones. It then writes
``OUT/runs.csv`` (one row per run) and ``OUT/table.md``. Run from the repository root:

    python scripts/station_study.py --setting 0.02:0 --setting 0.01:5 [--seeds 0,1]
        [--presets sharing-fit,sharing-ns] [--generations 250] [--jobs 2] [--out DIR]
        [--set sim.key=value ...] [--table-only]

A setting is ``DISTANCE:DELAY``.
"""

from __future__ import annotations

import argparse
import csv
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from swarmtai.analysis.complexity import simplest
from swarmtai.analysis.fitness import first_reaching
from swarmtai.runs import run_dir_name

LEVELS = (0.2, 0.4, 0.6, 0.8)
PAPER = {"sharing-fit": (65, 150, 192, 213), "sharing-ns": (21, 69, 135, 192)}
"""Table 3 of the paper: the mean generation of the least complex individual at each fitness
level (Fit, NS-simple) -- not the first generation to reach it."""


def setting_name(setting: str) -> str:
    distance, delay = setting.split(":")
    return f"d{float(distance):g}-k{int(delay)}"


def overrides(setting: str) -> list[str]:
    distance, delay = setting.split(":")
    return [f"sim.charge_distance={float(distance)}", f"sim.charge_delay={int(delay)}"]


def records(run_dir: Path) -> list[dict]:
    """The run's finished generations (a line cut by a kill is left out: the run resumes)."""
    from swarmtai.runs import read_records

    return read_records(run_dir)


def done(run_dir: Path, generations: int) -> bool:
    return len(records(run_dir)) >= generations


def run_one(job: tuple[str, str, int], args: argparse.Namespace) -> str:
    setting, preset, seed = job
    run_dir = Path(args.out) / setting_name(setting) / run_dir_name(preset, seed)
    if done(run_dir, args.generations):
        return f"{run_dir}: done"
    env = {**os.environ, "TI_CPU_MAX_NUM_THREADS": "1", "ENABLE_TAICHI_HEADER_PRINT": "0"}
    if (run_dir / "checkpoint.json").exists() or (run_dir / "config.toml").exists():
        command = ["swarmtai", "evolve", "--resume", str(run_dir), "--quiet"]
    else:
        command = [
            "swarmtai",
            "evolve",
            "--preset",
            preset,
            "--seed",
            str(seed),
            "--generations",
            str(args.generations),
            "--out",
            str(run_dir),
            "--quiet",
            "--set",
            "log.rerun=false",
        ]
        for item in [*overrides(setting), *args.overrides]:
            command += ["--set", item]
    start = time.perf_counter()
    result = subprocess.run(command, env=env, capture_output=True, text=True, check=False)
    if result.returncode != 0:
        return f"{run_dir}: failed ({result.returncode}): {result.stderr.strip()[-300:]}"
    return f"{run_dir}: finished in {time.perf_counter() - start:.0f} s"


def table(args: argparse.Namespace) -> None:
    out = Path(args.out)
    lines = []
    for setting in args.settings:
        for preset in args.presets:
            for seed in args.seeds:
                rows = records(out / setting_name(setting) / run_dir_name(preset, seed))
                if not rows:
                    continue
                firsts = first_reaching([r["best_fitness"] for r in rows], LEVELS)
                bests = [
                    (np.array([r["best_fitness"]]), np.array([r["best_complexity"]])) for r in rows
                ]
                simplest_best = [simplest(bests, level) for level in LEVELS]
                lines.append(
                    {
                        "setting": setting_name(setting),
                        "preset": preset,
                        "seed": seed,
                        "generations": len(rows),
                        **{f"first_{level}": f for level, f in zip(LEVELS, firsts, strict=True)},
                        **{
                            f"table3_{level}": "" if s is None else f"{s[1]}:{s[0]}"
                            for level, s in zip(LEVELS, simplest_best, strict=True)
                        },
                        "best_so_far": rows[-1]["best_so_far"],
                        "seconds": round(sum(r["seconds"]["total"] for r in rows)),
                    }
                )
    if not lines:
        print("no runs yet", file=sys.stderr)
        return
    with open(out / "runs.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(lines[0]))
        writer.writeheader()
        writer.writerows(lines)

    def cell(value: int | None) -> str:
        return "-" if value is None else str(value)

    md = [
        f"Paper size (200 genomes x 10 trials x 2500 steps, 100 post-evaluation trials), "
        f"{args.generations} generations; our first-reach generation (the first whose 10-trial "
        f"best reaches {' / '.join(str(v) for v in LEVELS)}: a lower bound of Table 3's "
        "generation), Table 3 over each generation's best individual (generation:complexity of "
        "the least complex generation-best at each level), and the post-evaluated best so far "
        "at the end.",
        "",
        "| setting | preset | seed | generations | first reach (ours) at 0.2 / 0.4 / 0.6 / 0.8 "
        "| Table 3, generation's best, at 0.2 / 0.4 / 0.6 / 0.8 | post-evaluated best "
        "| minutes |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for row in lines:
        firsts = " / ".join(cell(row[f"first_{level}"]) for level in LEVELS)
        table3 = " / ".join(row[f"table3_{level}"] or "-" for level in LEVELS)
        md.append(
            f"| {row['setting']} | {row['preset']} | {row['seed']} | {row['generations']} "
            f"| {firsts} | {table3} | {row['best_so_far']:.3f} | {row['seconds'] / 60:.1f} |"
        )
    md += [
        "",
        "Paper (Table 3, generation of the least complex individual): "
        + "; ".join(
            f"{preset} {' / '.join(str(v) for v in values)}" for preset, values in PAPER.items()
        ),
    ]
    (out / "table.md").write_text("\n".join(md) + "\n")
    print("\n".join(md))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--setting", dest="settings", action="append", required=True)
    parser.add_argument("--seeds", default="0,1")
    parser.add_argument("--presets", default="sharing-fit,sharing-ns")
    parser.add_argument("--generations", type=int, default=250)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", default="station-study")
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    parser.add_argument("--table-only", action="store_true")
    args = parser.parse_args()
    args.seeds = [int(s) for s in args.seeds.split(",")]
    args.presets = args.presets.split(",")
    if not args.table_only:
        jobs = [(st, p, s) for s in args.seeds for st in args.settings for p in args.presets]
        with ThreadPoolExecutor(max_workers=args.jobs) as pool:
            for message in pool.map(lambda job: run_one(job, args), jobs):
                print(message, flush=True)
    table(args)


if __name__ == "__main__":
    main()
