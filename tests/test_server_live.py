"""`python -m server` as a real process on a loopback port, over the real sim at time-scale 20:
motion accuracy, a blocked move_to, the teleop dead-man, stop, and the command-line rules
(token, loopback, start-up errors)."""
from __future__ import annotations

import math
import subprocess
import sys
import time

import pytest
import requests

from tests.support.live_server import ROOT, LiveServer, free_port, write_test_world

WALL_X = 5.9  # inner face of the test room's east wall (m)


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    return write_test_world(tmp_path_factory.mktemp("world"))


@pytest.fixture(scope="module")
def srv(world):
    map_yaml, loc_yaml = world
    with LiveServer("--map", str(map_yaml), "--locations", str(loc_yaml), time_scale=20) as server:
        yield server


def robot(srv) -> dict:
    r = srv.get("/robot")
    assert r.status_code == 200, r.text
    return r.json()


def wait_robot(srv, predicate, timeout: float = 30.0) -> dict:
    """Poll GET /robot until predicate holds (the wall bound only keeps a bug from hanging)."""
    deadline = time.monotonic() + timeout
    while True:
        state = robot(srv)
        if predicate(state) or time.monotonic() > deadline:
            return state
        time.sleep(0.02)


def home(srv) -> dict:
    """Stop and hand back the robot's current state (tests start where the last one ended)."""
    assert srv.post("/motion/stop").json() == {"stopped": True}
    return wait_robot(srv, lambda r: not r["moving"])


def ang_diff(a: float, b: float) -> float:
    return abs(math.atan2(math.sin(a - b), math.cos(a - b)))


def test_move_to_lands_within_2cm_and_1deg(srv):
    home(srv)
    moves = [(0.8, 0.3, 0.6), (-0.4, 0.0, -1.2), (0.0, -0.5, 0.0)]
    for dx, dy, dth in moves:
        p = robot(srv)["true_pose"]
        goal = srv.post("/motion/move_to", json={"x": dx, "y": dy, "theta": dth})
        assert goal.status_code == 202, goal.text
        done = srv.wait_goal(goal.json()["id"])
        assert done["status"] == "succeeded", done
        q = robot(srv)["true_pose"]
        c, s = math.cos(p["theta"]), math.sin(p["theta"])
        ex, ey = p["x"] + c * dx - s * dy, p["y"] + s * dx + c * dy
        assert math.hypot(q["x"] - ex, q["y"] - ey) <= 0.02, (p, q, (ex, ey))
        assert ang_diff(q["theta"], p["theta"] + dth) <= math.radians(1.0)
    assert robot(srv)["mode"] == "idle"


def test_move_to_into_a_wall_stops_short_and_says_why(srv):
    state = home(srv)
    pose = state["true_pose"]
    turn = srv.post("/motion/move_to", json={"x": 0.0, "y": 0.0, "theta": -pose["theta"]}).json()  # face +x
    assert srv.wait_goal(turn["id"])["status"] == "succeeded"
    pose = robot(srv)["true_pose"]
    goal = srv.post("/motion/move_to", json={"x": WALL_X + 1.0 - pose["x"], "y": 0.0, "theta": 0.0}).json()
    done = srv.wait_goal(goal["id"])
    assert done["status"] == "aborted", done
    assert done["reason"] and "short of the target" in done["reason"]
    end = robot(srv)
    assert end["true_pose"]["x"] + 0.24 < WALL_X + 1e-3, end  # base radius 0.24 m: never into the wall
    assert end["true_pose"]["x"] > WALL_X - 1.0                # and it did drive towards it
    assert not end["moving"] and end["mode"] == "idle"
    back = srv.post("/motion/move_to", json={"x": -2.5, "y": 0.0, "theta": 0.0}).json()
    assert srv.wait_goal(back["id"])["status"] == "succeeded"


def test_teleop_stops_by_itself_after_the_deadman(srv):
    home(srv)
    before = robot(srv)["true_pose"]
    r = srv.post("/motion/move_toward", json={"vx": 0.5, "vy": 0.0, "wz": 0.0}).json()
    assert r == {"accepted": True, "deadman_s": 0.5}
    stopped = wait_robot(srv, lambda s: s["mode"] == "idle" and not s["moving"])
    assert stopped["mode"] == "idle" and not stopped["moving"]
    travelled = math.hypot(stopped["true_pose"]["x"] - before["x"], stopped["true_pose"]["y"] - before["y"])
    # at most 0.5 * 0.35 m/s for 0.5 s plus braking: far less than a robot that never stopped
    assert 0.0 < travelled < 0.25, travelled
    later = robot(srv)["true_pose"]
    assert math.hypot(later["x"] - stopped["true_pose"]["x"], later["y"] - stopped["true_pose"]["y"]) < 0.005


