"""Loop-closure search without a sim (server/mapping/loops.py): a room's walls seen from an
old stretch of trajectory and, metres of travel later, from a drifted estimate of the same
place. The recent local submap finds the true relative pose; the offset gate follows the drift
the graph expects (accepted when the steps' variances allow a 20 cm offset, refused when they
do not); a new place with no old map near it is not tried."""
from __future__ import annotations

import math

import numpy as np
import pytest

from server.mapping.config import LoopConfig, MatcherConfig
from server.mapping.graph import compose, relative
from server.mapping.loops import query_points, search
from server.mapping.scans import transform

# a 6 x 4 m room with a 1 x 0.6 m cabinet: map-frame wall points every 1 cm
_WALLS = [((0, 0), (6, 0)), ((6, 0), (6, 4)), ((6, 4), (0, 4)), ((0, 4), (0, 0)),
          ((4, 1), (5, 1)), ((5, 1), (5, 1.6)), ((5, 1.6), (4, 1.6)), ((4, 1.6), (4, 1))]
WALL = np.vstack([np.linspace(a, b, int(math.hypot(b[0] - a[0], b[1] - a[1]) * 100) + 1) for a, b in _WALLS])


def _seen(pose: np.ndarray, step: int) -> np.ndarray:
    """The wall points within 3 m of `pose`, in its frame (every `step`-th: a sparse scan)."""
    near = WALL[np.hypot(WALL[:, 0] - pose[0], WALL[:, 1] - pose[1]) < 3.0][::step]
    c, s = math.cos(pose[2]), math.sin(pose[2])
    d = near - pose[:2]
    return np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], axis=1)


def _trajectory(drift: np.ndarray):
    """Nodes along y = 2 from x 1 to 5 (old), a 6 m detour's worth of travel, and back along
    the same line (new), the new nodes' estimates carrying `drift` (a pose composed on the truth)."""
    truth = [np.array([1.0 + 0.4 * i, 2.0, 0.0]) for i in range(11)]
    back = [np.array([5.0 - 0.4 * i, 2.2, math.pi]) for i in range(8)]
    travel = np.r_[0.4 * np.arange(11), 10.0 + 0.4 * np.arange(8)]
    est = truth + [compose(p, drift) for p in back]
    truth = truth + back
    hits = [_seen(p, 19) for p in truth]          # ~20-40 returns per node
    dense = [_seen(p, 1) for p in truth]
    return truth, np.array(est), travel, hits, dense


def test_query_points_are_the_recent_nodes_in_the_new_nodes_frame_thinned():
    truth, est, travel, hits, _ = _trajectory(np.zeros(3))
    k = len(truth) - 1
    pts = query_points(hits, est, travel, k, 1.3, max_points=40)
    assert 10 <= len(pts) <= 40
    world = transform(pts, est[k])
    assert np.min(np.hypot(*(world[:, None, :] - WALL[None, ::5, :]).transpose(2, 0, 1)), axis=1).max() < 0.03


def test_drifted_revisit_is_closed_at_the_true_pose_when_the_drift_is_expected():
    drift = np.array([0.12, -0.16, 0.03])            # 20 cm, 1.7 degrees: beyond the old 10 cm gate
    truth, est, travel, hits, dense = _trajectory(drift)
    k = len(truth) - 1
    lc, mc = LoopConfig(), MatcherConfig()
    big = np.r_[np.zeros(11), np.full(8, 0.02)]      # the detour's steps: (14 cm)² of expected drift
    tried = search(k, hits, dense, est, travel, big, lc, mc, 3.0)
    assert tried is not None and tried.closure is not None, tried
    c = tried.closure
    rel_true = relative(truth[c.i], truth[k])
    assert np.hypot(*(c.rel[:2] - rel_true[:2])) < 0.03 and abs(math.remainder(c.rel[2] - rel_true[2], 2 * math.pi)) < 0.01
    assert 0.15 < tried.offset <= tried.gate
    small = np.zeros(len(truth))                      # the graph expects no drift: the gate stays at 10 cm
    refused = search(k, hits, dense, est, travel, small, lc, mc, 3.0)
    assert refused is not None and refused.closure is None and refused.gate == lc.max_offset_m


def test_no_old_map_near_a_new_place_is_no_try():
    truth, est, travel, hits, dense = _trajectory(np.zeros(3))
    assert search(5, hits, dense, est, travel, np.zeros(len(truth)), LoopConfig(), MatcherConfig(), 3.0) is None



def _moved(p: np.ndarray, dth: float, t: tuple[float, float], c: tuple[float, float] = (3.0, 2.0)) -> np.ndarray:
    """`p` rotated by dth about `c` and shifted by `t` (map frame): a pass that snapped off."""
    cs, sn = math.cos(dth), math.sin(dth)
    x, y = p[0] - c[0], p[1] - c[1]
    return np.array([c[0] + cs * x - sn * y + t[0], c[1] + sn * x + cs * y + t[1], p[2] + dth])


@pytest.mark.parametrize("span, wrong", [(0.0, True), (3.0, False)])
def test_a_revisit_that_snapped_off_is_not_confirmed_when_the_old_map_is_one_pass(span, wrong):
    """A first pass along y = 2, a revisit whose estimate snapped 1.7 degrees and 8 cm off the
    first pass (its nodes are old map too), then the new pass, which the front end placed on the
    revisit's walls. Matched against every old node (span 0), the new node agrees with the
    revisit: a closure 12 cm / 1.7 degrees off the truth at < 1 cm from the estimate (what
    exploration showed). Matched against the anchor's own pass (`old_span_m`), it closes at the
    true relative pose to the first pass, 11 cm from the estimate."""
    first = [np.array([1.0 + 0.4 * i, 2.0, 0.0]) for i in range(11)]
    revisit = [np.array([5.0 - 0.4 * i, 2.3, math.pi]) for i in range(11)]
    new = [np.array([1.0 + 0.4 * i, 1.8, 0.0]) for i in range(9)]
    truth = first + revisit + new
    est = np.array(first + [_moved(p, 0.03, (0.0, 0.08)) for p in revisit + new])
    travel = np.r_[0.4 * np.arange(11), 6.0 + 0.4 * np.arange(11), 14.0 + 0.4 * np.arange(9)]
    hits = [_seen(p, 19) for p in truth]
    dense = [_seen(p, 1) for p in truth]
    k = len(truth) - 1
    expected = np.cumsum(np.full(len(truth), 0.002))   # the gate allows the 30 cm window
    tried = search(k, hits, dense, est, travel, expected, LoopConfig(old_span_m=span), MatcherConfig(), 3.0)
    assert tried is not None and tried.closure is not None, tried
    c = tried.closure
    assert c.i < 11                                   # anchored on the first pass either way
    rel_true = relative(truth[c.i], truth[k])
    err_xy = float(np.hypot(*(c.rel[:2] - rel_true[:2])))
    err_th = abs(math.remainder(c.rel[2] - rel_true[2], 2 * math.pi))
    if wrong:
        assert err_xy > 0.08 and err_th > 0.02 and tried.offset < 0.02
    else:
        assert err_xy < 0.02 and err_th < 0.005 and tried.offset > 0.08
