"""Calibrate the charging distance: the share of random genomes with a survivor against it.

The paper's only anchor (§4.2, footnote): about 1% of randomly generated controllers keep at
least one robot alive to the end in at least one of 10 trials. The original code's charge
distance is not published, so swarmtai's default ``sim.charge_distance`` is the distance at which
random initial populations (3 seeds x 200 genomes x 10 trials, generation 0 of a run) reach
about 1%. Run from the repository root:

    python scripts/charge_distance_curve.py [--seeds 3] [--distances 0.04,0.03,...]

It prints a Markdown table (the one in docs/model.md) and, with --json, the raw figures.
"""

from __future__ import annotations

import argparse
import json
import time

from swarmtai.calibration import random_population

DISTANCES = (0.04, 0.03, 0.02, 0.015, 0.01, 0.0075, 0.005)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--genomes", type=int, default=200)
    parser.add_argument("--trials", type=int, default=10)
    parser.add_argument("--distances", default=",".join(str(d) for d in DISTANCES))
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    rows = []
    for distance in (float(d) for d in args.distances.split(",")):
        start = time.perf_counter()
        result = random_population(
            "sharing",
            seeds=range(args.seeds),
            genomes=args.genomes,
            trials=args.trials,
            overrides=[*args.overrides, f"sim.charge_distance={distance}"],
        )
        per_seed = [r["survivor_share"] for r in result["seeds"]]
        rows.append((distance, result["survivor_share"], per_seed, time.perf_counter() - start))
    if args.json:
        print(
            json.dumps(
                [{"charge_distance": d, "survivor_share": s, "seeds": p} for d, s, p, _ in rows]
            )
        )
        return
    print(f"{args.seeds} seeds x {args.genomes} random genomes x {args.trials} trials")
    print()
    print("| charge distance (m) | genomes with a survivor | per seed |")
    print("|---|---|---|")
    for distance, share, per_seed, _seconds in rows:
        seeds = ", ".join(f"{100 * s:.1f}" for s in per_seed)
        print(f"| {distance:g} | {100 * share:.2f} % | {seeds} |")


if __name__ == "__main__":
    main()
