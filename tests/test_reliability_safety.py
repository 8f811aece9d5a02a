"""Safety under load and faults, over real HTTP on loopback with the real sim at the real pace
(time-scale 1): a stop is honoured while 50 clients hammer the server, a teleop client that is
killed mid-drive leaves the robot stopped by the dead-man, conflicting goals sent at once end
with exactly one active goal, and a failing sim stops the robot and shows in /health instead of
hanging anything. (A server restart mid-tour is tests/test_dialogue_session.py::
test_server_killed_mid_tour_and_client_recovers.)"""
from __future__ import annotations

import contextlib
import json
import math
import subprocess
import sys
import threading
import time

import pytest
import requests

from tests.support.live_server import ROOT, LiveServer, free_port, write_test_world

# 50 clients in their own process (as real clients would be), each with its own keep-alive
# session, reading and writing the state and robot routes until the deadline
HAMMER = r"""
import json, random, sys, threading, time, requests
url, clients, seconds = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
calls = [("GET", "/robot", None), ("GET", "/state", None), ("GET", "/robot/scan", None),
         ("POST", "/state/politeness", {"dop": 1}), ("POST", "/state/politeness", {"dop": -1}),
         ("GET", "/health", None), ("GET", "/navigation/goals/current", None)]
statuses, errors, lock = {}, [], threading.Lock()
end = time.monotonic() + seconds
def client(seed):
    rng = random.Random(seed)
    with requests.Session() as http:
        while time.monotonic() < end:
            method, path, body = rng.choice(calls)
            try:
                r = http.request(method, url + path, json=body, timeout=30)
                with lock: statuses[r.status_code] = statuses.get(r.status_code, 0) + 1
            except requests.RequestException as exc:
                with lock: errors.append(type(exc).__name__)
threads = [threading.Thread(target=client, args=(i,)) for i in range(clients)]
[t.start() for t in threads]
print("started", flush=True)
[t.join() for t in threads]
print(json.dumps({"statuses": statuses, "errors": errors}), flush=True)
"""

# a teleop client that keeps the robot turning until it is killed
TELEOP = r"""
import sys, time, requests
url = sys.argv[1]
with requests.Session() as http:
    while True:
        http.post(url + "/motion/move_toward", json={"vx": 0.0, "vy": 0.0, "wz": 0.6}, timeout=5)
        print("sent", flush=True)
        time.sleep(0.1)
"""


