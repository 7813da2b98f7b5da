"""Write small synthetic run directories with known contents."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import tomli_w

from swarmtai.config import Config, build_config
from swarmtai.runs import write_npz


def make_run(
    path: Path,
    *,
    preset: str = "sharing-fit",
    mode: str | None = None,
    best_so_far: list[float],
    fitness: list[list[float]],
    complexity: list[list[int]],
    behaviour: dict[str, np.ndarray] | None = None,
) -> Path:
    """A run with one record and one population file per generation."""
    overrides = [f"search.mode={mode}"] if mode else []
    overrides.append(f"run.generations={len(best_so_far)}")  # a finished run
    config: Config = build_config(preset, overrides)
    path.mkdir(parents=True)
    (path / "config.toml").write_text(tomli_w.dumps(config.to_dict()))
    lines = []
    names = ("cm", "cl", "cmcl") if config.run.task == "aggregation" else ("simple", "extra")
    dims = {"cm": 50, "cl": 50, "cmcl": 100, "simple": 2, "extra": 4}
    for g, (bsf, fit, comp) in enumerate(zip(best_so_far, fitness, complexity, strict=True)):
        lines.append(
            json.dumps(
                {
                    "generation": g,
                    "best_fitness": max(fit),
                    "mean_fitness": float(np.mean(fit)),
                    "post_fitness": bsf,
                    "best_so_far": bsf,
                    "mc": None,
                    "archive_size": 0,
                    "species": 1,
                    "best_complexity": comp[int(np.argmax(fit))],
                    "min_complexity": min(comp),
                    "evaluations": (g + 1) * len(fit),
                    "seconds": {"total": 0.0},
                }
            )
        )
        arrays = {"fitness": np.array(fit), "score": np.array(fit), "complexity": np.array(comp)}
        for name in names:
            if behaviour is not None and name in behaviour:
                arrays[f"behaviour_{name}"] = behaviour[name][g]
            else:
                arrays[f"behaviour_{name}"] = np.full((len(fit), dims[name]), 0.5)
        write_npz(path / "population" / f"gen-{g:04d}.npz", arrays)
    (path / "generations.jsonl").write_text("".join(line + "\n" for line in lines))
    return path
