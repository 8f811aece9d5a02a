"""The real-time matcher's heading restarts (server/mapping/slam.py `_match`, no sim): a room
seen by Pepper's three laser sectors from a pose whose predicted heading is 5 degrees off (a blind turn's odometry drift).
ICP from the prediction pairs only the returns within `icp_max_dist`, so the far walls stay
unpaired and the heading stays off; restarting ICP at headings either side finds the one where
clearly more returns lie on their walls. With the true heading predicted, no restart wins.
A scan with too few returns for ICP gets its heading from `few_return_heading` only when every
return fits a known wall: one return on a wall the map does not have yet vetoes it.""" 
from __future__ import annotations

import math

import numpy as np

from server.mapping.config import MappingConfig
from server.mapping.icp import IcpTarget, close_returns, few_return_heading
from server.mapping.scans import ScanPoints, transform
from server.mapping.slam import Slam

# an 8 x 6 m room: wall points every 1 cm with their normals
_WALLS = [((0, 0), (8, 0)), ((8, 0), (8, 6)), ((8, 6), (0, 6)), ((0, 6), (0, 0))]


def _room():
    pts, nrm = [], []
    for a, b in _WALLS:
        n = int(math.hypot(b[0] - a[0], b[1] - a[1]) * 100) + 1
        seg = np.linspace(a, b, n)
        t = np.subtract(b, a) / math.hypot(b[0] - a[0], b[1] - a[1])
        pts.append(seg)
        nrm.append(np.tile([-t[1], t[0]], (n, 1)))
    return np.vstack(pts), np.vstack(nrm)


def _scan(pose: np.ndarray) -> ScanPoints:
    """Pepper's lasers: front, left and right 60-degree sectors of 15 beams reaching 3 m, cast
    on the room's walls (robot frame, with the walls' normals)."""
    angles = np.r_[np.linspace(-0.52, 0.52, 15), np.linspace(1.05, 2.09, 15), np.linspace(-2.09, -1.05, 15)]
    c, s = math.cos(pose[2]), math.sin(pose[2])
    hits, normals = [], []
    for a in angles:
        d = np.array([math.cos(pose[2] + a), math.sin(pose[2] + a)])
        best = None
        for (x0, y0), (x1, y1) in _WALLS:
            e = np.array([x1 - x0, y1 - y0], dtype=float)
            m = np.array([d, -e]).T
            if abs(np.linalg.det(m)) < 1e-9:
                continue
            r, u = np.linalg.solve(m, np.array([x0, y0]) - pose[:2])
            if r > 0 and 0 <= u <= 1 and (best is None or r < best[0]):
                best = (r, np.array([-e[1], e[0]]) / np.hypot(*e))
        if best is not None and best[0] < 3.0:
            r, n = best
            hits.append([r * math.cos(a), r * math.sin(a)])
            normals.append([c * n[0] + s * n[1], -s * n[0] + c * n[1]])
    h, n = np.array(hits), np.array(normals)
    return ScanPoints(h, np.zeros((0, 2)), h, n, n)


TRUTH = np.array([5.5, 4.0, 0.8])    # 26 returns on two walls


def _match(starts: int, heading_error: float):
    cfg = MappingConfig()
    cfg.matcher.heading_starts = starts
    target = IcpTarget.build(*_room())
    truth = TRUTH
    pts = _scan(truth)
    guess = truth + np.array([0.0, 0.0, heading_error])
    prior = np.diag(1.0 / np.array([0.007, 0.007, 0.006]) ** 2)   # the step's own spread: odometry trusted
    slam = Slam(cfg, (0.0, 0.0, 0.0))
    res = slam._match(target, pts, guess, prior)
    return res.pose - truth, slam.stats.heading_restarts, (target, pts)


def test_a_heading_off_by_a_blind_turn_is_found_by_a_restart():
    err, _, (target, pts) = _match(0, math.radians(5.0))
    assert abs(err[2]) > math.radians(1.0)           # ICP alone keeps most of the odometry's error
    err, restarts, _ = _match(2, math.radians(5.0))
    assert restarts == 1
    assert abs(err[2]) < math.radians(0.3) and math.hypot(err[0], err[1]) < 0.02, err


def test_no_restart_wins_when_the_prediction_is_right():
    err, restarts, (target, pts) = _match(2, 0.0)
    assert restarts == 0 and abs(err[2]) < math.radians(0.1)
    truth = TRUTH
    # the fit criterion itself: every return on its wall at the truth, far fewer 1.5 degrees off
    n = close_returns(target, pts.hits, pts.hit_normals, truth, 0.015)
    assert n == len(pts.hits)
    assert close_returns(target, pts.hits, pts.hit_normals, truth + [0, 0, math.radians(1.5)], 0.015) < 0.7 * n


def _few(pose_error: float, target_walls=_WALLS):
    """Six of the 26 returns (a big room's middle: too few for ICP) seen at TRUTH, the heading
    predicted `pose_error` off, against a target of `target_walls` only."""
    pts = _scan(TRUTH)
    keep = np.arange(0, len(pts.hits), 5)
    hits, normals = pts.hits[keep], pts.hit_normals[keep]
    kept = [w for w in _WALLS if w in target_walls]
    room = _room()
    on = np.zeros(len(room[0]), dtype=bool)
    for a, b in kept:   # the room's points on the kept walls
        d = np.subtract(b, a) / math.hypot(b[0] - a[0], b[1] - a[1])
        rel = room[0] - a
        on |= (np.abs(rel[:, 0] * d[1] - rel[:, 1] * d[0]) < 1e-6) & (rel @ d >= -1e-6) & (rel @ d <= math.dist(a, b) + 1e-6)
    target = IcpTarget.build(room[0][on], room[1][on])
    m = MappingConfig().matcher
    return few_return_heading(target, hits, normals, TRUTH + np.array([0.0, 0.0, pose_error]), m.few_window,
                              m.few_step, m.few_tol, 3, m.few_max_width), len(hits)


def test_a_few_returns_on_known_walls_give_the_heading():
    for off in (-0.04, -0.015, 0.03):
        th, n = _few(off)
        assert n < MappingConfig().matcher.min_points          # too few for ICP
        assert th is not None and abs(th - TRUTH[2]) < 0.003, (off, th)


def test_a_return_on_a_wall_not_in_the_map_vetoes_the_heading():
    pts = _scan(TRUTH)
    world = transform(pts.hits[::5], TRUTH)
    seen = [w for w in _WALLS if any(abs((p[0] - w[0][0]) * (w[1][1] - w[0][1]) - (p[1] - w[0][1]) * (w[1][0] - w[0][0]))
                                     < 1e-6 * math.dist(*w) for p in world)]
    assert len(seen) == 2
    for new in seen:     # that wall is seen for the first time: its returns fit no known wall
        th, _ = _few(0.03, [w for w in _WALLS if w != new])
        assert th is None, new
