"""Layered costmap in costmap_2d's units: a static layer from the map, an obstacle layer from
the scan, and an inflation band around both (Nav2's inflation law).

Why distance transforms: the inflation of a 1.7 M-cell warehouse is one
`scipy.ndimage.distance_transform_edt` call (tens of ms), where a Python wavefront takes
seconds. The obstacle layer keeps its marks as a short list of cell indices with the time each
was last seen, so an update costs O(beams) and never touches the whole map; only a window
around the marks is re-inflated."""
from __future__ import annotations

import math
import threading

import numpy as np
from scipy import ndimage

from server.backends.base import LaserScan, Pose2D
from server.navigation.config import CostmapConfig
from server.navigation.map_io import OccupancyGrid

FREE_SPACE = 0
MAX_NON_OBSTACLE = 252
INSCRIBED = 253
LETHAL = 254
NO_INFORMATION = 255  # only reported for points outside the map


def inflation_cost(dist_m: np.ndarray, robot_radius: float, inflation_radius: float, k: float) -> np.ndarray:
    """costmap_2d's law: 254 on an obstacle, 253 within the inscribed radius,
    252·exp(−k·(d − r)) out to the inflation radius, 0 beyond (uint8)."""
    d = np.asarray(dist_m, dtype=np.float64)
    band = MAX_NON_OBSTACLE * np.exp(-k * np.maximum(d - robot_radius, 0.0))
    cost = np.where(d <= inflation_radius, band, 0.0).astype(np.uint8)
    cost[d <= robot_radius] = INSCRIBED
    cost[d <= 0.0] = LETHAL
    return cost


