"""Loop-closure search: the *recent local submap* (this node's returns and those of the nodes
just before it, placed by the front end, which is locally consistent) matched with the
correlative matcher against the *old map around here* (every node at least `min_travel` of
trajectory back and within `submap_radius`).

Why a submap and not the node's scan alone: Pepper's lasers give 10-30 returns per scan in
the lab's big rooms; one scan against a 13-node neighbourhood was ambiguous, so a wrong match
had to be kept out by refusing any match more than 10 cm from the estimate — which also
refused the right ones once exploration had drifted further than that (37-73 cm at odometry
noise 0.03). A few metres of trajectory give hundreds of returns on several walls, a tight
score surface, and the offset gate can follow the drift the graph expects between the two
places (3 σ of the accumulated step variances, `max_offset_cap_m` at most)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from server.mapping.config import LoopConfig, MatcherConfig
from server.mapping.graph import LoopClosure, relative
from server.mapping.matcher import match
from server.mapping.scans import points_field, transform


@dataclass
class LoopTry:
    closure: LoopClosure | None
    offset: float          # m: the match against the current estimate
    gate: float            # m: the largest offset allowed for this pair


def query_points(hits: list[np.ndarray], poses: np.ndarray, travel: np.ndarray, k: int, span_m: float,
                 max_points: int = 150) -> np.ndarray:
    """The returns of node k and of the nodes within `span_m` of trajectory before it, in k's
    frame, thinned to at most `max_points`."""
    out = []
    j = k
    while j >= 0 and travel[k] - travel[j] <= span_m:
        if len(hits[j]):
            out.append(transform(hits[j], relative(poses[k], poses[j])))
        j -= 1
    if not out:
        return np.zeros((0, 2))
    pts = np.vstack(out)
    # every n-th (the correlative search costs points x window); by index, not by binning the
    # coordinates: a point on a bin edge would make the replayed recording (odometry angles
    # round-tripped through quaternions) keep another set and take another decision
    return pts[::max(1, -(-len(pts) // max_points))]


def search(k: int, hits: list[np.ndarray], dense: list[np.ndarray], poses: np.ndarray, travel: np.ndarray,
           cum_var_xy: np.ndarray, lc: LoopConfig, mc: MatcherConfig, max_range: float) -> LoopTry | None:
    """One closure for node k against the old map near it, or None when there is no old map
    near it; a LoopTry with `closure` None when the match was refused."""
    old = np.flatnonzero(travel[:k] <= travel[k] - lc.min_travel)
    if not len(old):
        return None
    d = np.hypot(poses[old, 0] - poses[k, 0], poses[old, 1] - poses[k, 1])
    if d.min() > lc.search_radius:
        return None
    anchor = int(old[np.argmin(d)])
    near = old[d <= lc.submap_radius]
    if lc.old_span_m > 0:   # the anchor's own pass only: earlier revisits may disagree with it
        near = near[np.abs(travel[near] - travel[anchor]) <= lc.old_span_m]
    near = [int(i) for i in near if len(dense[i])]
    pts = query_points(hits, poses, travel, k, lc.query_span_m, lc.max_query_points)
    if not near or len(pts) < lc.min_points:
        return None
    half = max_range + lc.window_xy + 0.5
    fld, origin = points_field(np.vstack([transform(dense[i], poses[i]) for i in near]), poses[k], half,
                               mc.field_res, mc.sigma)
    m = match(fld, origin, mc.field_res, pts, poses[k], mc, window_xy=lc.window_xy, window_theta=lc.window_theta,
              prior=False)
    std = math.sqrt(max(np.linalg.eigvalsh(m.cov[:2, :2]).max(), 0.0)) if m.cov is not None else math.inf
    offset = math.hypot(m.pose[0] - poses[k][0], m.pose[1] - poses[k][1])
    drift = math.sqrt(max(cum_var_xy[k] - cum_var_xy[anchor], 0.0))
    gate = min(max(lc.max_offset_m, lc.offset_sigmas * drift), lc.max_offset_cap_m)
    if m.score >= lc.min_score and std <= lc.max_std_xy and offset <= gate:
        return LoopTry(LoopClosure(anchor, k, relative(poses[anchor], m.pose), m.score), offset, gate)
    return LoopTry(None, offset, gate)
