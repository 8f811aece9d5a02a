"""Navigation on the naoqi backend as on a real Pepper: the fake robot (a separate process, the
real qi protocol) on the lab map, the localizer fed by the ALMemory lasers and the ALVideoDevice
depth virtual laser, the obstacle layer by the depth camera; and safety stops ending a goal with
the reason in the API."""
from __future__ import annotations

import math
import time

import numpy as np
import pytest

from robot_sim.fake_naoqi.process import FakeRobotProcess
from server.backends.base import Pose2D
from server.backends.naoqi import NaoqiBackend
from server.goals import Goal
from server.navigation.config import NavConfig
from server.navigation.costmap import LETHAL
from server.navigation.navigator import Navigator
from server.navigation.map_io import load_map
from tests.support.live_server import LiveServer
from tests.test_naoqi_backend import wait_until
from tests.test_navigation_sim import MAP, box_clearance, path_distance

SCALE = 2.0
MOVES = [(0.3, 0.0, 0.0), (0.3, 0.0, 0.0), (0.0, 0.2, 0.0), (-0.3, 0.0, 0.0)]


@pytest.fixture(scope="module")
def robot():
    with FakeRobotProcess(time_scale=SCALE) as proc:   # lab map, the locations file's start pose
        yield proc


@pytest.fixture(scope="module")
def server(robot):
    with LiveServer("--backend", "naoqi", "--robot-url", robot.url, time_scale=SCALE) as srv:
        yield srv


def depth_navigator(url: str, start: tuple[float, float, float], scale: float) -> tuple[NaoqiBackend, Navigator]:
    """A started NaoqiBackend and a Navigator (lab map) whose obstacle layer takes the depth
    virtual laser only."""
    backend = NaoqiBackend(url, start=Pose2D(*start), time_scale=scale)
    backend.start()
    config = NavConfig.load()
    config.costmap.obstacle_layer.source = "depth"
    return backend, Navigator(backend, load_map(MAP), config)


def finish(server, goal_id: str, timeout: float = 60.0) -> dict:
    wait_until(lambda: server.get(f"/navigation/goals/{goal_id}").json()["status"] not in ("pending", "active"),
               timeout, what=f"goal {goal_id} to end")
    return server.get(f"/navigation/goals/{goal_id}").json()


def test_short_moves_from_the_start_keep_the_localised_pose_on_the_odometry(server, robot):
    """No odometry noise: the localised pose (lasers + depth virtual laser over qi) must stay
    with the exact odometry. Before the depth stream, one 0.3 m move ended 5 cm off."""
    errors, offsets = [], []
    for x, y, th in MOVES:
        goal = server.post("/motion/move_to", json={"x": x, "y": y, "theta": th}).json()
        assert finish(server, goal["id"])["status"] == "succeeded"
        server_robot = server.get("/robot").json()
        p, o = server_robot["pose"], server_robot["odom_pose"]
        errors.append(math.hypot(p["x"] - o["x"], p["y"] - o["y"]))
        offsets.append((round(p["x"] - o["x"], 4), round(p["y"] - o["y"], 4)))
    print("localised - odometry after each move (m):", [round(e, 4) for e in errors], "map dx, dy:", offsets)
    assert max(errors) <= 0.02, errors


def test_docked_robot_refuses_a_goal_and_says_why_until_it_leaves_the_station(server, robot):
    insp = robot.inspector()
    insp.setCondition("docked", True)
    try:
        wait_until(lambda: server.get("/robot").json()["condition"]["docked"], what="docked in /robot")
        health = server.get("/health").json()
        assert any("charging station" in n for n in health["robot_notes"]) and health["robot"]["docked"]
        r = server.post("/motion/move_to", json={"x": 0.2, "y": 0.0, "theta": 0.0})
        assert r.status_code == 503 and "charging station" in r.json()["error"]["message"]
        goal = server.post("/navigation/goals", json={"location_id": "retail"}).json()
        done = finish(server, goal["id"])
        assert done["status"] == "aborted" and "charging station" in done["reason"]
        left = server.post("/robot/leave_station", json={})
        assert left.status_code == 200 and left.json()["condition"]["blocked"] is None
    finally:
        insp.setCondition("docked", False)
    assert server.post("/robot/leave_station", json={}).status_code == 409   # not docked any more