class Costmap:
    """Combined cost (uint8, same shape and frame as the grid); `cost` is swapped atomically,
    so readers never see a half-built array and need no lock."""

    def __init__(self, grid: OccupancyGrid, config: CostmapConfig | None = None) -> None:
        self.grid = grid
        self.config = config or CostmapConfig()
        lethal = grid.occupied.copy()
        if self.config.unknown_is_obstacle:
            lethal |= grid.unknown
        self.static_lethal = lethal
        self.static_dist = ndimage.distance_transform_edt(~lethal) * grid.resolution
        self.static_cost = self._inflate(self.static_dist)
        self.cost = self.static_cost
        self.version = 0
        self._lock = threading.Lock()
        self._mark_idx = np.zeros(0, dtype=np.intp)   # flat cell indices of obstacle marks
        self._mark_time = np.zeros(0, dtype=np.float64)
        self._labels: tuple[int, np.ndarray] | None = None

    # --- geometry helpers -------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, int]:
        return self.static_cost.shape  # type: ignore[return-value]

    def _inflate(self, dist_m: np.ndarray) -> np.ndarray:
        c = self.config
        return inflation_cost(dist_m, c.robot_radius, c.inflation_radius, c.cost_scaling_factor)

    def cells_cost(self, rows: np.ndarray, cols: np.ndarray, cost: np.ndarray | None = None) -> np.ndarray:
        """Cost of cells; cells outside the map count as NO_INFORMATION (never traversable)."""
        cost = self.cost if cost is None else cost
        rows, cols = np.asarray(rows), np.asarray(cols)
        inside = (rows >= 0) & (rows < cost.shape[0]) & (cols >= 0) & (cols < cost.shape[1])
        out = np.full(rows.shape, NO_INFORMATION, dtype=np.uint8)
        out[inside] = cost[rows[inside], cols[inside]]
        return out

    def cost_at(self, x: float, y: float) -> int:
        r, c = self.grid.world_to_cell(x, y)
        return int(self.cells_cost(np.array([r]), np.array([c]))[0])

    def segment_costs(self, points: np.ndarray, cost: np.ndarray | None = None) -> np.ndarray:
        """Costs of the cells under a polyline (N×2 world points), sampled every half cell."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        if len(pts) == 1:
            return self.cells_cost(*self.grid.world_to_cells(pts[:, 0], pts[:, 1]), cost=cost)
        seg = np.diff(pts, axis=0)
        lengths = np.hypot(seg[:, 0], seg[:, 1])
        n = np.maximum(np.ceil(lengths / (0.5 * self.grid.resolution)).astype(int), 1)
        idx = np.repeat(np.arange(len(seg)), n)
        frac = (np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)) / np.repeat(n, n)
        samples = np.vstack([pts[idx] + seg[idx] * frac[:, None], pts[-1:]])
        return self.cells_cost(*self.grid.world_to_cells(samples[:, 0], samples[:, 1]), cost=cost)

    def free_labels(self) -> np.ndarray:
        """8-connected components of the cells the robot's centre may occupy (cached per version)."""
        cached = self._labels
        if cached is not None and cached[0] == self.version:
            return cached[1]
        labels, _ = ndimage.label(self.cost < INSCRIBED, structure=np.ones((3, 3), dtype=bool))
        self._labels = (self.version, labels)
        return labels

    # --- obstacle layer ----------------------------------------------------------------
    @property
    def num_marks(self) -> int:
        return int(self._mark_idx.size)

    def clear_obstacles(self) -> None:
        with self._lock:
            self._mark_idx = np.zeros(0, dtype=np.intp)
            self._mark_time = np.zeros(0, dtype=np.float64)
            self._rebuild()

    def update_scan(self, pose: Pose2D, scan: LaserScan, now: float) -> bool:
        """Mark the scan's hits, clear along its rays, forget stale marks; True if the
        combined cost changed. Hits on the map's own walls are left to the static layer."""
        ol = self.config.obstacle_layer
        res = self.grid.resolution
        ranges = np.asarray(scan.ranges, dtype=np.float64)
        if ranges.size == 0:
            return False
        angles = scan.angle_min + scan.angle_increment * np.arange(ranges.size) + pose.theta
        finite = np.isfinite(ranges) & (ranges >= scan.range_min)
        # NaN = not observed (the gaps between Pepper's lasers): neither marks nor clears;
        # only inf (or >= range_max) says "nothing there" and clears out to raytrace_range
        no_return = ~np.isnan(ranges) & (np.isinf(ranges) | (ranges >= scan.range_max))
        hit = finite & ~no_return & (ranges <= ol.max_obstacle_range) & (ranges > self.config.robot_radius)
        clear_len = np.where(no_return, min(ol.raytrace_range, scan.range_max),
                             np.minimum(np.where(finite, ranges, 0.0), ol.raytrace_range) - res)
        cos_a, sin_a = np.cos(angles), np.sin(angles)
        height, width = self.shape
        # cells crossed by the rays (sampled every half cell), then the hit cells
        steps = np.arange(0.0, max(float(clear_len.max(initial=0.0)), 0.0), 0.5 * res)
        along = steps[None, :] < clear_len[:, None]
        cx = pose.x + cos_a[:, None] * steps[None, :]
        cy = pose.y + sin_a[:, None] * steps[None, :]
        rr, cc = self.grid.world_to_cells(cx[along], cy[along])
        ok = (rr >= 0) & (rr < height) & (cc >= 0) & (cc < width)
        cleared = np.unique(rr[ok] * width + cc[ok])
        hx, hy = pose.x + ranges[hit] * cos_a[hit], pose.y + ranges[hit] * sin_a[hit]
        hr, hc = self.grid.world_to_cells(hx, hy)
        ok = (hr >= 0) & (hr < height) & (hc >= 0) & (hc < width)
        hr, hc = hr[ok], hc[ok]
        new = hr * width + hc
        new = np.unique(new[self.static_dist[hr, hc] > ol.min_static_distance])
        with self._lock:
            before = self._mark_idx
            keep = (self._mark_time >= now - ol.decay_s) & ~np.isin(self._mark_idx, cleared) \
                & ~np.isin(self._mark_idx, new)
            self._mark_idx = np.concatenate([self._mark_idx[keep], new])
            self._mark_time = np.concatenate([self._mark_time[keep], np.full(new.size, now)])
            changed = not np.array_equal(np.sort(before), np.sort(self._mark_idx))
            if changed:
                self._rebuild()
            return changed

    def _rebuild(self) -> None:
        """Combined cost = max(static, inflated marks), re-inflating only a window around them."""
        if self._mark_idx.size == 0:
            self.cost = self.static_cost
        else:
            height, width = self.shape
            rows, cols = np.divmod(self._mark_idx, width)
            pad = int(math.ceil(self.config.inflation_radius / self.grid.resolution)) + 1
            r0, r1 = max(rows.min() - pad, 0), min(rows.max() + pad + 1, height)
            c0, c1 = max(cols.min() - pad, 0), min(cols.max() + pad + 1, width)
            window = np.ones((r1 - r0, c1 - c0), dtype=bool)
            window[rows - r0, cols - c0] = False
            local = self._inflate(ndimage.distance_transform_edt(window) * self.grid.resolution)
            cost = self.static_cost.copy()
            cost[r0:r1, c0:c1] = np.maximum(cost[r0:r1, c0:c1], local)
            self.cost = cost
        self.version += 1