@contextlib.contextmanager
def serve_in_process(folder, time_scale: float = 1.0, navigation: bool = True):
    """The real app on waitress on a loopback port, in this process, so the test can read the
    sim (robot time, ground truth) directly while clients talk HTTP. Yields (url, backend)."""
    from waitress import create_server

    from server import create_app, shutdown_app
    from server.config import ServerConfig

    map_yaml, loc_yaml = write_test_world(folder)
    app = create_app(ServerConfig(map_path=map_yaml, locations_path=loc_yaml, time_scale=time_scale),
                     navigation=navigation)
    port = free_port()
    server = create_server(app, host="127.0.0.1", port=port, threads=8)
    thread = threading.Thread(target=server.run, name="waitress", daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{port}/api/v1", app.extensions["polinav"].backend
    finally:
        server.close()
        thread.join(5)
        shutdown_app(app)


def speed(backend) -> float:
    v = backend.get_robot_velocity()
    return max(abs(v.vx), abs(v.vy), abs(v.wz))


def wait_still(backend, timeout_wall: float = 5.0) -> None:
    end = time.monotonic() + timeout_wall
    while speed(backend) > 1e-3 and time.monotonic() < end:
        time.sleep(0.002)


def test_stop_is_honoured_while_50_clients_hammer_the_server(tmp_path):
    with serve_in_process(tmp_path) as (url, backend):
        hammer = subprocess.Popen([sys.executable, "-c", HAMMER, url, "50", "12"], cwd=ROOT,
                                  stdout=subprocess.PIPE, text=True)
        try:
            assert hammer.stdout.readline().strip() == "started"
            time.sleep(1.0)
            http = requests.Session()
            results = []
            for trial in range(5):
                forward = 1.0 if trial % 2 == 0 else -1.0     # to and fro: stays inside the room
                for _ in range(6):                            # drive ~1.2 s (dead-man refreshed)
                    assert http.post(f"{url}/motion/move_toward", json={"vx": forward, "vy": 0, "wz": 0},
                                     timeout=30).status_code == 200
                    time.sleep(0.2)
                v0 = speed(backend)
                assert v0 > 0.1, v0                            # it is really driving
                p0, t0 = backend.get_true_position(), backend.time()
                r = http.post(f"{url}/motion/stop", json={}, timeout=30)
                t_ack, p_ack, v_ack = backend.time(), backend.get_true_position(), speed(backend)
                assert r.status_code == 200 and r.json() == {"stopped": True}
                wait_still(backend)
                t_still, p1 = backend.time(), backend.get_true_position()
                time.sleep(0.3)                               # and it stays still under the load
                p2 = backend.get_true_position()
                results.append({"v": v0, "v_ack": v_ack, "ack_s": t_ack - t0, "still_s": t_still - t0,
                                "travel": math.hypot(p1.x - p0.x, p1.y - p0.y),
                                "travel_after_ack": math.hypot(p1.x - p_ack.x, p1.y - p_ack.y),
                                "after": math.hypot(p2.x - p1.x, p2.y - p1.y)})
        finally:
            out, _ = hammer.communicate(timeout=60)
        summary = json.loads(out.strip().splitlines()[-1])
        print(json.dumps({"trials": results, "hammer": summary}))   # shown with pytest -s
        for res in results:
            # robot-time promises, measured in space so that this test's own polling (starved by
            # the server's threads in this process) cannot blur them:
            # once the server has taken the stop it stands still within 100 ms at the speed it had
            assert res["travel_after_ack"] <= res["v_ack"] * 0.100 + 1e-3, results
            # end to end, waiting behind 50 clients' requests included: well within 0.5 s
            assert res["travel"] <= 0.55 * 0.5, results
            assert res["after"] < 1e-3, results
        statuses = {int(k): n for k, n in summary["statuses"].items()}
        assert sum(statuses.values()) > 500 and max(statuses) < 500, summary
        assert not summary["errors"], summary


@pytest.fixture(scope="module")
def live(tmp_path_factory):
    map_yaml, loc_yaml = write_test_world(tmp_path_factory.mktemp("world"))
    with LiveServer("--map", str(map_yaml), "--locations", str(loc_yaml), time_scale=1.0) as srv:
        yield srv


def test_a_killed_teleop_client_leaves_the_robot_stopped(live):
    client = subprocess.Popen([sys.executable, "-c", TELEOP, live.url], cwd=ROOT, stdout=subprocess.PIPE, text=True)
    try:
        for _ in range(5):
            assert client.stdout.readline().strip() == "sent"
        end = time.monotonic() + 10
        while not (robot := live.get("/robot").json())["moving"] and time.monotonic() < end:
            time.sleep(0.05)
        assert robot["mode"] == "teleop" and robot["moving"], robot
    finally:
        client.kill()                                  # SIGKILL: no goodbye, no stop sent
        client.wait(5)
    theta0 = live.get("/robot").json()["true_pose"]["theta"]
    end = time.monotonic() + 10
    while (robot := live.get("/robot").json())["moving"] and time.monotonic() < end:
        time.sleep(0.02)
    assert not robot["moving"] and robot["mode"] == "idle", robot
    turned = abs(math.remainder(robot["true_pose"]["theta"] - theta0, 2 * math.pi))
    # at most the dead-man (0.5 s) plus braking at 0.6 rad/s, with slack for a loaded machine
    assert turned <= 0.6 * (0.5 + 0.1 + 0.4), turned
    time.sleep(0.5)
    still = live.get("/robot").json()
    assert not still["moving"] and still["true_pose"] == robot["true_pose"]


def test_conflicting_goals_at_once_leave_exactly_one_active(live):
    bodies = [("/navigation/goals", {"location_id": "desk"}), ("/navigation/goals", {"x": 3.0, "y": 1.0}),
              ("/navigation/goals", {"x": 2.0, "y": 3.0, "theta": 1.0}), ("/navigation/goals", {"location_id": "hall"}),
              ("/navigation/goals", {"location_id": "closet"}),   # unreachable: 409, never a goal
              ("/motion/move_to", {"x": 1.5, "y": 0.0, "theta": 0.0}), ("/motion/move_to", {"x": 0.0, "y": 0.0,
                                                                                             "theta": 3.0})] * 2
    for _ in range(3):
        live.post("/motion/stop")
        barrier = threading.Barrier(len(bodies))
        answers: list[requests.Response] = []

        def send(path: str, body: dict) -> None:
            with requests.Session() as http:
                barrier.wait(10)
                answers.append(http.post(f"{live.url}{path}", json=body, timeout=30))

        threads = [threading.Thread(target=send, args=pb) for pb in bodies]
        for t in threads:
            t.start()
        for t in threads:
            t.join(60)
        assert len(answers) == len(bodies)
        assert sorted({r.status_code for r in answers}) == [202, 409], [r.text for r in answers]
        ids = [r.json()["id"] for r in answers if r.status_code == 202]
        goals = [live.get(f"/navigation/goals/{i}").json() for i in ids]
        current = live.get("/navigation/goals/current").json()
        robot = live.get("/robot").json()
        running = [g for g in goals if g["status"] in ("pending", "active")]
        assert len(running) == 1, [(g["id"], g["status"]) for g in goals]
        assert current["id"] == running[0]["id"] == robot["goal_id"]
        others = [g for g in goals if g is not running[0]]
        assert all(g["status"] == "canceled" and g["reason"] for g in others), others
    live.post("/motion/stop")


def test_a_failing_sim_stops_the_robot_and_shows_in_health(tmp_path):
    with serve_in_process(tmp_path) as (url, backend):
        http = requests.Session()
        goal = http.post(f"{url}/navigation/goals", json={"location_id": "desk"}, timeout=30).json()
        end = time.monotonic() + 20
        while speed(backend) < 0.05 and time.monotonic() < end:
            time.sleep(0.02)
        assert speed(backend) >= 0.05                      # it is on its way
        backend.inject_fault("motor board not responding")
        end = time.monotonic() + 10
        while (health := http.get(f"{url}/health", timeout=5).json())["status"] == "ok" and time.monotonic() < end:
            time.sleep(0.02)
        assert health["status"] == "degraded" and health["backend_health"]["status"] == "error", health
        assert "motor board" in health["backend_health"]["reason"]
        assert speed(backend) == 0.0                        # the sim halted the base
        # nothing hangs: every route answers (timeout 5 s), commands are 503 in the error shape
        for method, path, body in (("GET", "/robot", None), ("GET", "/state", None), ("GET", "/robot/scan", None),
                                   ("POST", "/motion/move_toward", {"vx": 0.5, "vy": 0, "wz": 0}),
                                   ("POST", "/motion/move_to", {"x": 0.5, "y": 0, "theta": 0}),
                                   ("POST", "/navigation/goals", {"location_id": "hall"}),
                                   ("POST", "/motion/stop", {}), ("GET", "/navigation/goals/current", None)):
            r = http.request(method, f"{url}{path}", json=body, timeout=5)
            assert r.status_code < 500 or r.status_code == 503, (path, r.status_code, r.text)
            if r.status_code >= 400:
                assert set(r.json()["error"]) == {"code", "message", "field"}, r.text
        # the goal does not stay "active" with a dead robot under it
        end = time.monotonic() + 10
        while (g := http.get(f"{url}/navigation/goals/{goal['id']}", timeout=5).json())["status"] in (
                "pending", "active") and time.monotonic() < end:
            time.sleep(0.05)
        assert g["status"] in ("aborted", "canceled") and g["reason"], g
        robot = http.get(f"{url}/robot", timeout=5)
        assert robot.status_code == 503 or robot.json()["mode"] != "navigating", robot.text
