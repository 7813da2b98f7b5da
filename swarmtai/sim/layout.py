"""Sensor layout shared by both simulators: ray angles and the network's input slots.

Every proximity sensor is a ring of 8 sectors of 45 degrees, sector ``i`` centred on
``theta + i * 45deg`` counter-clockwise (sector 0 straight ahead). A sector casts ``n`` rays, one
through the centre of each of ``n`` equal sub-sectors (docs/model.md).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

SECTORS = 8
SECTOR_WIDTH = 2.0 * math.pi / SECTORS

OBSTACLE, ROBOT = 0, SECTORS
"""Input slots: obstacle[8] at 0..7, robot[8] at 8..15 (both tasks)."""
COUNT = 2 * SECTORS
"""Aggregation: the count sensor at slot 16 (17 inputs)."""
STATION, ENERGY, CHARGING = 2 * SECTORS, 3 * SECTORS, 3 * SECTORS + 1
"""Sharing: station[8] at 16..23, energy at 24, charging at 25 (26 inputs)."""


def ray_angles(n_rays: int) -> npt.NDArray[np.float64]:
    """(8 * n,) ray angles relative to the heading, sector-major.

    Ray ``j`` of sector ``i`` points at ``i * 45deg + (j + 1/2) * 45deg / n - 22.5deg``: with
    ``n = 1`` straight through the sector's centre, with ``n = 3`` at -15, 0 and +15 degrees.
    """
    sectors = np.arange(SECTORS)[:, None] * SECTOR_WIDTH
    offsets = (np.arange(n_rays)[None, :] + 0.5) * SECTOR_WIDTH / n_rays - SECTOR_WIDTH / 2
    return (sectors + offsets).reshape(-1)


def world_poses(poses: npt.NDArray[np.float64], n_genomes: int) -> npt.NDArray[np.float64]:
    """(G * T, R, 3) start poses of every world (world ``w`` is genome ``w // T``, trial
    ``w % T``) from trials shared by all genomes, (T, R, 3), or each genome's own, (G, T, R, 3)."""
    poses = np.asarray(poses)
    if poses.ndim == 3:
        return np.broadcast_to(poses, (n_genomes, *poses.shape)).reshape(-1, *poses.shape[1:])
    if poses.ndim == 4 and poses.shape[0] == n_genomes and poses.shape[-1] == 3:
        return poses.reshape(-1, *poses.shape[2:])
    raise ValueError(
        f"poses must be (trials, robots, 3) or ({n_genomes}, trials, robots, 3), "
        f"got shape {poses.shape}"
    )
