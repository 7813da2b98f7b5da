"""The station's lower-end anchor: the share of random genomes with a survivor, over a grid of
charging distances and delays.

The paper (§4.2, footnote): about 1% of randomly generated controllers keep at least one robot
alive to the end in at least one of 10 trials. Neither the paper nor the original code gives
the charging distance or the charging delay, so both are calibrated; this script measures the
lower end of that calibration on random initial populations (3 seeds x 200 genomes x 10 trials,
exactly generation 0 of a run), and ``swarmtai reproduce --study station`` the upper end. Run
from the repository root:

    python scripts/charge_distance_curve.py [--seeds 3] [--distances 0.04,0.02,...]
        [--delays 0,5,...] [--set sim.key=value ...] [--json]

It prints a Markdown table (the one in docs/model.md) and, with --json, the raw figures.
"""

from __future__ import annotations

import argparse
import json
import time

from swarmtai.calibration import random_population

DISTANCES = (0.04, 0.03, 0.02, 0.015, 0.01, 0.0075, 0.005)
DELAYS = (0,)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--genomes", type=int, default=200)
    parser.add_argument("--trials", type=int, default=10)
    parser.add_argument("--distances", default=",".join(str(d) for d in DISTANCES))
    parser.add_argument("--delays", default=",".join(str(d) for d in DELAYS))
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    rows = []
    for delay in (int(d) for d in args.delays.split(",")):
        for distance in (float(d) for d in args.distances.split(",")):
            start = time.perf_counter()
            result = random_population(
                "sharing",
                seeds=range(args.seeds),
                genomes=args.genomes,
                trials=args.trials,
                overrides=[
                    *args.overrides,
                    f"sim.charge_distance={distance}",
                    f"sim.charge_delay={delay}",
                ],
            )
            per_seed = [r["survivor_share"] for r in result["seeds"]]
            seconds = time.perf_counter() - start
            rows.append((distance, delay, result["survivor_share"], per_seed, seconds))
    if args.json:
        print(
            json.dumps(
                [
                    {"charge_distance": d, "charge_delay": k, "survivor_share": s, "seeds": p}
                    for d, k, s, p, _ in rows
                ]
            )
        )
        return
    print(f"{args.seeds} seeds x {args.genomes} random genomes x {args.trials} trials")
    print()
    print("| charge distance (m) | delay (steps) | genomes with a survivor | per seed (%) |")
    print("|---|---|---|---|")
    for distance, delay, share, per_seed, _seconds in rows:
        seeds = ", ".join(f"{100 * s:.1f}" for s in per_seed)
        print(f"| {distance:g} | {delay} | {100 * share:.2f} % | {seeds} |")


if __name__ == "__main__":
    main()
