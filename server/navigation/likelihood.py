"""Precomputed scan-likelihood lookup tables for the localizer.

Two float32 fields over the map, optionally at a finer resolution than the map (`upsample`,
so the lookup's quantisation stays well under the beam model's sigma): the signed distance to
the nearest wall face, for the log-likelihood of a beam *ending* at a point (a Gaussian of that
distance, read bilinearly, mixed with a uniform random-reading term), and the log-likelihood of
a beam *passing through* a point without a return (near 0 in free space, strongly negative next
to / inside a wall). The second
one is what lets a no-return beam, or a beam through a doorway, say where walls are *not* —
the information that pins the position along a corridor. One gather per free-space point; four
and one exp/log per beam end."""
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
        # signed (+ in free space, - inside a wall), read between the centres bilinearly (`hit_loglik`):
        # looked up at the centres, every beam end within a (sub)cell of a face scored alike, a flat
        # band 2 subcells (5 cm) wide at every wall, and where the lasers see one wall the estimate
        # drifted anywhere in it (issue 15: 2.0-2.4 cm from exact odometry after four short moves)
        self.signed = np.clip(np.where(walls, -inside, outside), -max_dist, max_dist).ravel()
        self.sigma_hit, self.z_hit, self.z_rand = float(sigma_hit), float(z_hit), float(z_rand / max(range_max, 1e-3))
        free_dist = np.clip(outside, 0.0, max_dist)   # a beam passing inside a wall: always a contradiction
        g = np.exp(-0.5 * (free_dist / np.float32(max(sigma_free, 1e-3))) ** 2)
        self.free = (np.float32(free_weight) * np.log1p(np.float32(-0.95) * g)).ravel()   # log-likelihoods

    def hit_loglik(self, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        """Log-likelihood of beams ending at map points: a Gaussian of the distance to the nearest
        wall face (bilinear between subcell centres, so exact for a face between two of them)
        mixed with a uniform random-reading term."""
        u, v = self._cell_coords(xs, ys)
        h, w = self.shape
        c0 = np.clip(np.floor(u - 0.5).astype(np.int64), 0, w - 2)
        r0 = np.clip(np.floor(v - 0.5).astype(np.int64), 0, h - 2)
        fu = np.clip(u - 0.5 - c0, 0.0, 1.0).astype(np.float32)
        fv = np.clip(v - 0.5 - r0, 0.0, 1.0).astype(np.float32)
        i = r0 * w + c0
        s = self.signed
        d = (1 - fv) * ((1 - fu) * s[i] + fu * s[i + 1]) + fv * ((1 - fu) * s[i + w] + fu * s[i + w + 1])
        g = np.exp(np.float32(-0.5 / self.sigma_hit ** 2) * d * d)
        return np.log(np.float32(self.z_hit) * g + np.float32(self.z_rand))

    def _cell_coords(self, xs: np.ndarray, ys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Map points -> (column, row) in subcells, fractional."""
        ox, oy, yaw = self.origin
        dx, dy = xs - ox, ys - oy
        if yaw:
            c, s = math.cos(-yaw), math.sin(-yaw)
            dx, dy = c * dx - s * dy, s * dx + c * dy
        inv = np.float32(1.0 / self.res)
        return dx * inv, dy * inv

    def index(self, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        """Flat field index of map points (clipped to the border, which is wall or unknown)."""
        u, v = self._cell_coords(xs, ys)
        h, w = self.shape
        rows = np.clip(v.astype(np.int64), 0, h - 1)
        cols = np.clip(u.astype(np.int64), 0, w - 1)
        return rows * w + cols
