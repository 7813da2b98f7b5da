"""Random start placements and validation of fixed start poses (paper §3.1, docs/model.md)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import numpy.typing as npt

from swarmtai.errors import PosesError
from swarmtai.fileio import read_input_text
from swarmtai.world.params import SimParams

MAX_ATTEMPTS = 10_000
MAX_ANGLE = 1000.0
"""Headings beyond this (rad) are refused: float32 sines of huge angles are meaningless."""


def separation(params: SimParams, n_robots: int) -> float:
    """The minimum start distance: the paper's 0.5 m, or for swarms too large to fit that,
    0.6 sqrt(A / N) with A the area where centres may lie (about a third of the densest
    packing's spacing, so rejection sampling always succeeds). For 5 and 7 robots it is 0.5 m."""
    side = 2.0 * (params.arena_half - params.wall_margin)
    return min(params.min_separation, 0.6 * math.sqrt(side * side / n_robots))


def random_poses(
    n_trials: int,
    n_robots: int,
    params: SimParams,
    rng: np.random.Generator,
    *,
    energy: bool,
) -> npt.NDArray[np.float64]:
    """(T, R, 3) start poses: centres uniform in the arena at least ``wall_margin`` from the
    walls, headings uniform in [-pi, pi), every pair of robots at least :func:`separation`
    apart (0.5 m, §3.1) and, with the ``energy`` model (the sharing task: its station at the
    centre), as far from the station. Robots are placed one after the other by rejection
    sampling; a trial that cannot be completed is started over.
    """
    limit = params.arena_half - params.wall_margin
    poses = np.empty((n_trials, n_robots, 3))
    min_sq = separation(params, n_robots) ** 2
    for trial in range(n_trials):
        for _ in range(MAX_ATTEMPTS):
            placed: list[tuple[float, float]] = []
            while len(placed) < n_robots:
                for _attempt in range(MAX_ATTEMPTS):
                    x, y = rng.uniform(-limit, limit, 2)
                    if energy and x * x + y * y < min_sq:
                        continue
                    if all((x - px) ** 2 + (y - py) ** 2 >= min_sq for px, py in placed):
                        placed.append((float(x), float(y)))
                        break
                else:
                    break
            if len(placed) == n_robots:
                break
        else:
            raise PosesError(
                f"cannot place {n_robots} robots {separation(params, n_robots):.3f} m apart"
            )
        poses[trial, :, :2] = placed
        poses[trial, :, 2] = rng.uniform(-math.pi, math.pi, n_robots)
    return poses


def check_poses(poses: npt.NDArray[np.float64], n_robots: int, params: SimParams) -> None:
    """Raise :class:`PosesError` unless ``poses`` (R, 3) is a legal start: right robot count,
    finite, inside the walls and without overlapping robots."""
    if poses.ndim != 2 or poses.shape[1] != 3:
        raise PosesError("poses must be a list of [x, y, theta] triples")
    if poses.shape[0] != n_robots:
        raise PosesError(f"the task has {n_robots} robots but the poses give {poses.shape[0]}")
    if not np.all(np.isfinite(poses)):
        raise PosesError("poses contain a non-finite number")
    if np.any(np.abs(poses[:, 2]) > MAX_ANGLE):
        raise PosesError(f"headings must lie within +-{MAX_ANGLE:g} rad")
    limit = params.arena_half - params.robot_radius
    outside = np.nonzero(np.any(np.abs(poses[:, :2]) > limit, axis=1))[0]
    if outside.size:
        raise PosesError(f"robot {outside[0]} overlaps a wall (|x|, |y| must be <= {limit} m)")
    two_r = 2 * params.robot_radius
    for i in range(n_robots):
        for j in range(i + 1, n_robots):
            if np.hypot(*(poses[i, :2] - poses[j, :2])) < two_r:
                raise PosesError(f"robots {i} and {j} overlap (centres closer than {two_r} m)")


def load_poses(path: str | Path, n_robots: int, params: SimParams) -> npt.NDArray[np.float64]:
    """Read a poses file ``{"robots": [[x, y, theta], ...]}`` and check it (the README)."""
    path = Path(path)
    text = read_input_text(path, "poses file", PosesError)
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as exc:
        raise PosesError(f"{path}: not valid JSON ({exc})") from exc
    except (ValueError, RecursionError):
        raise PosesError(f"{path}: not valid JSON (too deep or too large)") from None
    if not isinstance(obj, dict) or set(obj) != {"robots"} or not isinstance(obj["robots"], list):
        raise PosesError(f'{path}: expected {{"robots": [[x, y, theta], ...]}}')
    rows = obj["robots"]
    if not all(
        isinstance(row, list)
        and len(row) == 3
        and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in row)
        for row in rows
    ):
        raise PosesError(f"{path}: every robot must be [x, y, theta] with three numbers")
    try:
        poses = np.array(rows, np.float64).reshape(-1, 3)
    except OverflowError:
        raise PosesError(f"{path}: a number is too large") from None
    try:
        check_poses(poses, n_robots, params)
    except PosesError as exc:
        raise PosesError(f"{path}: {exc}") from exc
    return poses
