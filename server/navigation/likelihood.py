"""Precomputed scan-likelihood lookup tables for the localizer.

Two float32 fields over the map, optionally at a finer resolution than the map (`upsample`,
so the lookup's quantisation stays well under the beam model's sigma): the log-likelihood of a
beam *ending* at a point (a Gaussian of the distance to the nearest wall face, mixed with a
uniform random-reading term), and the log-likelihood of a beam *passing through* a point
without a return (near 0 in free space, strongly negative next to / inside a wall). The second
one is what lets a no-return beam, or a beam through a doorway, say where walls are *not* —
the information that pins the position along a corridor. One gather per point, no exp/log in
the filter's inner loop."""
from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from server.navigation.map_io import OccupancyGrid

MAX_FIELD_CELLS = 8_000_000   # finer fields than this (huge maps) fall back to the map's own resolution


class LikelihoodField:
    def __init__(self, grid: OccupancyGrid, sigma_hit: float, z_hit: float, z_rand: float, range_max: float,
                 sigma_free: float, max_dist: float = 1.0, upsample: int = 2) -> None:
        up = max(1, int(upsample))
        if grid.height * grid.width * up * up > MAX_FIELD_CELLS:
            up = 1
        walls = grid.occupied | grid.unknown     # a beam stops at both (the sim and a real robot alike)
        if up > 1:
            walls = np.repeat(np.repeat(walls, up, axis=0), up, axis=1)
        self.res = grid.resolution / up
        self.origin = grid.origin
        self.shape = walls.shape
        # distance from a (sub)cell centre to the nearest wall face, half a (sub)cell before its centre
        dist = ndimage.distance_transform_edt(~walls) * self.res - 0.5 * self.res
        dist = np.clip(dist, 0.0, max_dist)
        hit = z_hit * np.exp(-0.5 * (dist / sigma_hit) ** 2) + z_rand / max(range_max, 1e-3)
        self.hit = np.log(hit).astype(np.float32).ravel()
        free = 1.0 - 0.95 * np.exp(-0.5 * (dist / max(sigma_free, 1e-3)) ** 2)
        self.free = np.log(free).astype(np.float32).ravel()
        self._stacked: tuple[float, np.ndarray] | None = None

    def stacked(self, free_weight: float, samples: int, hit: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """One table [free_weight * free | hit | zeros] and, per beam, the offsets of its `samples`
        free-space points and its end point (into the zeros for a beam without a return)."""
        if self._stacked is None or self._stacked[0] != free_weight:
            table = np.concatenate([np.float32(free_weight) * self.free, self.hit, np.zeros_like(self.hit)])
            self._stacked = (free_weight, table)
        n = self.hit.size
        offsets = np.zeros((hit.size, samples + 1), dtype=np.int64)
        offsets[:, samples] = np.where(hit, n, 2 * n)
        return self._stacked[1], offsets

    def index(self, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        """Flat field index of map points (clipped to the border, which is wall or unknown)."""
        ox, oy, yaw = self.origin
        dx, dy = xs - ox, ys - oy
        if yaw:
            c, s = math.cos(-yaw), math.sin(-yaw)
            dx, dy = c * dx - s * dy, s * dx + c * dy
        h, w = self.shape
        inv = np.float32(1.0 / self.res)
        rows = np.clip((dy * inv).astype(np.int64), 0, h - 1)
        cols = np.clip((dx * inv).astype(np.int64), 0, w - 1)
        return rows * w + cols
