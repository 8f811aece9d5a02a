"""Navigation routes over the real Navigator and the real sim (test client, time-scale 20):
plans without moving, goals by location id and by pose, preemption, cancel by teleop / stop /
DELETE, 404 unknown_location, 409 no_path, and the map image."""
from __future__ import annotations

import math
import time

import pytest

from tests.support.live_server import in_process_app

API = "/api/v1"
pytest.importorskip("server.navigation.navigator", reason="the navigator (server/navigation) is not in this tree")


@pytest.fixture(scope="module")
def app(tmp_path_factory):
    with in_process_app(tmp_path_factory.mktemp("world")) as application:
        yield application


@pytest.fixture
def client(app):
    c = app.test_client()
    c.post(f"{API}/motion/stop")
    return c


def wait_goal(client, goal_id: str, timeout: float = 60.0) -> dict:
    deadline = time.monotonic() + timeout
    while True:
        goal = client.get(f"{API}/navigation/goals/{goal_id}").get_json()
        if goal["status"] in ("succeeded", "aborted", "canceled") or time.monotonic() > deadline:
            return goal
        time.sleep(0.05)


def true_pose(client) -> dict:
    return client.get(f"{API}/robot").get_json()["true_pose"]


def test_plan_does_not_move_the_robot(client):
    before = true_pose(client)
    r = client.get(f"{API}/navigation/plan?location_id=desk")
    assert r.status_code == 200, r.get_data(as_text=True)
    plan = r.get_json()
    start, end = plan["path"][0], plan["path"][-1]
    assert math.hypot(end[0] - 4.0, end[1] - 2.8) < 0.1
    assert math.hypot(start[0] - before["x"], start[1] - before["y"]) < 0.2
    assert plan["length_m"] >= math.hypot(4.0 - before["x"], 2.8 - before["y"]) - 0.1 and plan["planning_ms"] >= 0
    assert true_pose(client) == pytest.approx(before, abs=1e-3)
    assert client.get(f"{API}/robot").get_json()["mode"] == "idle"
    xy = client.get(f"{API}/navigation/plan?x=3.0&y=1.0").get_json()
    assert math.hypot(xy["path"][-1][0] - 3.0, xy["path"][-1][1] - 1.0) < 0.1


def test_unknown_location_and_no_path(client):
    r = client.post(f"{API}/navigation/goals", json={"location_id": "kitchen"})
    assert r.status_code == 404 and r.get_json()["error"]["code"] == "unknown_location"
    assert r.get_json()["error"]["field"] == "location_id" and "desk" in r.get_json()["error"]["message"]
    r = client.get(f"{API}/navigation/plan?location_id=kitchen")
    assert r.status_code == 404 and r.get_json()["error"]["code"] == "unknown_location"
    for call in (lambda: client.post(f"{API}/navigation/goals", json={"location_id": "closet"}),
                 lambda: client.get(f"{API}/navigation/plan?location_id=closet"),
                 lambda: client.post(f"{API}/navigation/goals", json={"x": 50.0, "y": 50.0})):
        r = call()
        assert r.status_code == 409 and r.get_json()["error"]["code"] == "no_path", r.get_data(as_text=True)
    assert client.get(f"{API}/robot").get_json()["mode"] == "idle"  # nothing started


def test_navigate_to_a_location_and_back_to_a_pose(client):
    r = client.post(f"{API}/navigation/goals", json={"location_id": "desk"})
    assert r.status_code == 202, r.get_data(as_text=True)
    goal = r.get_json()
    assert goal["kind"] == "navigate" and goal["target"]["location_id"] == "desk" and goal["path"]
    assert client.get(f"{API}/robot").get_json()["mode"] == "navigating"
    assert client.get(f"{API}/navigation/goals/current").get_json()["id"] == goal["id"]
    done = wait_goal(client, goal["id"])
    assert done["status"] == "succeeded", done
    p = true_pose(client)
    assert math.hypot(p["x"] - 4.0, p["y"] - 2.8) < 0.15
    back = client.post(f"{API}/navigation/goals", json={"x": 1.0, "y": 2.0, "theta": 0.0}).get_json()
    assert wait_goal(client, back["id"])["status"] == "succeeded"
    p = true_pose(client)
    assert math.hypot(p["x"] - 1.0, p["y"] - 2.0) < 0.15


def test_a_new_goal_preempts_and_teleop_cancels(client):
    first = client.post(f"{API}/navigation/goals", json={"location_id": "desk"}).get_json()
    second = client.post(f"{API}/navigation/goals", json={"x": 3.0, "y": 1.0}).get_json()
    old = client.get(f"{API}/navigation/goals/{first['id']}").get_json()
    assert old["status"] == "canceled" and old["reason"]
    assert client.get(f"{API}/navigation/goals/current").get_json()["id"] == second["id"]
    client.post(f"{API}/motion/move_toward", json={"vx": 0.0, "vy": 0.0, "wz": 0.3})
    g = client.get(f"{API}/navigation/goals/{second['id']}").get_json()
    assert g["status"] == "canceled" and "teleop" in g["reason"]
    assert client.get(f"{API}/robot").get_json()["mode"] == "teleop"
    client.post(f"{API}/motion/stop")


def test_stop_and_delete_cancel_navigation(client):
    g = client.post(f"{API}/navigation/goals", json={"location_id": "desk"}).get_json()
    client.post(f"{API}/motion/stop")
    assert client.get(f"{API}/navigation/goals/{g['id']}").get_json()["status"] == "canceled"
    g = client.post(f"{API}/navigation/goals", json={"x": 4.0, "y": 2.0}).get_json()  # far from here
    r = client.delete(f"{API}/navigation/goals/{g['id']}")
    assert r.status_code == 200 and r.get_json()["status"] == "canceled"
    assert client.get(f"{API}/robot").get_json()["mode"] == "idle"
    r = client.get(f"{API}/navigation/goals/current")
    assert r.status_code == 404 and r.get_json()["error"]["code"] == "no_active_goal"


def test_map_png(client):
    r = client.get(f"{API}/map.png")
    assert r.status_code == 200 and r.mimetype == "image/png" and r.data[:4] == b"\x89PNG"


def test_no_path_leaves_a_running_move_to_alone(client):
    g = client.post(f"{API}/motion/move_to", json={"x": 0.0, "y": 0.0, "theta": 1.0}).get_json()
    r = client.post(f"{API}/navigation/goals", json={"location_id": "closet"})
    assert r.status_code == 409
    assert client.get(f"{API}/navigation/goals/{g['id']}").get_json()["status"] in ("active", "succeeded")
    nav = client.post(f"{API}/navigation/goals", json={"location_id": "hall"}).get_json()
    old = client.get(f"{API}/navigation/goals/{g['id']}").get_json()
    assert old["status"] in ("canceled", "succeeded")
    if old["status"] == "canceled":
        assert nav["id"] in old["reason"]
    assert wait_goal(client, nav["id"])["status"] == "succeeded"
