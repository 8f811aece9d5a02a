"""The real-time matcher through a turn in place in a big room's middle (the lab's education
room, 4.5 m from its walls), on the real stepped sim with odometry noise 0.03, base lasers only:
they see 0-7 returns there, and a turn puts the prediction's heading 10-30 mrad off per scan,
so returns 3 m away land beyond the ICP's pairing distance. With the shipped defaults such scans
are not matched (fewer than 8 returns) or stay unpaired, and the heading follows the odometry
(0.74-0.77 of its error here): where the whole-lab runs' first passes go wrong. The test sets
`min_points` 3 and one heading restart, which hold it; they are not the defaults (on the whole lab
they fail the five-seed rule: docs/mapping.md, "Seventh round")."""
from __future__ import annotations

import math

import pytest

from server.backends.base import Pose2D
from server.backends.sim import SimBackend
from server.mapping.config import MappingConfig
from server.mapping.simdrive import drive

START = Pose2D(4.5, 10.5, 0.79)


def _heading_errors(seed: int, min_points: int, heading_starts: int, few_min: int = 0) -> tuple[float, float, int, int]:
    """(estimate's heading error, odometry's, degrees, at the last node; scans, matched scans)."""
    cfg = MappingConfig.load()
    cfg.use_depth = False
    cfg.matcher.min_points, cfg.matcher.heading_starts, cfg.matcher.few_min = min_points, heading_starts, few_min
    backend = SimBackend("data/maps/lab.yaml", start=START, odom_noise=0.03, seed=seed, time_scale=20.0)
    try:
        res = drive(backend, [(START.x, START.y, START.theta + 0.5 * k) for k in range(1, 5)], config=cfg)
    finally:
        backend.shutdown()
    slam = res.slam

    def err(a: float, b: float) -> float:
        return math.degrees(abs(math.atan2(math.sin(a - b), math.cos(a - b))))

    node, pose = slam.nodes[-1], slam.poses[-1]
    return err(pose[2], node.true_pose[2]), err(node.odom[2], node.true_pose[2]), res.scans, slam.stats.matched


@pytest.mark.parametrize("seed", [1, 2])
def test_a_turn_where_the_lasers_see_few_returns_keeps_the_heading_with_few_point_matches_and_restarts(seed):
    est, odom, scans, matched = _heading_errors(seed, min_points=3, heading_starts=1)
    assert odom > 4.0                                  # the odometry drifted (5.4-6.6 degrees on these seeds)
    assert matched >= 0.8 * scans                      # scans with 3-7 returns are matched too
    assert est <= 0.5 * odom, f"heading {est:.2f} deg off, odometry {odom:.2f}"


@pytest.mark.parametrize("seed", [1, 4])
def test_the_same_turn_keeps_the_heading_with_the_few_return_search(seed):
    """`few_min` 3 with the shipped `min_points` 8: the scans of 3-7 returns get the heading at
    which all of them lie on known walls (0.18 / 0.07 of the odometry's error; 0.77 / 1.29 without)."""
    est, odom, _, _ = _heading_errors(seed, min_points=8, heading_starts=0, few_min=3)
    assert odom > 3.0
    assert est <= 0.4 * odom, f"heading {est:.2f} deg off, odometry {odom:.2f}"