def test_politeness_reaches_the_robot_over_http(srv):
    srv.post("/state/reset")
    for dop in (1, 1, 0.5):
        state = srv.post("/state/politeness", json={"dop": dop}).json()
    act = state["actuators"]
    r = wait_robot(srv, lambda s: abs(s["head"]["pitch"] - act["head_pitch"]) < 0.01
                   and max(abs(a - b) for a, b in zip(s["leds"]["rgb"], act["led_rgb"])) < 0.02)
    assert r["head"]["pitch"] == pytest.approx(act["head_pitch"], abs=0.01) and r["head"]["pitch"] < 0
    assert r["leds"]["rgb"] == pytest.approx(act["led_rgb"], abs=0.02)
    assert srv.post("/speech", json={"text": "This way, please."}).json()["voice_pitch"] == act["voice_pitch"]
    srv.post("/state/reset")


def test_health_is_public_but_everything_else_needs_the_token(world):
    map_yaml, loc_yaml = world
    with LiveServer("--map", str(map_yaml), "--locations", str(loc_yaml), token="s3cret", time_scale=20) as s:
        assert requests.get(f"{s.url}/health", timeout=5).json()["status"] == "ok"
        for path in ("/robot", "/openapi.json", "/state"):
            r = requests.get(f"{s.url}{path}", timeout=5)
            assert r.status_code == 401 and r.json()["error"]["code"] == "unauthorized"
        bad = requests.post(f"{s.url}/motion/stop", json={}, headers={"Authorization": "Bearer wrong"}, timeout=5)
        assert bad.status_code == 401
        assert s.get("/robot").status_code == 200  # the helper sends the right token
        doc = s.get("/openapi.json").json()
        assert doc["components"]["securitySchemes"]["bearer"]["scheme"] == "bearer"
        s.restart()                                # a fresh process on the same port
        assert s.get("/state").json()["turns"] == 0
        assert s.stop() == 0                       # SIGTERM: graceful, exit status 0
        assert "Traceback" not in s.log_text()


def test_token_from_the_environment(world):
    map_yaml, loc_yaml = world
    with LiveServer("--map", str(map_yaml), "--locations", str(loc_yaml), env={"POLINAV_TOKEN": "from-env"}) as s:
        assert requests.get(f"{s.url}/robot", timeout=5).status_code == 401
        ok = requests.get(f"{s.url}/robot", headers={"Authorization": "Bearer from-env"}, timeout=5)
        assert ok.status_code == 200 and ok.json()["mode"] == "idle"


def run_cli(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "server", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=120, env=env)


def test_public_address_without_a_token_is_refused(world):
    out = run_cli("--host", "0.0.0.0", "--port", str(free_port()), "--map", str(world[0]))
    assert out.returncode != 0 and "without a token" in out.stderr and "Traceback" not in out.stderr


@pytest.mark.parametrize("args,words", [
    (("--map", "/nonexistent/map.yaml"), "/nonexistent/map.yaml"),
    (("--locations", "/nonexistent/locations.yaml"), "locations file not found"),
    (("--time-scale", "0"), "--time-scale"),
    (("--backend", "naoqi"), "--robot-url"),
    (("--threads", "0"), "--threads"),
    (("--deadman", "nan"), "--deadman"),
])
def test_startup_errors_are_one_sentence(world, args, words):
    map_yaml, loc_yaml = world
    base = ["--port", str(free_port()), "--map", str(map_yaml), "--locations", str(loc_yaml)]
    out = run_cli(*base, *args)
    assert out.returncode == 2 and words in out.stderr, out.stderr
    assert "Traceback" not in out.stderr and len(out.stderr.strip().splitlines()) == 1


def test_port_in_use_is_reported(srv, world):
    out = run_cli("--port", str(srv.port), "--map", str(world[0]), "--locations", str(world[1]))
    assert out.returncode == 2 and f"cannot listen on 127.0.0.1:{srv.port}" in out.stderr
    assert "Traceback" not in out.stderr


def test_concurrent_clients_never_get_a_5xx_and_stop_wins(srv):
    """Four clients mixing teleop, move_to, navigation, stop and reads at once (waitress threads,
    the dead-man, the navigator and the sim all running): no 5xx, and a final stop stops it."""
    import random
    import threading

    calls = [("POST", "/motion/move_toward", {"vx": 0.3, "vy": 0.0, "wz": 0.5}),
             ("POST", "/motion/move_to", {"x": 0.2, "y": 0.0, "theta": 0.3}),
             ("POST", "/navigation/goals", {"location_id": "desk"}),
             ("POST", "/navigation/goals", {"location_id": "closet"}),
             ("POST", "/motion/stop", {}), ("POST", "/state/politeness", {"dop": -1}),
             ("GET", "/robot", None), ("GET", "/navigation/goals/current", None), ("GET", "/robot/scan", None)]
    statuses: list[int] = []

    def client(seed: int) -> None:
        rng = random.Random(seed)
        with requests.Session() as http:
            for _ in range(40):
                method, path, body = rng.choice(calls)
                r = http.request(method, f"{srv.url}{path}", json=body, timeout=30)
                statuses.append(r.status_code)

    threads = [threading.Thread(target=client, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(120)
    assert len(statuses) == 160 and max(statuses) < 500, sorted(set(statuses))
    assert srv.post("/motion/stop").json() == {"stopped": True}
    end = wait_robot(srv, lambda s: not s["moving"] and s["mode"] == "idle")
    assert end["mode"] == "idle" and not end["moving"]
    srv.post("/state/reset")
    assert "Traceback" not in srv.log_text()
