"""Compare the step kernel of several checkouts side by side, in one process.

Timings on a shared machine drift by tens of percent within minutes, so two `swarmtai bench sim`
runs a minute apart cannot tell a 10% change from noise. This script loads the kernels and the
Taichi front end of every checkout given (a git worktree of another commit, say) under names of
their own, then alternates them batch by batch on the same genomes and placements, so that every
build sees the same machine, and reports the median rate of each and the median of the paired
ratios to the first. Run from the repository root:

    git worktree add /tmp/before HEAD~1
    python scripts/compare_kernels.py /tmp/before . [--steps 1000] [--rounds 6] [--recompute]

``--recompute`` computes every network on every step (no held-step shortcut, or, before it,
no copy of feedforward networks). Populations as in `swarmtai bench sim`: random
initial genomes, and the same genomes never stopping with no energy drain ("moving");
``--genomes-from RUN_DIR`` (or a population file, e.g. benchmarks/sharing-evolved.json.gz)
takes instead the evolved population of a run's checkpoint (its task only), as it is and
moving. The
checkouts must share this one's NEAT, tasks and parameters (only the kernel package and
swarmtai/sim/taichi_sim.py are taken from each).
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import sys
import time
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np


def _load(path: Path, name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot load {path}")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _kernel_modules() -> dict[str, ModuleType]:
    return {
        k: v
        for k, v in sys.modules.items()
        if k == "swarmtai.kernels" or k.startswith("swarmtai.kernels.")
    }


def load_build(root: Path, tag: int) -> tuple[ModuleType, ModuleType]:
    """(kernel launch module, taichi_sim) of the checkout at ``root``: while they load, the
    package ``swarmtai.kernels`` is the checkout's own (``swarmtai/kernels/``, or ``kernels/``
    before the kernel was split into modules), so its modules import each other; afterwards
    this checkout's package is back in place and the loaded modules keep their own."""
    folder = root / "swarmtai" / "kernels"
    if not (folder / "launch.py").exists():
        folder = root / "kernels"
    saved = _kernel_modules()
    for key in saved:
        del sys.modules[key]
    try:
        spec = importlib.util.spec_from_file_location(
            "swarmtai.kernels", folder / "__init__.py", submodule_search_locations=[str(folder)]
        )
        if spec is None or spec.loader is None:
            raise ImportError(f"cannot load {folder}")
        package = importlib.util.module_from_spec(spec)
        sys.modules["swarmtai.kernels"] = package
        spec.loader.exec_module(package)
        name = "launch" if (folder / "launch.py").exists() else "step"
        step = importlib.import_module(f"swarmtai.kernels.{name}")
        front = _load(root / "swarmtai" / "sim" / "taichi_sim.py", f"build{tag}_taichi_sim")
        front.KERNEL_MODULES = _kernel_modules()  # what the front end imports when it runs
    finally:
        for key in _kernel_modules():
            del sys.modules[key]
        sys.modules.update(saved)
    return step, front


def simulator(step: ModuleType, front: ModuleType, task: Any, params: Any, recompute: bool) -> Any:
    options: dict[str, Any] = {}
    if recompute and hasattr(front, "feedforward"):  # before held steps: the feedforward flag
        front.feedforward = lambda b: np.zeros(b.n_genomes, np.int32)
    elif recompute:
        options["held_steps"] = False
    saved = _kernel_modules()
    sys.modules.update(front.KERNEL_MODULES)
    try:
        sim = front.TaichiSimulator(task, params, **options)
    finally:
        for key in _kernel_modules():
            del sys.modules[key]
        sys.modules.update(saved)
    sim._step = step
    return sim


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("roots", nargs="+", type=Path, help="checkouts; the first is the baseline")
    parser.add_argument("--genomes", type=int, default=200)
    parser.add_argument("--trials", type=int, default=10)
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--rounds", type=int, default=6)
    parser.add_argument("--tasks", default="sharing,aggregation")
    parser.add_argument("--recompute", action="store_true")
    parser.add_argument(
        "--genomes-from",
        type=Path,
        help="a run directory (its checkpoint's genomes) or a population file",
    )
    args = parser.parse_args()

    from swarmtai.sim import backend

    backend.init("cpu")
    from swarmtai.bench import cases
    from swarmtai.neat.genome import fully_connected
    from swarmtai.neat.phenotype import compile_genome
    from swarmtai.tasks import get_task
    from swarmtai.tasks.placement import random_poses
    from swarmtai.world.params import SimParams

    builds = [load_build(root.resolve(), i) for i, root in enumerate(args.roots)]
    print("build:", " | ".join(str(r) for r in args.roots))
    evolved = None
    if args.genomes_from is not None:
        from swarmtai.bench import load_evolved, task_of

        evolved = load_evolved(args.genomes_from)
        args.tasks = task_of(evolved[0])
        args.genomes = len(evolved)
    for task_name in args.tasks.split(","):
        task = get_task(task_name)
        rng = np.random.default_rng(0)
        genomes = evolved or [fully_connected(task.n_inputs, 3, rng) for _ in range(args.genomes)]
        for case, (population, params) in cases(genomes, SimParams()).items():
            rng = np.random.default_rng(1)
            poses = random_poses(args.trials, task.n_robots, params, rng, energy=task.energy)
            phenotypes = [compile_genome(g) for g in population]
            sims = [simulator(s, f, task, params, args.recompute) for s, f in builds]
            for sim in sims:
                sim.run(phenotypes, poses, steps=20)  # compile
            seconds: list[list[float]] = [[] for _ in sims]
            for _ in range(args.rounds):
                for i, sim in enumerate(sims):
                    start = time.perf_counter()
                    sim.run(phenotypes, poses, steps=args.steps)
                    seconds[i].append(time.perf_counter() - start)
            work = args.genomes * args.trials * task.n_robots * args.steps / 1e6
            rates = " | ".join(f"{work / statistics.median(s):.1f}" for s in seconds)
            ratios = " ".join(
                f"{statistics.median(a / b for a, b in zip(seconds[0], s, strict=True)):.2f}"
                for s in seconds[1:]
            )
            label = "evolved" if evolved and case == "random" else case
            print(f"{task_name} {label}: M robot-steps/s {rates}; x first: {ratios}", flush=True)


if __name__ == "__main__":
    main()
