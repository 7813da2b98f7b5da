"""Where a sharing novelty-search run spends its generations: survivors explored, and the
novelty its most-surviving genomes receive.

For each run directory (a ``sharing`` run with its ``population/gen-*.npz``) and every
``--every``-th generation it prints: the largest b_simple survivor share in the population
(the mean over its trials of |a_T| / N, Eq. 7), the share of the population keeping two or more
robots alive on average (b_simple survivors >= 0.4), the NEAT score (novelty) percentile of the
genome that keeps most robots alive, and the archive's largest survivor share so far. A run
whose best survivors get an ordinary novelty (percentile near 50) explores the energy axis
instead of the survivors axis. Run from the repository root:

    python scripts/novelty_diagnosis.py RUN_DIR [RUN_DIR ...] [--every 25] [--markdown]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

SURVIVORS = 0
"""b_simple's first component: the survivor share."""


def diagnose(run_dir: Path, every: int) -> list[dict[str, float]]:
    from swarmtai.runs import load_run

    run = load_run(run_dir)
    archive = run.archive
    rows = []
    for g in range(run.generations):
        if g % every and g != run.generations - 1:
            continue
        pop = run.population(g)
        survivors = pop["behaviour_simple"][:, SURVIVORS]
        score = pop["score"]
        top = int(np.argmax(survivors))
        upto = archive["generation"] <= g
        rows.append(
            {
                "generation": g,
                "max_survivors": float(survivors.max()),
                "share_two_or_more": float((survivors >= 0.4).mean()),
                "novelty_percentile_of_top": 100.0 * float((score < score[top]).mean()),
                "archive_max_survivors": (
                    float(archive["behaviours"][upto, SURVIVORS].max()) if upto.any() else 0.0
                ),
            }
        )
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=Path)
    parser.add_argument("--every", type=int, default=25)
    parser.add_argument("--markdown", action="store_true")
    args = parser.parse_args()
    for run_dir in args.runs:
        rows = diagnose(run_dir, args.every)
        print(f"\n{run_dir}")
        print(
            "| generation | max survivors | share >= 2 survivors | novelty percentile of the "
            "top survivor | archive's max survivors |"
        )
        print("|---|---|---|---|---|")
        for r in rows:
            print(
                f"| {r['generation']} | {r['max_survivors']:.2f} | {r['share_two_or_more']:.2f} "
                f"| {r['novelty_percentile_of_top']:.0f} | {r['archive_max_survivors']:.2f} |"
            )


if __name__ == "__main__":
    main()
