"""Expected laser ranges on an occupancy grid (vectorised ray marching).

Why it is here: the localizer's benchmark and the navigation tests that run without the
pybullet sim need scans that a map would produce; it is also what a debugging tool compares a
real scan against."""
from __future__ import annotations

import numpy as np

from server.backends.base import LaserScan, Pose2D
from server.navigation.map_io import OccupancyGrid


def raycast(grid: OccupancyGrid, pose: Pose2D, angles: np.ndarray, range_max: float,
            range_min: float = 0.0, blocked: np.ndarray | None = None) -> np.ndarray:
    """Range to the first occupied (or `blocked`) cell along each robot-frame angle; inf if
    none within range_max. Marches in quarter-cell steps: errors are under a cell."""
    occ = grid.occupied if blocked is None else blocked
    step = 0.25 * grid.resolution
    t = np.arange(max(range_min, step), range_max + step, step)
    a = np.asarray(angles, dtype=np.float64) + pose.theta
    xs = pose.x + np.cos(a)[:, None] * t[None, :]
    ys = pose.y + np.sin(a)[:, None] * t[None, :]
    rows, cols = grid.world_to_cells(xs, ys)
    inside = (rows >= 0) & (rows < grid.height) & (cols >= 0) & (cols < grid.width)
    hit = np.zeros(rows.shape, dtype=bool)
    hit[inside] = occ[rows[inside], cols[inside]]
    first = np.argmax(hit, axis=1)
    ranges = np.where(hit.any(axis=1), t[first], np.inf)
    return np.where(ranges <= range_max, ranges, np.inf)


def simulated_scan(grid: OccupancyGrid, pose: Pose2D, n: int = 61, fov: float = 4.0, range_max: float = 3.0,
                   noise_std: float = 0.0, rng: np.random.Generator | None = None,
                   blocked: np.ndarray | None = None, stamp: float = 0.0) -> LaserScan:
    """A LaserScan of `n` beams over `fov` radians centred ahead, optionally with range noise."""
    angles = np.linspace(-fov / 2, fov / 2, n)
    r = raycast(grid, pose, angles, range_max, blocked=blocked)
    if noise_std and rng is not None:
        r = np.where(np.isfinite(r), r + rng.normal(0.0, noise_std, r.shape), r)
    return LaserScan(float(angles[0]), float(angles[-1]), float(angles[1] - angles[0]), 0.05, range_max,
                     [float(v) for v in r], stamp=stamp)
