"""The real app over the SHIPPED lab map (data/maps/lab.yaml, data/locations.yaml) on the real
sim: 409 no_path for a goal inside a wall, outside the map and in the lab's one walled-off
pocket (behind the reception desk), with reasons that read as sentences; and the feedback a
client sees while a navigation goal runs."""
from __future__ import annotations

import math
import re
import time

import numpy as np
import pytest

from server import create_app, shutdown_app
from server.config import DATA, ServerConfig
from server.navigation.config import NavConfig
from server.navigation.costmap import Costmap
from server.navigation.map_io import load_map

API = "/api/v1"
LAB = load_map(DATA / "maps" / "lab.yaml")


@pytest.fixture(scope="module")
def app():
    application = create_app(ServerConfig(time_scale=20.0))
    try:
        yield application
    finally:
        shutdown_app(application)


@pytest.fixture
def client(app):
    c = app.test_client()
    c.post(f"{API}/motion/stop")
    return c


def walled_off_pocket() -> tuple[float, float]:
    """The centre cell of the smallest free region the robot's region does not reach (the lab's
    is the corner behind the reception desk); computed from the map, not hard-coded."""
    labels = Costmap(LAB, NavConfig.load().costmap).free_labels()
    ids, counts = np.unique(labels[labels > 0], return_counts=True)
    assert len(ids) >= 2, "the lab map has no walled-off free area"
    rows, cols = np.nonzero(labels == ids[np.argmin(counts)])
    k = len(rows) // 2
    xs, ys = LAB.cells_to_world(rows[k:k + 1], cols[k:k + 1])
    return float(xs[0]), float(ys[0])


def assert_reads_well(message: str) -> None:
    assert message.startswith("No path to the goal: ") and message.endswith(".") and not message.endswith("..")
    assert ".." not in message and not re.search(r"\d\.\d+\.\d", message), message  # no mangled numbers


def no_path(client, x: float, y: float) -> list[str]:
    """The 409 messages of POST /navigation/goals and GET /navigation/plan for (x, y)."""
    messages = []
    for r in (client.post(f"{API}/navigation/goals", json={"x": x, "y": y, "theta": 0.0}),
              client.get(f"{API}/navigation/plan?x={x}&y={y}")):
        assert r.status_code == 409, r.get_data(as_text=True)
        error = r.get_json()["error"]
        assert error["code"] == "no_path"
        assert_reads_well(error["message"])
        messages.append(error["message"])
    assert client.get(f"{API}/robot").get_json()["mode"] == "idle"  # nothing started
    return messages


def test_goal_inside_a_wall(client):
    x, y = 6.0, 2.5   # the wall between the entrance hall and retail
    r, c = LAB.world_to_cell(x, y)
    assert LAB.occupied[r, c]
    for message in no_path(client, x, y):
        assert message == "No path to the goal: the goal (6.00, 2.50) is inside a wall or an obstacle on the map."


def test_goal_outside_the_map(client):
    xmin, xmax, ymin, ymax = LAB.extent()
    for message in no_path(client, xmax + 4.0, 3.0):
        assert f"the goal ({xmax + 4.0:.2f}, 3.00) is outside the map, which spans x {xmin:.1f} to {xmax:.1f} m " \
               f"and y {ymin:.1f} to {ymax:.1f} m." in message


def test_goal_in_a_walled_off_area(client):
    x, y = walled_off_pocket()
    assert math.hypot(x - 0.4, y - 0.4) < 0.2   # behind the reception desk, in the hall's corner
    for message in no_path(client, x, y):
        assert f"there is no route to ({x:.2f}, {y:.2f}): the goal is in an area the robot cannot reach" in message


def test_feedback_while_a_goal_runs(client):
    """distance_remaining and eta_s fall, elapsed_s rises, the path is there, while it is active."""
    r = client.post(f"{API}/navigation/goals", json={"location_id": "education"})
    assert r.status_code == 202, r.get_data(as_text=True)
    goal_id, samples = r.get_json()["id"], []
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline:
        g = client.get(f"{API}/navigation/goals/{goal_id}").get_json()
        if g["status"] != "active":
            break
        if g["distance_remaining"] is not None:
            samples.append(g)
        time.sleep(0.1)
    assert g["status"] == "succeeded", g
    assert g["distance_remaining"] == 0.0 and g["eta_s"] == 0.0
    assert len(samples) >= 5, len(samples)
    dist = [s["distance_remaining"] for s in samples]
    eta = [s["eta_s"] for s in samples]
    elapsed = [s["elapsed_s"] for s in samples]
    assert all(b >= a for a, b in zip(elapsed, elapsed[1:])) and elapsed[-1] > elapsed[0] >= 0
    assert all(b <= a + 0.05 for a, b in zip(dist, dist[1:])), dist        # falls (along-path jitter only)
    assert dist[0] > 5.0 and dist[-1] < dist[0] - 4.0, dist
    assert all(e > 0 for e in eta) and eta[-1] < eta[0] - 5.0, eta
    loc = client.get(f"{API}/locations/education").get_json()
    for s in samples:
        path = s["path"]
        assert len(path) >= 2 and math.hypot(path[-1][0] - loc["x"], path[-1][1] - loc["y"]) < 0.05
        assert s["distance_remaining"] <= sum(math.dist(p, q) for p, q in zip(path, path[1:])) + 0.3