def test_a_safety_stop_during_navigation_ends_the_goal_with_the_reason(server, robot):
    goal = server.post("/navigation/goals", json={"location_id": "retail"}).json()
    wait_until(lambda: server.get("/robot").json()["moving"], what="the robot to drive")
    robot.inspector().safetyStop()   # someone steps in: NAOqi stops the base, raises MoveFailed
    done = finish(server, goal["id"])
    assert done["status"] == "aborted" and "NAOqi stopped the move (Safety" in done["reason"], done
    assert "Safety" in server.get("/robot").json()["condition"]["safety_event"]


def test_tablet_route_sends_the_page(server, robot):
    r = server.post("/robot/tablet", json={"url": "http://192.168.1.20:8000/"})
    assert r.status_code == 200 and r.json()["shown"]
    assert robot.inspector().calls()[-1][1:] == ["ALTabletService.showWebview", ["http://192.168.1.20:8000/"]]
    bad = server.post("/robot/tablet", json={"url": "ftp://x/"})
    assert bad.status_code == 400 and bad.json()["error"]["field"] == "url"
    assert server.delete("/robot/tablet").json() == {"shown": False, "url": None}


def test_depth_virtual_laser_as_the_obstacle_source_marks_a_box_and_the_robot_drives_around_it():
    """The obstacle layer on the depth frames that came over qi: a box the map does not know,
    1.3 m ahead in the 2 m corridor, is marked and the route to a point 1.5 m past it passes
    beside it; then the robot drives there, the depth scan its only obstacle source, without
    touching the box (the drive ends 1.5 m past the box, not at the corridor's end 5 m on: the
    same pass in 3 robot s less). At x2: at x4
    the fake's clock stops for every render (~0.24 robot s), which still spoils 1 drive in 8 here
    (benchmarks/bench_naoqi.py `--nav`, docs/naoqi.md); before the obstacle layer marked scans
    from the pose at their stamp, 1 in 4 ended in a recovery."""
    start, scale = (5.0, 6.0, 0.0), 2.0
    with FakeRobotProcess(start=start, time_scale=scale) as proc:
        backend, nav = depth_navigator(proc.url, start, scale)
        insp = proc.inspector()
        box, beyond = (6.5, 6.0, 0.4, 0.4), (8.0, 6.0)
        insp.addBox(*box)
        nav.start()
        try:
            def marked() -> bool:
                return max(nav.costmap().cost_at(box[0] + dx, box[1] + dy) for dx in np.linspace(-0.3, 0.0, 7)
                           for dy in np.linspace(-0.2, 0.2, 9)) >= LETHAL
            wait_until(marked, what="the box's face in the costmap")
            assert nav.last_scan is not None and nav.last_scan.source == "depth"
            path = nav.plan(Pose2D(*beyond, 0.0)).path
            assert path_distance(path, box[0], box[1]) > 0.3, path   # beside the box, not through it
            assert path_distance(path, *beyond) < 0.05
            goal = nav.go_to_pose(Pose2D(*beyond, 0.0), Goal(kind="navigate", target={}))
            clearance, deadline = math.inf, time.monotonic() + 120
            while not goal.wait(0.05) and time.monotonic() < deadline:
                x, y, th = insp.truePosition()
                clearance = min(clearance, box_clearance(Pose2D(x, y, th), box))
            assert goal.status == "succeeded", goal.reason
            assert clearance > 0.0, clearance                       # drove past, never touched it
            x, y, _ = insp.truePosition()
            assert math.hypot(x - beyond[0], y - beyond[1]) < 0.1
        finally:
            nav.shutdown()
            backend.shutdown()
