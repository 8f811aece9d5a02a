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

MAX_FIELD_CELLS = 4_000_000   # finer fields than this (huge maps) fall back to the map's own resolution


class LikelihoodField:
    def __init__(self, grid: OccupancyGrid, sigma_hit: float, z_hit: float, z_rand: float, range_max: float,
                 sigma_free: float, max_dist: float = 1.0, upsample: int = 2, free_weight: float = 1.0) -> None:
        up = max(1, int(upsample))
        if grid.height * grid.width * up * up > MAX_FIELD_CELLS:
            up = 1
        walls = grid.occupied | grid.unknown     # a beam stops at both (the sim and a real robot alike)
        if up > 1:
            walls = np.repeat(np.repeat(walls, up, axis=0), up, axis=1)
        self.res = grid.resolution / up
        self.origin = grid.origin
        self.shape = walls.shape
        n = walls.size
        # distance from a (sub)cell centre to the nearest wall face, half a (sub)cell before its
        # centre -- on both sides of the face: a beam end *inside* a wall is as wrong as one short
        # of it (with 0 inside, a pose shifted toward the only wall in view scored like the truth,
        # and the estimate slid up to a few cm toward it)
        half = np.float32(0.5 * self.res)
        outside = ndimage.distance_transform_edt(~walls).astype(np.float32) * np.float32(self.res) - half
        inside = ndimage.distance_transform_edt(walls).astype(np.float32) * np.float32(self.res) - half
        dist = np.clip(np.where(walls, inside, outside), 0.0, max_dist)
        free_dist = np.clip(outside, 0.0, max_dist)   # a beam passing inside a wall: always a contradiction
        # one table [free_weight * free | hit | zeros]: every lookup of a scan is one gather
        self.table = np.zeros(3 * n, dtype=np.float32)
        g = np.exp(-0.5 * (free_dist / np.float32(max(sigma_free, 1e-3))) ** 2)
        self.table[:n] = np.float32(free_weight) * np.log1p(np.float32(-0.95) * g).ravel()
        g = np.exp(-0.5 * (dist / np.float32(sigma_hit)) ** 2)
        self.table[n:2 * n] = np.log(np.float32(z_hit) * g + np.float32(z_rand / max(range_max, 1e-3))).ravel()
        self.free, self.hit = self.table[:n], self.table[n:2 * n]   # views (log-likelihoods)

    def offsets(self, samples: int, hit: np.ndarray) -> np.ndarray:
        """Per beam, the table offsets of its `samples` free-space points and of its end point
        (into the zeros for a beam without a return)."""
        n = self.hit.size
        out = np.zeros((hit.size, samples + 1), dtype=np.int64)
        out[:, samples] = np.where(hit, n, 2 * n)
        return out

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
