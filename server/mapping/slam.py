"""2D laser SLAM (the paper's gmapping, done as a graph SLAM like Cartographer): each scan is
matched against the map built so far (correlative matcher, odometry as the prediction and
prior); every `keyframe_d` of motion the scan becomes a pose-graph node and is ray-cast into
the grid; old nodes near the current one are tried as loop closures (the scan matched against
the submap of the old node's neighbours, in a wide window); an accepted closure is added to the
graph, gtsam re-optimises all poses and the grid is re-rendered from them.

The same `Slam.add(Observation)` runs online (server/mapping/session.py) and offline from a
recording (`python -m server.mapping`), so both give the same poses."""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from server.mapping.config import MappingConfig
from server.mapping.graph import PoseGraph, compose, relative
from server.mapping.grid import LogOddsGrid
from server.mapping.icp import IcpTarget, close_returns, few_return_heading, icp
from server.mapping.loops import search
from server.mapping.observation import Observation  # noqa: F401  (re-exported: session, simdrive)
from server.mapping.scans import ScanPoints, rotate, scan_to_points, transform


def as_recorded(pose) -> np.ndarray:
    """The pose as a recording gives it back (theta through the quaternion z = sin θ/2, w = cos θ/2
    of nav_msgs/Odometry): online SLAM takes the same input as the offline rebuild, bit for bit —
    a 1e-16 rad difference flipped a loop-closure decision and put the two 7 cm apart."""
    x, y, th = (float(v) for v in pose)
    return np.array([x, y, 2 * math.atan2(math.sin(th / 2), math.cos(th / 2))])


def target_nodes(poses: np.ndarray, travel: np.ndarray, guess: np.ndarray, radius: float, span_m: float) -> np.ndarray:
    """The nodes the real-time matcher's target is made of: within `radius` of the prediction
    and, with `span_m` > 0, within `span_m` of trajectory back from the newest (its own pass: a
    revisit matched against the old map by the front end snaps onto it at the front end's
    heading error, and the closures then confirm that instead of correcting it)."""
    near = np.hypot(poses[:, 0] - guess[0], poses[:, 1] - guess[1]) <= radius
    if span_m > 0:
        near &= travel[-1] - travel <= span_m
    return np.flatnonzero(near)


@dataclass
class Node:
    stamp: float
    points: ScanPoints
    odom: np.ndarray
    travel: float                          # m of trajectory from the first node
    true_pose: tuple[float, float, float] | None = None
    step_var: tuple[float, float] = (0.0, 0.0)   # xy (m²), theta (rad²) of the step from the previous node
    # the scans between this node and the next: (pose relative to the node, points); they fill
    # the grid (and move with the node after an optimisation) but are not matched against, so
    # matching errors accumulate once per node, not once per scan
    attached: list[tuple[np.ndarray, ScanPoints]] = field(default_factory=list)
    online: np.ndarray | None = None       # the estimate when the node was made (diagnosis: front end vs optimiser)


@dataclass
class SlamStats:
    scans: int = 0
    matched: int = 0
    match_ms: list[float] = field(default_factory=list)
    loop_ms: list[float] = field(default_factory=list)
    optimise_ms: list[float] = field(default_factory=list)
    rebuild_ms: list[float] = field(default_factory=list)
    loop_tries: int = 0
    heading_restarts: int = 0         # scans whose match came from a heading restart (matcher.heading_starts)
    depth_used: int = 0               # observations whose depth scan was merged
    few_matched: int = 0              # scans with too few returns for ICP whose heading a few-return search set
    loop_corrections_m: list[float] = field(default_factory=list)
    loop_offsets_m: list[float] = field(default_factory=list)   # accepted closures: match vs the estimate


