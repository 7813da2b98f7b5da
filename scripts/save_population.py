"""Save a run's latest population (its checkpoint's genomes) as a population file, e.g. the
benchmark's evolved populations:

    python scripts/save_population.py runs/sharing-ns-s0 benchmarks/sharing-evolved.json.gz

The file records the run's preset, seed and generation; ``swarmtai bench sim --population
FILE`` measures it.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from swarmtai.bench import load_evolved
from swarmtai.neat.genome_json import save_population
from swarmtai.runs import load_run, read_checkpoint


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path)
    parser.add_argument("out", type=Path)
    args = parser.parse_args()
    run = load_run(args.run)
    checkpoint = read_checkpoint(args.run)
    if checkpoint is None:
        raise SystemExit(f"error: {args.run} has no finished generation")
    genomes = load_evolved(args.run)
    config = run.config
    source = (
        f"{config['preset']} seed {config['run']['seed']}, generation "
        f"{checkpoint.generation} (population {config['neat']['population']} x "
        f"{config['run']['trials']} trials x {config['sim']['steps']} steps)"
    )
    save_population(args.out, genomes, source)
    print(f"{len(genomes)} genomes of {source} -> {args.out}")


if __name__ == "__main__":
    main()
