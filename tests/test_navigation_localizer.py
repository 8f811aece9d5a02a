"""The localizer's measurement model on synthetic maps (no sim): the free-space term pins the
position along a corridor where beam ends alone cannot, and the filter converges there."""
from __future__ import annotations

import math

import numpy as np

from server.backends.base import Pose2D
from server.navigation.config import NavConfig
from server.navigation.localizer import Localizer
from server.navigation.map_io import FREE, OCCUPIED, OccupancyGrid
from server.navigation.raycast import simulated_scan


def corridor_with_door() -> OccupancyGrid:
    """A 12 m x 2 m corridor (walls at y = 0 and y = 2) with a 1 m door in the north wall at
    x = 6..7 opening onto a room; scans from x ~ 6 see the door's edges."""
    res = 0.05
    data = np.full((120, 240), OCCUPIED, dtype=np.int8)
    data[1:40, 1:239] = FREE          # corridor: y 0.05..2.0
    data[41:119, 1:239] = FREE        # room north of it: y 2.05..5.95
    data[40, 120:140] = FREE          # the door in the wall at y = 2.0..2.05, x 6..7
    return OccupancyGrid(data, res, (0.0, 0.0, 0.0), "corridor")


def weights_for(loc: Localizer, poses: list[Pose2D], scan) -> np.ndarray:
    loc.particles = np.array([(p.x, p.y, p.theta) for p in poses], dtype=np.float64)
    loc.weights = np.full(len(poses), 1.0 / len(poses))
    loc._measure(scan)
    return loc.weights


def corridor_into_open_room() -> OccupancyGrid:
    """A 2 m wide corridor (y 4..6, x 0..6) opening at x = 6 onto a 9 x 10 m room, whose walls
    are farther than the lasers' 3 m: beams past the corridor's end return nothing."""
    data = np.full((200, 300), OCCUPIED, dtype=np.int8)
    data[81:120, 1:120] = FREE
    data[1:199, 120:299] = FREE
    return OccupancyGrid(data, 0.05, (0.0, 0.0, 0.0), "open_end")


def test_no_return_beams_pin_the_position_along_a_corridor():
    grid = corridor_into_open_room()
    truth = Pose2D(4.8, 5.0, 0.0)
    scan = simulated_scan(grid, truth, n=45, fov=4.2, range_max=3.0)
    along = [Pose2D(truth.x + dx, truth.y, 0.0) for dx in (-0.15, -0.1, 0.0)]
    cfg = NavConfig.load().localizer
    cfg.converged_std_xy = 1.0  # no annealing: compare the raw model
    with_free = weights_for(Localizer(grid, cfg), along, scan)
    cfg.free_space_weight = 0.0
    ends_only = weights_for(Localizer(grid, cfg), along, scan)
    # every beam end lies on a side wall, so the ends alone cannot tell these poses apart...
    assert ends_only.max() - ends_only.min() < 0.05 * ends_only.max(), ends_only
    # ...but from 15 cm further back the beams that returned nothing would cross the wall's end
    assert with_free[0] < 0.5 * with_free[2] and with_free[1] < with_free[2], with_free


def test_converges_along_the_corridor_from_an_offset_start():
    grid = corridor_with_door()
    truth = Pose2D(5.6, 1.0, 0.0)
    cfg = NavConfig.load().localizer
    loc = Localizer(grid, cfg, seed=1)
    loc.set_initial_pose(Pose2D(5.85, 1.1, math.radians(6)), truth, std_xy=0.3, std_theta=0.1)
    for k in range(40):  # drive east 2 cm per scan with exact odometry
        pose = Pose2D(truth.x + 0.02 * k, truth.y, 0.0)
        loc.update(pose, simulated_scan(grid, pose, n=45, fov=4.2, range_max=3.0, stamp=k * 0.1), k * 0.1)
    est = loc.pose(pose)
    assert math.hypot(est.x - pose.x, est.y - pose.y) < 0.05, est
    assert abs(est.theta) < math.radians(3)
