"""Random start placements and poses files (paper §3.1, docs/model.md "Placements")."""

from __future__ import annotations

import json

import numpy as np
import pytest

from swarmtai.errors import PosesError
from swarmtai.tasks.placement import load_poses, random_poses
from swarmtai.world.params import SimParams


@pytest.mark.parametrize(("robots", "station"), [(7, False), (5, True)])
def test_random_poses_respect_the_constraints(robots: int, station: bool) -> None:
    p = SimParams()
    poses = random_poses(200, robots, p, np.random.default_rng(5), energy=station)
    assert poses.shape == (200, robots, 3)
    assert np.all(np.abs(poses[..., :2]) <= 1.4)
    assert np.all((poses[..., 2] >= -np.pi) & (poses[..., 2] < np.pi))
    delta = poses[:, :, None, :2] - poses[:, None, :, :2]
    dist = np.linalg.norm(delta, axis=-1) + np.eye(robots) * 10
    assert dist.min() >= 0.5
    if station:
        assert np.hypot(poses[..., 0], poses[..., 1]).min() >= 0.5


def test_random_poses_are_seeded() -> None:
    p = SimParams()
    a = random_poses(3, 5, p, np.random.default_rng(9), energy=True)
    b = random_poses(3, 5, p, np.random.default_rng(9), energy=True)
    c = random_poses(3, 5, p, np.random.default_rng(10), energy=True)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def _write(tmp_path, obj) -> str:
    path = tmp_path / "poses.json"
    path.write_text(json.dumps(obj) if not isinstance(obj, str) else obj)
    return str(path)


GOOD = [[0, 0, 0], [0.5, 0, 1], [-0.5, 0, 2], [0, 0.5, 3], [0, -0.5, 0]]


def test_load_poses(tmp_path) -> None:
    poses = load_poses(_write(tmp_path, {"robots": GOOD}), 5, SimParams())
    assert poses.tolist() == [[float(v) for v in row] for row in GOOD]


@pytest.mark.parametrize(
    ("obj", "message"),
    [
        ({"robots": GOOD[:4]}, "5 robots but the poses give 4"),
        ({"robots": [*GOOD[:4], [1.47, 0, 0]]}, "robot 4 overlaps a wall"),
        ({"robots": [*GOOD[:4], [0.05, 0, 0]]}, "robots 0 and 4 overlap"),
        ({"robots": [*GOOD[:4], [0, 0]]}, r"\[x, y, theta\]"),
        ({"robots": [*GOOD[:4], [0, "a", 0]]}, r"\[x, y, theta\]"),
        ({"poses": GOOD}, "expected"),
        ("{oops", "not valid JSON"),
    ],
)
def test_bad_poses(tmp_path, obj, message: str) -> None:
    with pytest.raises(PosesError, match=message):
        load_poses(_write(tmp_path, obj), 5, SimParams())
