"""What one pose-graph node keeps of a scan: the returns (robot frame) and the beams that
returned nothing (free space up to the clearing range), as float arrays."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from server.backends.base import LaserScan, Pose2D


@dataclass
class ScanPoints:
    hits: np.ndarray      # (N, 2) robot frame, metres
    misses: np.ndarray    # (M, 2) robot frame: end of a beam without a return (clears only)
    dense: np.ndarray     # (K, 2) the returns plus points every DENSE_STEP on the segment between
                          # neighbouring returns (a wall between two beams): what the matcher's
                          # target field and the occupied cells are drawn from
    normals: np.ndarray   # (K, 2) unit normal of each dense point's segment (0, 0: a lone return)
    hit_normals: np.ndarray | None = None   # (N, 2) normal at each return (from its neighbours; 0: lone)
    # (N,) / (K,) each point's spread about its wall beyond the lasers' (m; 0 for the lasers): the
    # depth virtual laser's returns lie farther off (its angle bins), so the matcher weighs them less
    hit_spread: np.ndarray | None = None
    dense_spread: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.hit_spread is None:
            self.hit_spread = np.zeros(len(self.hits))
        if self.dense_spread is None:
            self.dense_spread = np.zeros(len(self.dense))

    @staticmethod
    def empty() -> "ScanPoints":
        return ScanPoints(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2)))

    def merged(self, other: "ScanPoints") -> "ScanPoints":
        return ScanPoints(np.vstack([self.hits, other.hits]), np.vstack([self.misses, other.misses]),
                          np.vstack([self.dense, other.dense]), np.vstack([self.normals, other.normals]),
                          np.vstack([self.hit_normals, other.hit_normals]),
                          np.concatenate([self.hit_spread, other.hit_spread]),
                          np.concatenate([self.dense_spread, other.dense_spread]))

    def with_spread(self, floor: float, per_m: float) -> "ScanPoints":
        """The same points, each with the spread floor + per_m · its range from the robot."""
        self.hit_spread = floor + per_m * np.hypot(self.hits[:, 0], self.hits[:, 1])
        self.dense_spread = floor + per_m * np.hypot(self.dense[:, 0], self.dense[:, 1])
        return self


DENSE_STEP = 0.01     # m between the points drawn on a segment
MAX_GAP = 0.3         # m: neighbouring returns farther apart than this are not joined (door edges)


MAX_BEND = math.radians(20)   # neighbouring chords bending more than this meet at a corner / depth jump


def _chords(beam_pts: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """Which chords between neighbouring beams lie on a wall: both returns valid, closer than
    MAX_GAP, and collinear (within MAX_BEND) with a neighbouring chord — a chord that stands
    alone joins two different surfaces (a wall and a jamb face, a corner) at a wrong angle."""
    n = len(beam_pts)
    if n < 2:
        return np.zeros(0, dtype=bool)
    d = beam_pts[1:] - beam_pts[:-1]
    gap = np.hypot(d[:, 0], d[:, 1])
    ok = valid[1:] & valid[:-1] & (gap < MAX_GAP) & (gap > 1e-9)
    ang = np.arctan2(d[:, 1], d[:, 0])
    bend = np.abs(np.angle(np.exp(1j * (ang[1:] - ang[:-1]))))
    straight = ok[1:] & ok[:-1] & (bend < MAX_BEND)     # chord k and k+1 continue each other
    has = np.zeros(len(ok), dtype=bool)
    has[:-1] |= straight
    has[1:] |= straight
    return ok & has


def densify(beam_pts: np.ndarray, valid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Returns plus points every DENSE_STEP on the wall chords between neighbouring returns,
    with the chords' normals (0 for the returns themselves). (The lasers have 4.3 degrees
    between beams: 19 cm on a wall 2.5 m away, so a new scan's returns fall between the old
    ones; a target of bare points would pull each match along the wall towards them.)"""
    pts = beam_pts[valid]
    chord = _chords(beam_pts, valid)
    a, b = beam_pts[:-1][chord], beam_pts[1:][chord]
    if not len(a):
        return pts, np.zeros_like(pts)
    gap = np.hypot(*(b - a).T)
    n = np.maximum(np.ceil(gap / DENSE_STEP).astype(np.int64), 1)
    seg = np.repeat(np.arange(len(n)), n)
    t = ((np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n)) / n[seg])[:, None]
    tangent = (b - a) / gap[:, None]
    normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=1)
    return np.vstack([pts, a[seg] + (b[seg] - a[seg]) * t]), np.vstack([np.zeros_like(pts), normal[seg]])


