"""AMCL-like particle-filter localizer, vectorised with numpy.

Odometry (`get_robot_position`, which drifts when the sim's odometry noise is on) drives an
omni-base motion model; each scan weighs the particles with the map's likelihood field (a
Gaussian of the distance from each beam end to the nearest wall, precomputed once with a
distance transform); low-variance resampling keeps the set healthy. The estimate is kept as a
correction map<-odom, so `pose(odom)` is smooth at the control rate between filter updates.
Mode "odometry" skips the filter and trusts odometry (the sim with noise off)."""
from __future__ import annotations

import math
import threading

import numpy as np
from server.backends.base import LaserScan, Pose2D, compose, inverse
from server.navigation.config import LocalizerConfig
from server.navigation.likelihood import LikelihoodField
from server.navigation.map_io import OccupancyGrid



def _spread(idx: np.ndarray, n: int) -> np.ndarray:
    """At most n of the indices, evenly spread."""
    return idx[np.linspace(0, idx.size - 1, n).astype(int)] if idx.size > n else idx


class Localizer:
    def __init__(self, grid: OccupancyGrid, config: LocalizerConfig | None = None, seed: int | None = 0) -> None:
        self.grid = grid
        self.config = config or LocalizerConfig()
        self.rng = np.random.default_rng(seed)
        c = self.config
        self.field = LikelihoodField(grid, c.sigma_hit, c.z_hit, c.z_rand, c.range_max, c.sigma_free,
                                     c.likelihood_max_dist, c.field_upsample, c.free_space_weight)
        self._free = (~grid.occupied & ~grid.unknown).ravel()
        self._lock = threading.RLock()
        self.particles = np.zeros((c.num_particles, 3))
        self.weights = np.full(c.num_particles, 1.0 / c.num_particles)
        self._correction = Pose2D()        # map <- odom
        self._last_odom: Pose2D | None = None
        self._last_update_t = -math.inf
        self._updates = 0
        self.initialized = False

    # --- public -------------------------------------------------------------------------
    def set_initial_pose(self, pose: Pose2D, odom: Pose2D, std_xy: float | None = None,
                         std_theta: float | None = None) -> None:
        """Spread the particles around `pose` (map frame) while odometry reads `odom`."""
        c = self.config
        sxy = c.init_std_xy if std_xy is None else std_xy
        sth = c.init_std_theta if std_theta is None else std_theta
        n = c.num_particles
        with self._lock:
            self.particles = np.column_stack([
                pose.x + self.rng.normal(0, sxy, n), pose.y + self.rng.normal(0, sxy, n),
                pose.theta + self.rng.normal(0, sth, n)])
            self.particles[0] = (pose.x, pose.y, pose.theta)
            self.weights = np.full(n, 1.0 / n)
            self._correction = compose(pose, inverse(odom))
            self._last_odom = odom
            self._last_update_t = -math.inf
            self.initialized = True

    def pose(self, odom: Pose2D) -> Pose2D:
        """The map-frame estimate for the current odometry reading."""
        if self.config.mode == "odometry":
            return odom
        with self._lock:
            return compose(self._correction, odom)

    def spread(self) -> float:
        """Weighted std dev of the particles' positions (m): how sure the filter is."""
        with self._lock:
            w = self.weights
            mx, my = np.average(self.particles[:, 0], weights=w), np.average(self.particles[:, 1], weights=w)
            return float(math.sqrt(np.average((self.particles[:, 0] - mx) ** 2 + (self.particles[:, 1] - my) ** 2,
                                              weights=w)))

    def update(self, odom: Pose2D, scan: LaserScan | None, now: float, min_d: float | None = None) -> bool:
        """Motion update from odometry, then (when moved enough, or periodically while
        unconverged) a measurement update and resampling; True if the filter ran. `min_d`
        overrides `update_min_d` (a second sensor's scan between two laser scans)."""
        c = self.config
        if c.mode == "odometry":
            return False
        if not self.initialized:
            self.set_initial_pose(odom, odom)
        with self._lock:
            last = self._last_odom
            delta = compose(inverse(last), odom) if last is not None else Pose2D()
            min_d = c.update_min_d if min_d is None else min_d
            moved = math.hypot(delta.x, delta.y) >= min_d or abs(delta.theta) >= c.update_min_a
            unsure = now - self._last_update_t >= c.update_period_s and self.spread() > c.converged_std_xy
            if not (moved or unsure) or scan is None or not self._has_returns(scan):
                # a scan without a return in range cannot correct anything, and a motion update
                # for it would only add the motion model's noise (the depth camera in the start
                # hall sees nothing within 3.5 m: each of its frames, every 1 cm of motion, spread
                # the particles along the heading, which no laser there constrains); the motion is
                # applied with the next scan that can weigh it
                return False
            self._motion(delta)
            self._last_odom = odom
            self._measure(scan)
            self._updates += 1
            # the estimate from the weighted cloud, before resampling: the resampled one carries
            # the draw's noise, and with the likelihood flat at the cm scale the estimate then
            # wandered ~1 cm per dozen updates at rest (issue 15: 1-2 cm after four short moves)
            est = self._estimate()
            # a converged cloud is drawn again only when half its weight is gone (0.5 N, the
            # textbook selective rule; 0.7 N while converging, which a cloud started 30 cm off
            # needs): where the scan barely constrains a direction (the start hall's lasers see
            # one wall), each draw moved the cloud along it, 1-2.5 cm over four short moves
            neff_min = 0.7 if self.spread() > c.converged_std_xy else 0.5
            if self._updates % c.resample_interval == 0 and self._neff() < neff_min * len(self.weights):
                self._resample()
            self._correction = compose(est, inverse(odom))
            self._last_update_t = now
            return True

    @staticmethod
    def _has_returns(scan: LaserScan) -> bool:
        r = np.asarray(scan.ranges, dtype=np.float64)
        return bool(np.any(np.isfinite(r) & (r >= scan.range_min) & (r < scan.range_max)))

    # --- filter steps ---------------------------------------------------------------------
    def _motion(self, d: Pose2D) -> None:
        """Omni-base odometry model (AMCL's 'omni'): noise grows with translation and rotation."""
        c = self.config
        n = len(self.particles)
        trans = math.hypot(d.x, d.y)
        sd_t = c.alpha_trans * trans + 0.002
        sd_r = c.alpha_rot * abs(d.theta) + c.alpha_trans_rot * trans + 0.002
        dx = d.x + self.rng.normal(0, sd_t, n)
        dy = d.y + self.rng.normal(0, sd_t, n)
        dth = d.theta + self.rng.normal(0, sd_r, n)
        th = self.particles[:, 2]
        ct, st = np.cos(th), np.sin(th)
        self.particles[:, 0] += ct * dx - st * dy
        self.particles[:, 1] += st * dx + ct * dy
        self.particles[:, 2] = (th + dth + np.pi) % (2 * np.pi) - np.pi

    def _measure(self, scan: LaserScan) -> None:
        """Likelihood field on the beam ends, plus free space along every beam: a beam that
        returned at r (or nothing within range) says no wall lies on it before r. The K
        free-space samples of all beams are one gather from the free-space table, the beam ends
        one bilinear read of the signed wall distance, so the cost is a few numpy passes over
        N x B x (K+1)."""
        c = self.config
        ranges = np.asarray(scan.ranges, dtype=np.float64)
        hit = np.isfinite(ranges) & (ranges >= scan.range_min) & (ranges < scan.range_max)
        beams = _spread(np.nonzero(hit | np.isposinf(ranges))[0], c.max_beams)
        if not hit[beams].any():
            return
        k = c.free_space_samples if c.free_space_weight > 0 else 0
        r = np.where(hit[beams], ranges[beams], scan.range_max)
        end = np.maximum(r - c.free_space_margin - scan.range_min, 0.0)
        dist = np.empty((beams.size, k + 1), dtype=np.float32)
        dist[:, :k] = scan.range_min + end[:, None] * (np.arange(1, k + 1) / max(k, 1))[None, :]
        dist[:, k] = np.where(hit[beams], r, 0.0)
        p = self.particles.astype(np.float32)
        ang = p[:, 2:3] + (scan.angle_min + scan.angle_increment * beams).astype(np.float32)[None, :]
        xs = p[:, 0, None, None] + dist[None] * np.cos(ang)[:, :, None]
        ys = p[:, 1, None, None] + dist[None] * np.sin(ang)[:, :, None]
        score = self.field.free[self.field.index(xs[:, :, :k], ys[:, :, :k])].sum(axis=(1, 2), dtype=np.float64)
        ends = self.field.hit_loglik(xs[:, :, k], ys[:, :, k])          # beams without a return: nothing
        score += (ends * hit[beams][None, :]).sum(axis=1, dtype=np.float64)
        # annealing: while the cloud is still spread out, a flatter likelihood keeps the
        # hypotheses near the truth alive instead of locking onto the first good-looking one
        score *= c.beam_temperature * min(1.0, (c.converged_std_xy / max(self.spread(), 1e-6)) ** 2)
        # particles inside walls or outside the free space are implausible
        pr, pc = self.grid.world_to_cells(self.particles[:, 0], self.particles[:, 1])
        pin = (pr >= 0) & (pr < self.grid.height) & (pc >= 0) & (pc < self.grid.width)
        free = np.zeros(len(p), dtype=bool)
        free[pin] = self._free[pr[pin] * self.grid.width + pc[pin]]
        score[~free] -= 50.0
        logw = np.log(np.maximum(self.weights, 1e-300)) + score
        logw -= logw.max()
        w = np.exp(logw)
        self.weights = w / w.sum()

    def _neff(self) -> float:
        return float(1.0 / np.sum(self.weights ** 2))

    def _resample(self) -> None:
        """Low-variance (systematic) resampling, to an adaptive count: `num_particles` while the
        cloud is spread out, `min_particles` once it has converged (the filter's cost is linear
        in the count, and a tight cloud needs few samples)."""
        c = self.config
        n_old = len(self.weights)
        n = c.num_particles if self.spread() > c.converged_std_xy else min(c.min_particles, c.num_particles)
        positions = (self.rng.random() + np.arange(n)) / n
        idx = np.searchsorted(np.cumsum(self.weights), positions)
        self.particles = self.particles[np.minimum(idx, n_old - 1)].copy()
        self.weights = np.full(n, 1.0 / n)

    def _estimate(self) -> Pose2D:
        """Weighted mean of the dominant cluster: a mean-shift from the heaviest particle, so a
        few stray hypotheses (or a second mode while converging) do not drag the pose."""
        w, p = self.weights, self.particles
        centre = p[int(np.argmax(w)), :2]
        for _ in range(3):
            near = np.hypot(p[:, 0] - centre[0], p[:, 1] - centre[1]) <= self.config.cluster_radius
            wn = w * near
            if wn.sum() <= 0:
                wn = w
            centre = np.array([np.average(p[:, 0], weights=wn), np.average(p[:, 1], weights=wn)])
        th = math.atan2(np.average(np.sin(p[:, 2]), weights=wn), np.average(np.cos(p[:, 2]), weights=wn))
        return Pose2D(float(centre[0]), float(centre[1]), float(th))
