"""Navigation routes over the real Navigator and the real sim (test client, time-scale 20):
plans without moving, goals by location id and by pose, preemption, cancel by teleop / stop /
DELETE, 404 unknown_location, 409 no_path, and the map image."""
from __future__ import annotations

import io
import math
import time

import numpy as np
import pytest
from PIL import Image

from server.navigation.render import COLOURS
from tests.support.live_server import in_process_app

API = "/api/v1"
PATH_RGB, ROBOT_RGB = (0, 170, 0), (255, 200, 0)   # server/navigation/render.py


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


def map_png(client) -> tuple[np.ndarray, object, float]:
    """The decoded RGB image and a map point -> pixel function (from the map's own geometry:
    the image is the grid scaled by width_px / columns, row 0 of the map at the bottom)."""
    r = client.get(f"{API}/map.png")
    assert r.status_code == 200 and r.mimetype == "image/png"
    img = np.asarray(Image.open(io.BytesIO(r.data)).convert("RGB"))
    info = client.get(f"{API}/map").get_json()
    cols, rows = info["width"], info["height"]
    scale = img.shape[1] / cols
    assert img.shape[0] == round(rows * scale)

    def px(x: float, y: float) -> tuple[int, int]:
        u = (x - info["origin"][0]) / info["resolution"] * scale
        v = img.shape[0] - (y - info["origin"][1]) / info["resolution"] * scale
        return int(u), int(v)
    return img, px, scale * 0.25 / info["resolution"]   # the robot marker's radius in px (0.25 m)


def colour_at(img: np.ndarray, uv: tuple[int, int]) -> tuple[int, ...]:
    return tuple(int(c) for c in img[uv[1], uv[0]])


def test_map_png(client):
    """The robot marker at the robot's pose, each location's ring at its place, and the path drawn
    only while a goal is active, along the goal's path."""
    img, px, rad = map_png(client)
    pose = client.get(f"{API}/robot").get_json()["pose"]
    u, v = px(pose["x"], pose["y"])
    side = pose["theta"] + math.pi / 2     # beside the heading line, inside the disc
    assert colour_at(img, (int(u + 0.5 * rad * math.cos(side)), int(v - 0.5 * rad * math.sin(side)))) == ROBOT_RGB
    assert colour_at(img, (int(u + 1.5 * rad), v)) != ROBOT_RGB            # a disc of that size, not more
    assert not (img == PATH_RGB).all(axis=2).any()                          # no goal: no path
    locations = client.get(f"{API}/locations").get_json()["locations"]
    for k, loc in enumerate(locations):
        if math.hypot(loc["x"] - pose["x"], loc["y"] - pose["y"]) < 0.6:
            continue   # under the robot marker
        lu, lv = px(loc["x"], loc["y"])
        ring = [colour_at(img, (int(lu + (0.6 * rad - 1) * math.cos(a)), int(lv + (0.6 * rad - 1) * math.sin(a))))
                for a in np.linspace(0.5 * math.pi, 1.5 * math.pi, 9)]   # the left half (the name is on the right)
        assert sum(c == COLOURS[k % len(COLOURS)] for c in ring) >= 7, (loc["id"], ring)
    goal = client.post(f"{API}/navigation/goals", json={"location_id": "desk"}).get_json()
    img, px, rad = map_png(client)
    after = client.get(f"{API}/navigation/goals/{goal['id']}").get_json()
    client.post(f"{API}/motion/stop")
    pose = client.get(f"{API}/robot").get_json()["pose"]
    assert after["path"] == goal["path"] and len(goal["path"]) >= 2   # the path the image was drawn with
    along = [(x0 + f * (x1 - x0), y0 + f * (y1 - y0)) for (x0, y0), (x1, y1) in zip(goal["path"], goal["path"][1:])
             for f in np.linspace(0.0, 1.0, max(2, int(math.hypot(x1 - x0, y1 - y0) / 0.1)))]
    points = [p for p in along if math.hypot(p[0] - pose["x"], p[1] - pose["y"]) > 0.6
              and all(math.hypot(p[0] - loc["x"], p[1] - loc["y"]) > 0.4 for loc in locations)]
    assert len(points) >= 5
    assert all(colour_at(img, px(*p)) == PATH_RGB for p in points)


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


def test_move_to_succeeds_within_two_cm_and_one_degree(client):
    """The contract's move_to accuracy, checked against the sim's ground truth."""
    before = true_pose(client)
    g = client.post(f"{API}/motion/move_to", json={"x": 0.5, "y": 0.1, "theta": 0.3}).get_json()
    done = wait_goal(client, g["id"])
    assert done["status"] == "succeeded", done
    c, s = math.cos(before["theta"]), math.sin(before["theta"])
    want = (before["x"] + 0.5 * c - 0.1 * s, before["y"] + 0.5 * s + 0.1 * c, before["theta"] + 0.3)
    p = true_pose(client)
    assert math.hypot(p["x"] - want[0], p["y"] - want[1]) <= 0.02
    assert abs(math.remainder(p["theta"] - want[2], 2 * math.pi)) <= math.radians(1.0)
    assert done["distance_remaining"] <= 0.02
