"""The real-time scan matcher: point-to-line ICP (Censi's PL-ICP, Gauss-Newton) of the scan's
returns against the dense wall points of the nearby nodes, with the odometry prediction as a
Gaussian prior in the same least-squares problem.

Point-to-line residuals act only along each wall's normal, so along a corridor (or a wall seen
alone) the scan says nothing and the odometry prior decides — a correlative search on a
likelihood field there snaps the pose to where the old scans' points ended, and the estimate
lags the robot (measured: 30 cm over the lab's 2.6 m entrance hall). Returns without a target
within `max_dist` (a wall seen for the first time) are left out, not pulled."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree


@dataclass
class IcpTarget:
    points: np.ndarray     # (K, 2) map frame
    normals: np.ndarray    # (K, 2) unit, 0 for lone returns (never used as targets)
    tree: cKDTree
    spread: np.ndarray | None = None   # (K,) m: each point's own spread beyond the lasers' (depth chords)

    @staticmethod
    def build(points: np.ndarray, normals: np.ndarray, spread: np.ndarray | None = None) -> "IcpTarget | None":
        ok = np.hypot(normals[:, 0], normals[:, 1]) > 0.5
        if ok.sum() < 3:
            return None
        return IcpTarget(points[ok], normals[ok], cKDTree(points[ok]), None if spread is None else spread[ok])


@dataclass
class IcpResult:
    pose: np.ndarray
    inliers: int
    iterations: int
    info: np.ndarray       # (3, 3) information of the scan term alone


def icp(target: IcpTarget, points: np.ndarray, guess: np.ndarray, prior_info: np.ndarray,
        sigma: float = 0.02, max_dist: float = 0.15, huber: float = 0.03, iterations: int = 12,
        normals: np.ndarray | None = None, min_cos: float = 0.85, spread: np.ndarray | None = None) -> IcpResult:
    """Pose of robot-frame `points` near `guess`, minimising Σ ρ(n·(R p + t − q))/σ² + prior.
    With the points' own `normals`, a pair whose normals differ by more than acos(min_cos) is
    not a match (a jamb's face against the end of a wall, one wall of a corner against the
    other), and lone returns (normal 0) are left out. A pair's σ² is sigma² plus the return's
    and the target point's own `spread`² (the depth laser's returns: weighed less)."""
    pose = np.asarray(guess, dtype=np.float64).copy()
    if spread is None:
        spread = np.zeros(len(points))
    if normals is not None:
        keep = np.hypot(normals[:, 0], normals[:, 1]) > 0.5
        points, normals, spread = points[keep], normals[keep], spread[keep]
    info_scan = np.zeros((3, 3))
    inliers, it = 0, 0
    for it in range(1, iterations + 1):
        c, s = np.cos(pose[2]), np.sin(pose[2])
        wp = np.stack([pose[0] + c * points[:, 0] - s * points[:, 1], pose[1] + s * points[:, 0] + c * points[:, 1]], axis=1)
        dist, idx = target.tree.query(wp, distance_upper_bound=max_dist)
        ok = np.isfinite(dist)
        if normals is not None:
            rn = np.stack([c * normals[:, 0] - s * normals[:, 1], s * normals[:, 0] + c * normals[:, 1]], axis=1)
            tn = target.normals[np.where(ok, idx, 0)]
            ok &= np.abs(np.einsum("ij,ij->i", rn, tn)) >= min_cos
        inliers = int(ok.sum())
        if inliers < 3:
            break
        n = target.normals[idx[ok]]
        q = target.points[idx[ok]]
        p = points[ok]
        r = np.einsum("ij,ij->i", n, wp[ok] - q)
        dp = np.stack([-s * p[:, 0] - c * p[:, 1], c * p[:, 0] - s * p[:, 1]], axis=1)   # d(R p)/dθ
        J = np.stack([n[:, 0], n[:, 1], np.einsum("ij,ij->i", n, dp)], axis=1)
        var = sigma ** 2 + spread[ok] ** 2
        if target.spread is not None:
            var = var + target.spread[idx[ok]] ** 2
        w = np.where(np.abs(r) <= huber, 1.0, huber / np.maximum(np.abs(r), 1e-12)) / var
        info_scan = (J * w[:, None]).T @ J
        g = (J * w[:, None]).T @ r
        e = pose - guess
        e[2] = np.arctan2(np.sin(e[2]), np.cos(e[2]))
        H = info_scan + prior_info
        delta = -np.linalg.solve(H, g + prior_info @ e)
        pose = pose + delta
        pose[2] = np.arctan2(np.sin(pose[2]), np.cos(pose[2]))
        if abs(delta[0]) < 1e-4 and abs(delta[1]) < 1e-4 and abs(delta[2]) < 1e-4:
            break
    return IcpResult(pose, inliers, it, info_scan)


def close_returns(target: IcpTarget, points: np.ndarray, normals: np.ndarray, pose: np.ndarray,
                  tol: float, min_cos: float = 0.85) -> int:
    """How many returns lie within `tol` of a target wall along its normal (and within
    2·tol of a target point, normals compatible) at `pose`: the fit criterion the heading
    restarts are compared by (no prior in it)."""
    keep = np.hypot(normals[:, 0], normals[:, 1]) > 0.5
    points, normals = points[keep], normals[keep]
    if not len(points):
        return 0
    c, s = np.cos(pose[2]), np.sin(pose[2])
    wp = np.stack([pose[0] + c * points[:, 0] - s * points[:, 1], pose[1] + s * points[:, 0] + c * points[:, 1]], axis=1)
    dist, idx = target.tree.query(wp, distance_upper_bound=2 * tol)
    ok = np.isfinite(dist)
    if not ok.any():
        return 0
    i = np.where(ok, idx, 0)
    rn = np.stack([c * normals[:, 0] - s * normals[:, 1], s * normals[:, 0] + c * normals[:, 1]], axis=1)
    tn = target.normals[i]
    r = np.abs(np.einsum("ij,ij->i", tn, wp - target.points[i]))
    ok &= (np.abs(np.einsum("ij,ij->i", rn, tn)) >= min_cos) & (r <= tol)
    return int(ok.sum())


def few_return_heading(target: IcpTarget, points: np.ndarray, normals: np.ndarray, guess: np.ndarray,
                       window: float, step: float, tol: float, min_returns: int, max_width: float) -> float | None:
    """The heading of a scan with too few returns for ICP (a big room's middle, a turn in place),
    the position kept at `guess`: the headings within ±`window` at which *every* return on a
    wall chord lies within `tol` of a known wall; None unless there are `min_returns` such
    returns and those headings form one interval at most `max_width` wide (its centre is taken).
    One return that fits no known wall (a wall seen for the first time) vetoes the correction: a
    few returns of a new wall paired with an old one turned the heading wrong (seventh round)."""
    n = int((np.hypot(normals[:, 0], normals[:, 1]) > 0.5).sum())
    if n < min_returns:
        return None
    k = np.arange(-int(round(window / step)), int(round(window / step)) + 1)
    fits = np.array([close_returns(target, points, normals, np.array([guess[0], guess[1], guess[2] + i * step]), tol)
                     for i in k])
    full = np.flatnonzero(fits == n)
    if not len(full) or full[-1] - full[0] + 1 != len(full) or (len(full) - 1) * step > max_width:
        return None
    return float(guess[2] + k[full].mean() * step)