class Slam:
    def __init__(self, config: MappingConfig, initial_pose: tuple[float, float, float]) -> None:
        self.config = config
        self.initial_pose = as_recorded(initial_pose)
        self.grid = LogOddsGrid(config.grid, (float(initial_pose[0]), float(initial_pose[1])))
        self.graph = PoseGraph(config.graph)
        self.nodes: list[Node] = []
        self.poses = np.zeros((0, 3))      # node poses (optimised after each closure)
        self.pose = self.initial_pose.copy()   # current estimate (latest scan)
        self._odom_at_pose: np.ndarray | None = None
        self.stats = SlamStats()
        self._target: tuple | None = None
        self._rendered = np.zeros((0, 3))   # node poses the grid was drawn with
        self._field_version = 0
        # xy (m²) and theta (rad²) variance of the estimate against the map around it: grows by the
        # odometry model's per scan, shrinks where a scan pins the pose; a node's step variance is
        # its growth since the previous node (a blind stretch's drift, none where walls were seen)
        self._var = np.zeros(2)
        self._var_at_node = np.zeros(2)
        self.cum_var_xy = np.zeros(0)      # per node: the sum of the step variances from the first

    # -- input --------------------------------------------------------------------------
    def points(self, obs: Observation) -> ScanPoints:
        c = self.config
        pts = scan_to_points(obs.scan, c.max_range_insert) if c.use_laser else ScanPoints.empty()
        # the depth scan only when it was rendered at this scan's stamp (the sim caches it for
        # 0.2 s: an older one would be drawn at the wrong pose)
        if c.use_depth and obs.depth is not None and abs(obs.depth.stamp - obs.stamp) < 1e-6:
            d = scan_to_points(obs.depth, c.max_range_insert).with_spread(c.matcher.depth_spread,
                                                                          c.matcher.depth_spread_per_m)
            # its no-return columns do not clear: a depth camera returns nothing for a wall
            # nearer than its range_min (0.4 m) too, and clearing 3 m there drew free space
            # through the wall (frontiers outside the building); the front laser clears ahead
            d.misses = d.misses[:0]
            pts = pts.merged(d)
            self.stats.depth_used += 1
        return pts

    def pose_for_odom(self, odom: tuple[float, float, float]) -> np.ndarray:
        """The map-frame pose now, from the latest estimate and the odometry since."""
        if self._odom_at_pose is None:
            return self.pose.copy()
        return compose(self.pose, relative(self._odom_at_pose, np.asarray(odom, dtype=np.float64)))

    def add(self, obs: Observation) -> bool:
        """Process one observation; True if it became a node."""
        c = self.config
        odom = as_recorded(obs.odom)
        pts = self.points(obs)
        self.stats.scans += 1
        if not self.nodes:
            self.pose = self.initial_pose.copy()
            self._odom_at_pose = odom
            self._add_node(obs, pts, odom, None)
            return True
        assert self._odom_at_pose is not None
        delta = relative(self._odom_at_pose, odom)
        if math.hypot(delta[0], delta[1]) < c.match_min_d and abs(delta[2]) < c.match_min_d:
            return False
        guess = compose(self.pose, delta)
        pose = guess
        dist = math.hypot(delta[0], delta[1])
        g = c.graph
        var = self._var + np.array([g.odom_noise ** 2 * dist, g.odom_noise ** 2 * (dist + abs(delta[2]))])
        if len(pts.hits) >= c.matcher.min_points:
            t0 = time.perf_counter()
            target = self._local_target(guess)
            if target is not None:
                mc = c.matcher
                sxy = mc.odom_sigma_xy + mc.odom_sigma_per_m * dist
                sth = mc.odom_sigma_theta + mc.odom_sigma_per_m * (dist + abs(delta[2]))
                # the step's spread plus the estimate's own (an EKF's prediction): after a blind
                # stretch the first walls seen again may correct what the odometry drifted
                # (capped: after a spin in an empty hall the prior would let a few returns turn it freely)
                extra = np.minimum(self._var, np.array([mc.prior_cap_xy, mc.prior_cap_theta]) ** 2)
                prior = 1.0 / (np.array([sxy ** 2, sxy ** 2, sth ** 2]) + mc.prior_from_var * extra[[0, 0, 1]])
                res = self._match(target, pts, guess, np.diag(prior))
                pose = res.pose
                self.stats.matched += 1
                # the scan's information where it pins the pose (a corridor: only across it)
                info = res.info * g.scan_info_scale
                var = 1.0 / (1.0 / np.maximum(var, 1e-12) + np.array([np.linalg.eigvalsh(info[:2, :2]).min(), info[2, 2]]))
            self.stats.match_ms.append((time.perf_counter() - t0) * 1000)
        elif c.matcher.few_min > 0 and len(pts.hits) >= c.matcher.few_min:
            pose = self._few_return_pose(pts, guess)
        self.pose, self._odom_at_pose = pose, odom
        self._var = var
        last = self.poses[-1]
        step = relative(last, pose)
        if math.hypot(step[0], step[1]) >= c.keyframe_d or abs(step[2]) >= c.keyframe_a:
            self._add_node(obs, pts, odom, step)
            return True
        self.nodes[-1].attached.append((step, pts))
        # drawn in even while the grid awaits a re-render (dirty): a reader that takes the grid
        # as it stands (the explorer, between re-renders) sees what was just scanned
        self.grid.insert(pose[None, :], [pts])
        return False

    def _match(self, target: IcpTarget, pts: ScanPoints, guess: np.ndarray, prior: np.ndarray):
        """ICP from the prediction; with `heading_starts`, also from headings either side of it
        (the prior moved with them), and a restart is taken only when clearly more returns fit
        their walls: ICP pairs only returns within `icp_max_dist`, so a heading a few degrees off
        (after a blind turn) keeps the far returns unpaired and is never corrected by them."""
        mc = self.config.matcher
        res = icp(target, pts.hits, guess, prior, sigma=mc.icp_sigma, max_dist=mc.icp_max_dist, normals=pts.hit_normals,
                  spread=pts.hit_spread)
        if mc.heading_starts <= 0:
            return res
        base = close_returns(target, pts.hits, pts.hit_normals, res.pose, mc.restart_tol)
        need, best = max(base * mc.restart_gain, base + mc.restart_extra), res
        for k in range(1, mc.heading_starts + 1):
            for sign in (-1.0, 1.0):
                start = guess + np.array([0.0, 0.0, sign * k * mc.heading_step])
                alt = icp(target, pts.hits, start, prior, sigma=mc.icp_sigma, max_dist=mc.icp_max_dist,
                          normals=pts.hit_normals, spread=pts.hit_spread)
                n = close_returns(target, pts.hits, pts.hit_normals, alt.pose, mc.restart_tol)
                if n >= need:
                    need, best = n + 1e-9, alt
        if best is not res:
            self.stats.heading_restarts += 1
        return best

    def _few_return_pose(self, pts: ScanPoints, guess: np.ndarray) -> np.ndarray:
        """The prediction with its heading from the few returns (all on known walls), if they
        decide it (matcher.few_min); the variance is left as the odometry's (a few returns)."""
        mc = self.config.matcher
        target = self._local_target(guess)
        if target is None:
            return guess
        th = few_return_heading(target, pts.hits, pts.hit_normals, guess, mc.few_window, mc.few_step, mc.few_tol,
                                mc.few_min, mc.few_max_width)
        if th is None:
            return guess
        self.stats.few_matched += 1
        return np.array([guess[0], guess[1], math.atan2(math.sin(th), math.cos(th))])

    def _local_target(self, guess: np.ndarray) -> IcpTarget | None:
        """The real-time matcher's target: the dense wall points of every node within
        `submap_radius` (old ones too: a revisit matches the old map), rebuilt when a node is
        added, the graph re-optimised, or the robot moved 0.4 m from where it was built."""
        mc = self.config.matcher
        cached = self._target
        if cached is not None and cached[1] == self._field_version and \
                math.hypot(guess[0] - cached[2][0], guess[1] - cached[2][1]) < 0.4:
            return cached[0]
        travel = np.array([n.travel for n in self.nodes])
        near = [i for i in target_nodes(self.poses, travel, guess, mc.submap_radius, mc.local_span_m)
                if len(self.nodes[i].points.dense)]
        target = None
        if near:
            pts = np.vstack([transform(self.nodes[i].points.dense, self.poses[i]) for i in near])
            nrm = np.vstack([rotate(self.nodes[i].points.normals, self.poses[i][2]) for i in near])
            spread = np.concatenate([self.nodes[i].points.dense_spread for i in near])
            target = IcpTarget.build(pts, nrm, spread if spread.any() else None)
        self._target = (target, self._field_version, guess[:2].copy())
        return target

    def _add_node(self, obs: Observation, pts: ScanPoints, odom: np.ndarray, step: np.ndarray | None) -> None:
        travel = 0.0 if not self.nodes else self.nodes[-1].travel + float(math.hypot(step[0], step[1]))
        grown = np.maximum(self._var - self._var_at_node, 0.0)
        self._var_at_node = self._var.copy()
        var = (float(grown[0]), float(grown[1]))
        self.nodes.append(Node(obs.stamp, pts, odom, travel, obs.true_pose, var, online=self.pose.copy()))
        self.cum_var_xy = np.append(self.cum_var_xy, (self.cum_var_xy[-1] if len(self.cum_var_xy) else 0.0)
                                    + var[0] + 1e-4)   # + (1 cm)² per node: matching errors
        self.graph.add_node(self.pose, step, var)
        self.poses = np.vstack([self.poses, self.pose[None, :]])
        self._rendered = np.vstack([self._rendered, self.pose[None, :]])
        self._field_version += 1
        self.grid.insert(self.pose[None, :], [pts])
        k = len(self.nodes) - 1
        if k > 0 and k % max(self.config.loop.every_nodes, 1) == 0:
            self._try_loops(k)

    # -- loop closure --------------------------------------------------------------------
    def _try_loops(self, k: int) -> None:
        t0 = time.perf_counter()
        nodes = self.nodes
        tried = search(k, [n.points.hits for n in nodes], [n.points.dense for n in nodes], self.poses,
                       np.array([n.travel for n in nodes]), self.cum_var_xy, self.config.loop,
                       self.config.matcher, self.config.max_range_insert)
        if tried is None:
            return
        self.stats.loop_tries += 1
        self.stats.loop_ms.append((time.perf_counter() - t0) * 1000)
        if tried.closure is not None:
            self.stats.loop_offsets_m.append(tried.offset)
            self.graph.add_loop(tried.closure)
            self._optimise()

    def _optimise(self) -> None:
        before_last = self.poses[-1].copy()
        old = self.poses.copy()
        new = self.graph.optimise()
        self.stats.optimise_ms.append(self.graph.last_optimise_ms)
        self.stats.loop_corrections_m.append(float(np.max(np.hypot(*(new[:, :2] - old[:, :2]).T))))
        self.poses = new
        self._field_version += 1
        # the current estimate moves with the last node
        self.pose = compose(new[-1], relative(before_last, self.pose))
        # re-rendered when the map is next read (the matcher does not use it), and only when a
        # node moved by more than half a cell since its scans went into the grid
        shift = np.hypot(*(self.poses[:len(self._rendered), :2] - self._rendered[:, :2]).T)
        turn = np.abs(np.angle(np.exp(1j * (self.poses[:len(self._rendered), 2] - self._rendered[:, 2]))))
        if len(shift) and (shift.max() > 0.5 * self.grid.res or turn.max() > 0.01):
            self.grid.dirty = True

    def render_snapshot(self) -> tuple | None:
        """What a re-render needs (cheap; under the caller's lock), or None if the grid is current."""
        if not self.grid.dirty:
            return None
        counts = [len(n.attached) for n in self.nodes]
        return (self._field_version, self.poses.copy(), counts)

    def render(self, snap: tuple) -> LogOddsGrid:
        """A new grid from every scan at the snapshot's node poses (heavy; needs no lock: nodes
        and their attached lists only grow)."""
        t0 = time.perf_counter()
        _, poses, counts = snap
        at, scans = [], []
        for n, p, k in zip(self.nodes, poses, counts):
            at.append(p)
            scans.append(n.points)
            for rel, pts in n.attached[:k]:
                at.append(compose(p, rel))
                scans.append(pts)
        grid = LogOddsGrid(self.config.grid, (float(poses[0][0]), float(poses[0][1])))
        grid.insert(np.array(at), scans)
        self.stats.rebuild_ms.append((time.perf_counter() - t0) * 1000)
        return grid

    def install(self, grid: LogOddsGrid, snap: tuple) -> bool:
        """Swap the rendered grid in (under the caller's lock) unless the poses changed again;
        the scans that arrived meanwhile are drawn into it first."""
        version, poses, counts = snap
        if version != self._field_version - (len(self.nodes) - len(counts)):
            return False
        at, scans = [], []
        for i, n in enumerate(self.nodes):
            k = counts[i] if i < len(counts) else -1
            if k < 0:
                at.append(self.poses[i])
                scans.append(n.points)
            for rel, pts in n.attached[max(k, 0):]:
                at.append(compose(self.poses[i], rel))
                scans.append(pts)
        if scans:
            grid.insert(np.array(at), scans)
        self.grid = grid
        self._rendered = self.poses.copy()
        return True

    def occupancy_grid(self) -> LogOddsGrid:
        """The log-odds grid, re-rendered from the optimised poses if they changed."""
        snap = self.render_snapshot()
        if snap is not None:
            self.install(self.render(snap), snap)
        return self.grid

    # -- output ---------------------------------------------------------------------------
    def trajectory(self) -> list[dict]:
        out = []
        for n, p in zip(self.nodes, self.poses):
            item = {"stamp": float(n.stamp), "x": float(p[0]), "y": float(p[1]), "theta": float(p[2])}
            if n.true_pose is not None:
                item["true_pose"] = {"x": float(n.true_pose[0]), "y": float(n.true_pose[1]), "theta": float(n.true_pose[2])}
            out.append(item)
        return out

    def area_m2(self) -> float:
        """Free area of the grid as it stands (not re-rendered: a status figure, cheap)."""
        return float((self.grid.lo < self.config.grid.free_threshold).sum() * self.grid.res ** 2)
