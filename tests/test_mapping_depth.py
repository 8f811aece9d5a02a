"""The depth virtual laser's returns lie on the walls they saw (the sim's lab, exact walls).

Before the eighth round they lay up to 17 mm off (p99 12.8 mm over the driven route): the column
rays assumed pixel centres and the configured 58 deg field of view, TinyRenderer samples pixel
corners at 57.8 deg, and each bin took its nearest column's range at the bin's own angle. A
mapping front end fed 160 such returns a scan pairs them with wall lines 1-2 cm off."""
from __future__ import annotations

import math

import numpy as np
import pytest

from server.backends.base import Pose2D
from server.backends.sim import SimBackend
from server.mapping.evaluate import wall_distance
from server.mapping.scans import scan_to_points, transform
from server.navigation.map_io import load_map

LAB = "data/maps/lab.yaml"


@pytest.mark.parametrize("start", [Pose2D(2.5, 2.5, 3 * math.pi / 4), Pose2D(5.0, 6.0, 0.3)])
def test_depth_returns_lie_on_the_walls(start):
    world = load_map(LAB)
    backend = SimBackend(LAB, start=start, odom_noise=0.0, seed=0)
    try:
        sim, errors = backend.sim, []
        for yaw in (-0.45, 0.0, 0.45):
            sim.set_angles(["HeadYaw"], [yaw], 1.0)
            sim.step(60)
            scan, truth = sim.get_depth_scan(), sim.get_true_position()
            hits = scan_to_points(scan, 3.0).hits
            assert len(hits) > 40, f"head yaw {yaw}: only {len(hits)} depth returns"
            errors.append(wall_distance(transform(hits, truth), world))
    finally:
        backend.shutdown()
    e = np.concatenate(errors) * 1000
    # the bins between two columns on one surface are exact; a bin at a depth jump or a corner
    # keeps its nearest column's range (a few mm at 3 m): p99 was 12.8 mm, max 17 mm before
    assert np.percentile(e, 90) < 0.5, f"p90 {np.percentile(e, 90):.1f} mm"
    assert np.percentile(e, 99) < 8.0, f"p99 {np.percentile(e, 99):.1f} mm"
    assert e.max() < 12.0, f"max {e.max():.1f} mm"
