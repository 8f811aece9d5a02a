"""The robot API on the naoqi backend: `python -m server --backend naoqi --robot-url ...` (a live
server process) driving the fake NAOqi robot (another process) over the real qi protocol.
Assertions are on what the robot received and where its simulated body ended up."""
from __future__ import annotations

import math
import time

import pytest

from robot_sim.fake_naoqi.process import FakeRobotProcess
from tests.support.live_server import LiveServer, write_test_world
from tests.test_naoqi_backend import calls_named, relative, wait_until

SCALE = 4.0
START = (1.0, 2.0, 0.0)  # write_test_world's start ("hall")


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    return write_test_world(tmp_path_factory.mktemp("naoqi_world"))


@pytest.fixture(scope="module")
def robot(world):
    with FakeRobotProcess(map_yaml=world[0], start=START, time_scale=SCALE) as proc:
        yield proc


@pytest.fixture(scope="module")
def server(world, robot):
    with LiveServer("--backend", "naoqi", "--robot-url", robot.url, "--map", str(world[0]),
                    "--locations", str(world[1]), time_scale=SCALE) as srv:
        yield srv


@pytest.fixture
def insp(robot, server):
    server.post("/motion/stop", json={})
    i = robot.inspector()
    wait_until(lambda: not server.get("/robot").json()["moving"], what="the robot to be still")
    i.clearCalls()
    return i


def test_health_names_the_naoqi_backend(server):
    body = server.get("/health").json()
    assert body["backend"] == "naoqi" and body["backend_health"]["status"] == "ok"


def test_move_to_route_moves_the_robot(server, insp):
    before = insp.truePosition()
    r = server.post("/motion/move_to", json={"x": 0.5, "y": 0.0, "theta": 0.0})
    assert r.status_code == 202, r.text
    goal = server.wait_goal(r.json()["id"])
    assert goal["status"] == "succeeded", goal
    (call,) = calls_named(insp, "ALMotion.moveTo")
    assert call[2][:3] == [0.5, 0.0, 0.0]
    dx, dy, dth = relative(before, insp.truePosition())
    assert math.hypot(dx - 0.5, dy) <= 0.02 and abs(dth) <= math.radians(1)


def test_stop_route_halts_a_running_move_to(server, insp):
    r = server.post("/motion/move_to", json={"x": -0.6, "y": 0.0, "theta": 0.0})
    assert r.status_code == 202
    wait_until(lambda: server.get("/robot").json()["moving"], what="the robot to move")
    stop = server.post("/motion/stop", json={})
    assert stop.status_code == 200 and stop.json()["stopped"] is True
    assert server.wait_goal(r.json()["id"])["status"] == "canceled"
    names = [c[1] for c in insp.calls()]
    assert names.index("ALMotion.moveTo") < names.index("ALMotion.stopMove")
    wait_until(lambda: not server.get("/robot").json()["moving"], what="the base to stop")
    p1 = insp.truePosition()
    time.sleep(0.3)
    assert math.dist(p1[:2], insp.truePosition()[:2]) < 1e-3


def test_teleop_then_dead_man_stop(server, insp):
    r = server.post("/motion/move_toward", json={"vx": 0.0, "vy": 0.0, "wz": 0.5})
    assert r.status_code == 200
    toward = calls_named(insp, "ALMotion.moveToward")
    assert toward and toward[0][2][:3] == [0.0, 0.0, 0.5]
    # no further command: the server's dead-man stops the robot by itself
    wait_until(lambda: calls_named(insp, "ALMotion.stopMove"), what="the dead-man stop")
    wait_until(lambda: not server.get("/robot").json()["moving"], what="the robot to stand still")


def test_politeness_state_reaches_head_leds_speed_and_voice(server, insp):
    neutral = server.post("/state/reset", json={}).json()["actuators"]
    state = server.post("/state/politeness", json={"dop": 1}).json()["actuators"]
    head = [c for c in calls_named(insp, "ALMotion.setAngles") if c[2][0] == ["HeadPitch"]]
    assert head and head[-1][2][1][0] == pytest.approx(state["head_pitch"], abs=1e-6)
    wait_until(lambda: insp.ledColor("FaceLeds") == pytest.approx(state["led_rgb"], abs=0.01), what="eye colour")
    wait_until(lambda: abs(insp.headAngles()[1] - state["head_pitch"]) < 0.01, what="the head pitch")
    r = server.get("/robot").json()
    assert r["head"]["pitch"] == pytest.approx(state["head_pitch"], abs=0.01)
    said = server.post("/speech", json={"text": "Thank you, please follow me."}).json()
    assert said["voice_pitch"] == pytest.approx(state["voice_pitch"])
    wait_until(lambda: insp.speechLog(), what="speech")
    text, pitch, _ = insp.speechLog()[-1]
    assert text == "Thank you, please follow me." and pitch == pytest.approx(state["voice_pitch"])
    # the speed the state manager chose travels with the next motion command
    server.post("/motion/move_toward", json={"vx": 0.0, "vy": 0.0, "wz": 0.1})
    config = calls_named(insp, "ALMotion.moveToward")[-1][2][3]
    assert ["MaxVelXY", pytest.approx(state["max_vel_xy"])] in config
    assert state["led_rgb"] != neutral["led_rgb"]
    server.post("/state/reset", json={})


def test_scan_route_serves_the_robots_lasers(server):
    body = server.get("/robot/scan").json()
    finite = [r for r in body["ranges"] if r is not None]
    assert body["source"] == "laser" and len(finite) >= 10
    assert all(body["range_min"] <= r <= body["range_max"] for r in finite)


def test_navigation_drives_the_real_protocol_robot_to_a_location(server, insp):
    r = server.post("/navigation/goals", json={"location_id": "desk"})
    assert r.status_code == 202, r.text
    goal = server.wait_goal(r.json()["id"], timeout=120.0)
    assert goal["status"] == "succeeded", goal
    x, y, _ = insp.truePosition()
    assert math.hypot(x - 4.0, y - 2.8) < 0.3
    assert calls_named(insp, "ALMotion.move")  # the controller drove it with velocity commands


def test_robot_lost_and_back_through_the_api(server, robot):
    robot.kill()
    wait_until(lambda: server.get("/health").json()["backend_health"]["status"] == "disconnected",
               what="the server to notice")
    r = server.post("/motion/move_toward", json={"vx": 0.3, "vy": 0.0, "wz": 0.0})
    assert r.status_code == 503 and r.json()["error"]["code"] == "robot_unavailable"
    assert robot.url in r.json()["error"]["message"]
    assert server.get("/robot").status_code == 503
    robot.launch()
    wait_until(lambda: server.get("/health").json()["backend_health"]["status"] == "ok", timeout=60.0,
               what="the reconnection")
    r = server.post("/motion/move_to", json={"x": 0.2, "y": 0.0, "theta": 0.0})
    assert r.status_code == 202
    assert server.wait_goal(r.json()["id"])["status"] == "succeeded"