def scan_to_points(scan: LaserScan | None, clear_range: float) -> ScanPoints:
    """Returns and no-return beam ends of `scan` (NaN beams — not measured — are dropped).
    Ranges are rounded to float32 first, as a recording stores them (sensor_msgs/LaserScan), so
    the online and the offline (replayed) map see bit-identical input."""
    if scan is None or not scan.ranges:
        return ScanPoints.empty()
    r = np.asarray(scan.ranges, dtype=np.float32).astype(np.float64)
    a = scan.angle_min + scan.angle_increment * np.arange(len(r))
    hit = np.isfinite(r) & (r >= scan.range_min) & (r < scan.range_max - 1e-3)
    miss = np.isposinf(r) | (np.isfinite(r) & (r >= scan.range_max - 1e-3))
    reach = min(clear_range, scan.range_max)
    rr = np.where(hit, r, 0.0)
    beam_pts = np.stack([rr * np.cos(a), rr * np.sin(a)], axis=1)
    misses = np.stack([reach * np.cos(a[miss]), reach * np.sin(a[miss])], axis=1)
    dense, normals = densify(beam_pts, hit)
    return ScanPoints(beam_pts[hit], misses, dense, normals, hit_normals(beam_pts, hit))


def hit_normals(beam_pts: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """Unit normal at each return, from the wall chords it ends (their mean direction); 0 for
    a return on no wall chord (lone, or at a corner / depth jump: not matched)."""
    n = len(beam_pts)
    normal = np.zeros_like(beam_pts)
    chord = _chords(beam_pts, valid)
    if len(chord):
        d = beam_pts[1:] - beam_pts[:-1]
        u = np.where(chord[:, None], d / np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-9)[:, None], 0.0)
        t = np.zeros_like(beam_pts)
        t[:-1] += u
        t[1:] += u
        length = np.hypot(t[:, 0], t[:, 1])
        ok = length > 0.5
        normal[ok] = np.stack([-t[ok, 1], t[ok, 0]], axis=1) / length[ok, None]
    return normal[valid]


def points_field(points: np.ndarray, centre: np.ndarray, half: float, res: float,
                 sigma: float) -> tuple[np.ndarray, np.ndarray]:
    """exp(-d²/2σ²) of the distance to the nearest of the map-frame `points`, on a square
    window of `half` m around `centre` at `res` (finer than the map: the points keep their
    sub-cell positions); returns (field, origin xy of the window)."""
    from scipy import ndimage
    n = int(math.ceil(half / res))
    origin = np.asarray(centre[:2], dtype=np.float64) - n * res
    occ = np.zeros((2 * n, 2 * n), dtype=bool)
    if len(points):
        cr = np.floor((points - origin) / res).astype(np.int64)
        ok = (cr[:, 0] >= 0) & (cr[:, 1] >= 0) & (cr[:, 0] < 2 * n) & (cr[:, 1] < 2 * n)
        occ[cr[ok, 1], cr[ok, 0]] = True
    if not occ.any():
        return np.zeros(occ.shape, dtype=np.float32), origin
    d = ndimage.distance_transform_edt(~occ) * res
    return np.exp(-0.5 * (d / sigma) ** 2).astype(np.float32), origin


def rotate(vectors: np.ndarray, theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.stack([c * vectors[:, 0] - s * vectors[:, 1], s * vectors[:, 0] + c * vectors[:, 1]], axis=1)


def transform(points: np.ndarray, pose: Pose2D | np.ndarray) -> np.ndarray:
    """Robot-frame points (N, 2) into the map frame at `pose`."""
    x, y, th = (pose.x, pose.y, pose.theta) if isinstance(pose, Pose2D) else pose
    c, s = math.cos(th), math.sin(th)
    return np.stack([x + c * points[:, 0] - s * points[:, 1], y + s * points[:, 0] + c * points[:, 1]], axis=1)
