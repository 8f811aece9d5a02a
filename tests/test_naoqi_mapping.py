"""Map building on the naoqi backend (issue 15): the mapping session asks the backend for a depth
frame per laser sweep (`set_depth_rate`); on NAOqi the newest ALVideoDevice frame is then
re-expressed by odometry at the last sweep and stamped with it, so the map builder merges the
depth virtual laser into the scans as it does on the sim. Fake NAOqi robot over qi, short."""
from __future__ import annotations

import math

import numpy as np
import pytest

from robot_sim.fake_naoqi.process import FakeRobotProcess
from server.backends.base import Pose2D
from server.backends.naoqi import NaoqiBackend
from server.mapping.config import MappingConfig
from server.mapping.session import MappingSession

SCALE = 2.0
START = (5.0, 6.0, 0.0)   # the lab's corridor, facing along it: walls in the camera's view


@pytest.fixture(scope="module")
def robot():
    with FakeRobotProcess(start=START, time_scale=SCALE) as proc:
        yield proc


def _points(scan) -> dict[int, float]:
    """Whole-degree bearing -> range of a scan's finite bins."""
    out: dict[int, float] = {}
    for i, r in enumerate(scan.ranges):
        if math.isfinite(r):
            out.setdefault(round(math.degrees(scan.angle_min + i * scan.angle_increment)), r)
    return out


def test_mapping_merges_the_depth_virtual_laser_into_the_sweeps_while_turning(robot):
    backend = NaoqiBackend(robot.url, start=Pose2D(*START), time_scale=SCALE)
    backend.start()
    insp = robot.inspector()
    try:
        assert backend.get_depth_scan() is not None             # subscribed at the navigation rate
        with pytest.raises(ValueError, match="hz must be a positive number"):
            backend.set_depth_rate(-1.0)
        # the backend as the map builder reads it, turning: frames and sweeps are taken at other times
        backend.set_depth_rate(10.0)
        backend.move(0.0, 0.0, 0.4)
        gaps, t_end = [], backend.time() + 3.0
        while backend.time() < t_end:
            scan = backend.get_scan()
            backend.get_robot_position()
            depth = backend.get_depth_scan()
            if scan is not None and depth is not None:
                assert depth.stamp == scan.stamp                  # what the map builder merges
                laser, seen = _points(scan), _points(depth)
                gaps += [abs(seen[b] - r) for b, r in laser.items() if b in seen and r < 2.8]
            backend.sleep(0.1)
        backend.stop_move()
        backend.set_depth_rate(None)
        assert backend.get_depth_scan().stamp != backend.get_scan().stamp   # its own time again
        print(f"laser vs depth at the same bearings while turning: median {np.median(gaps) * 100:.1f} cm, "
              f"n={len(gaps)}")
        # the same walls at the sweep's time: the depth frame moved by the turn since it was taken
        assert len(gaps) > 10 and float(np.median(gaps)) < 0.05, (len(gaps), np.median(gaps) if gaps else None)

        # the mapping session itself: it asks for the rate, and the map builder merges the depth scans
        config = MappingConfig.load()
        session = MappingSession(backend, config, Pose2D(*START))
        calls = [c[1:] for c in insp.calls() if c[1] == "ALVideoDevice.setFrameRate"]
        assert calls[-1][1][1] == round(config.depth_rate()), calls
        session.start()
        backend.move(0.0, 0.0, -0.4)
        backend.sleep(2.5)
        backend.stop_move()
        session.finish("stopped")
        stats = session.slam.stats
        print(f"mapping on naoqi: {stats.depth_used} of {stats.scans} sweeps with depth")
        assert stats.scans >= 5 and stats.depth_used >= max(2, 0.25 * stats.scans), stats   # before: none
        back = [c[1:] for c in insp.calls() if c[1] == "ALVideoDevice.setFrameRate"][-1]
        assert back[1][1] == 5.0                                   # the navigation rate again
    finally:
        backend.shutdown()
