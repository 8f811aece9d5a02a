"""The Flask app over the real simulated Pepper, through Flask's test client: every route's
answers and every kind of bad input (always the error shape, naming the field, never a 500)."""
from __future__ import annotations

import json
import math
import time

import pytest
from openapi_spec_validator import validate

from server.openapi import ROUTES
from tests.support.live_server import in_process_app

API = "/api/v1"


@pytest.fixture(scope="module")
def app(tmp_path_factory):
    with in_process_app(tmp_path_factory.mktemp("world")) as application:
        yield application


@pytest.fixture
def client(app):
    c = app.test_client()
    c.post(f"{API}/motion/stop")
    c.post(f"{API}/state/reset")
    return c


def err(response, status: int, code: str | None = None, field: str | None = "-"):
    """Assert the error shape and return the error object."""
    assert response.status_code == status, response.get_data(as_text=True)
    body = response.get_json()
    assert set(body) == {"error"} and set(body["error"]) == {"code", "message", "field"}, body
    assert isinstance(body["error"]["message"], str) and len(body["error"]["message"]) > 10, body
    if code is not None:
        assert body["error"]["code"] == code, body
    if field != "-":
        assert body["error"]["field"] == field, body
    return body["error"]


BAD_BODIES = [
    ("/motion/move_toward", {"vx": 0.1, "vy": 0}, "missing_field", "wz"),
    ("/motion/move_toward", {"vx": "0.1", "vy": 0, "wz": 0}, "wrong_type", "vx"),
    ("/motion/move_toward", {"vx": True, "vy": 0, "wz": 0}, "wrong_type", "vx"),
    ("/motion/move_toward", {"vx": None, "vy": 0, "wz": 0}, "wrong_type", "vx"),
    ("/motion/move_toward", {"vx": 1.5, "vy": 0, "wz": 0}, "out_of_range", "vx"),
    ("/motion/move_toward", {"vx": 0, "vy": 0, "wz": -1.01}, "out_of_range", "wz"),
    ("/motion/move_toward", {"vx": 0, "vy": 0, "wz": 0, "speed": 1}, "unknown_field", "speed"),
    ("/motion/move_to", {"x": 1e9, "y": 0, "theta": 0}, "out_of_range", "x"),
    ("/motion/move_to", {"x": 1, "y": [0], "theta": 0}, "wrong_type", "y"),
    ("/motion/move_to", {"y": 0, "theta": 0}, "missing_field", "x"),
    ("/motion/move_to", {"x": 0, "y": 0, "theta": 7}, "out_of_range", "theta"),
    ("/motion/stop", {"now": True}, "unknown_field", "now"),
    ("/state/politeness", {"dop": 1.2}, "out_of_range", "dop"),
    ("/state/politeness", {"dop": "polite"}, "wrong_type", "dop"),
    ("/state/politeness", {}, "missing_field", "dop"),
    ("/state/reset", {"hard": 1}, "unknown_field", "hard"),
    ("/speech", {"text": ""}, "out_of_range", "text"),
    ("/speech", {"text": "   "}, "invalid_value", "text"),
    ("/speech", {"text": "x" * 501}, "out_of_range", "text"),
    ("/speech", {"text": 5}, "wrong_type", "text"),
    ("/speech", {"text": "a\u0000b"}, "invalid_value", "text"),
    ("/speech", {"text": "bell\u0007"}, "invalid_value", "text"),
    ("/navigation/goals", {}, "missing_field", "location_id"),
    ("/navigation/goals", {"x": 1.0}, "missing_field", "y"),
    ("/navigation/goals", {"location_id": "desk", "x": 1.0}, "invalid_value", "location_id"),
    ("/navigation/goals", {"location_id": "../etc"}, "invalid_value", "location_id"),
    ("/navigation/goals", {"location_id": 3}, "wrong_type", "location_id"),
    ("/sim/obstacles", {"x": 1, "y": 1, "size_x": 0}, "out_of_range", "size_x"),
    ("/sim/obstacles", {"x": 1}, "missing_field", "y"),
]


@pytest.mark.parametrize("path,body,code,field", BAD_BODIES, ids=[f"{p}-{c}-{f}" for p, _, c, f in BAD_BODIES])
def test_bad_bodies_are_400_naming_the_field(client, path, body, code, field):
    err(client.post(API + path, json=body), 400, code, field)


@pytest.mark.parametrize("raw", ['{"vx": NaN, "vy": 0, "wz": 0}', '{"vx": Infinity, "vy": 0, "wz": 0}',
                                 '{"vx": -Infinity, "vy": 0, "wz": 0}', '{"vx": 1e999, "vy": 0, "wz": 0}'])
def test_non_finite_numbers_are_refused(client, raw):
    e = err(client.post(f"{API}/motion/move_toward", data=raw, content_type="application/json"), 400)
    assert e["code"] in ("malformed_json", "not_finite")
    assert client.get(f"{API}/robot").get_json()["mode"] == "idle"  # nothing was commanded


@pytest.mark.parametrize("raw", ['{"vx": 0.1,', "[1, 2]", '"text"', "\xff\xfe", "null", "[" * 60000,
                                 '{"vx": ' + "[" * 20000, '{"vx": 1' + "0" * 5000 + "}"],
                         ids=["truncated", "array", "string", "not-utf8", "null", "deep-array", "deep-value",
                              "huge-int"])
def test_malformed_or_non_object_json(client, raw):
    err(client.post(f"{API}/motion/move_toward", data=raw.encode("latin-1"), content_type="application/json"), 400)


def test_wrong_content_type_and_size_limit(client):
    err(client.post(f"{API}/speech", data="text=hi", content_type="application/x-www-form-urlencoded"),
        415, "unsupported_media_type")
    err(client.post(f"{API}/speech", data=json.dumps({"text": "a" * 70000}), content_type="application/json"),
        413, "payload_too_large")


def test_unknown_route_and_method_are_in_shape(client):
    err(client.get(f"{API}/nowhere"), 404, "not_found")
    err(client.get("/"), 404, "not_found")
    e = client.put(f"{API}/robot")
    err(e, 405, "method_not_allowed")
    assert "GET" in e.headers["Allow"]


def test_query_validation_of_plan(client):
    err(client.get(f"{API}/navigation/plan?x=1&y=nan"), 400, None, "y")
    err(client.get(f"{API}/navigation/plan?x=abc&y=1"), 400, "wrong_type", "x")
    err(client.get(f"{API}/navigation/plan?x=1&y=1&x=2"), 400, "invalid_value", "x")
    err(client.get(f"{API}/navigation/plan?foo=1"), 400, "unknown_field", "foo")


def test_health_locations_and_map(client):
    h = client.get(f"{API}/health").get_json()
    assert h["status"] == "ok" and h["backend"] == "sim" and h["backend_health"]["status"] == "ok"
    locs = client.get(f"{API}/locations").get_json()["locations"]
    assert [loc["id"] for loc in locs] == ["hall", "desk", "closet"]
    assert client.get(f"{API}/locations/desk").get_json()["y"] == pytest.approx(2.8)
    err(client.get(f"{API}/locations/kitchen"), 404, "unknown_location")
    m = client.get(f"{API}/map").get_json()
    assert (m["width"], m["height"], m["resolution"]) == (120, 80, 0.05) and len(m["locations"]) == 3


def test_robot_reads_the_sim(client):
    r = client.get(f"{API}/robot").get_json()
    assert r["mode"] == "idle" and r["moving"] is False
    assert r["pose"]["x"] == pytest.approx(1.0, abs=0.02) and r["pose"]["y"] == pytest.approx(2.0, abs=0.02)
    assert r["true_pose"] is not None and len(r["leds"]["rgb"]) == 3
    scan = client.get(f"{API}/robot/scan").get_json()
    assert len(scan["ranges"]) > 10 and scan["angle_min"] < 0 < scan["angle_max"]
    assert all(v is None or scan["range_min"] <= v <= scan["range_max"] + 1e-6 for v in scan["ranges"])
    assert any(v is not None for v in scan["ranges"])


def _wait_for(client, predicate, timeout: float = 20.0):
    """Poll GET /robot until predicate(robot) holds (wall-time bound only so a bug cannot hang)."""
    deadline = time.monotonic() + timeout
    while True:
        robot = client.get(f"{API}/robot").get_json()
        if predicate(robot) or time.monotonic() > deadline:
            return robot
        time.sleep(0.02)


def test_politeness_drives_the_robot(client):
    neutral = client.get(f"{API}/state").get_json()
    assert neutral["dop_sum"] == 0 and neutral["actuators"]["voice_pitch"] == pytest.approx(1.0)
    state = None
    for _ in range(3):
        state = client.post(f"{API}/state/politeness", json={"dop": 0.9}).get_json()
    assert state["dop_sum"] == 3 and state["last_dop"] == 1 and state["turns"] == 3
    act = state["actuators"]
    assert act["head_pitch"] < 0 and act["max_vel_xy"] < neutral["actuators"]["max_vel_xy"]
    assert act["led_rgb"][1] > act["led_rgb"][0] and act["voice_pitch"] > 1.0
    robot = _wait_for(client, lambda r: abs(r["head"]["pitch"] - act["head_pitch"]) < 0.01
                      and max(abs(a - b) for a, b in zip(r["leds"]["rgb"], act["led_rgb"])) < 0.02)
    assert robot["head"]["pitch"] == pytest.approx(act["head_pitch"], abs=0.01)
    assert robot["leds"]["rgb"] == pytest.approx(act["led_rgb"], abs=0.02)
    app_backend = client.application.extensions["polinav"].backend
    assert app_backend.get_move_config().max_vel_xy == pytest.approx(act["max_vel_xy"])

    said = client.post(f"{API}/speech", json={"text": "Welcome to the lab."}).get_json()
    assert said["voice_pitch"] == pytest.approx(act["voice_pitch"]) and said["duration_s"] > 0

    for _ in range(12):  # impolite turns: the sum saturates at the lower end
        state = client.post(f"{API}/state/politeness", json={"dop": -1}).get_json()
    assert state["dop_sum"] == -5 and state["politeness"] == "impolite"
    act = state["actuators"]
    assert act["head_pitch"] > 0 and act["max_vel_xy"] == pytest.approx(0.55) and act["led_rgb"][0] > act["led_rgb"][1]
    robot = _wait_for(client, lambda r: abs(r["head"]["pitch"] - act["head_pitch"]) < 0.01)
    assert robot["head"]["pitch"] == pytest.approx(act["head_pitch"], abs=0.01)
    state = client.post(f"{API}/state/politeness", json={"dop": 0.2}).get_json()   # neutral: no change
    assert state["dop_sum"] == -5 and state["last_dop"] == 0
    reset = client.post(f"{API}/state/reset").get_json()
    assert reset["dop_sum"] == 0 and reset["turns"] == 0 and reset["actuators"] == neutral["actuators"]


def test_sim_obstacles(client):
    made = client.post(f"{API}/sim/obstacles", json={"x": 3.0, "y": 1.0, "size_x": 0.5, "size_y": 0.3})
    assert made.status_code == 201
    box = made.get_json()
    listed = client.get(f"{API}/sim/obstacles").get_json()["obstacles"]
    assert box in listed
    assert client.delete(f"{API}/sim/obstacles/{box['id']}").get_json() == {"deleted": True, "id": box["id"]}
    err(client.delete(f"{API}/sim/obstacles/{box['id']}"), 404, "unknown_obstacle")
    assert box not in client.get(f"{API}/sim/obstacles").get_json()["obstacles"]


def test_goal_routes(client):
    err(client.get(f"{API}/navigation/goals/g999999"), 404, "unknown_goal")
    err(client.delete(f"{API}/navigation/goals/nope"), 404, "unknown_goal")
    err(client.get(f"{API}/navigation/goals/current"), 404, "no_active_goal")
    goal = client.post(f"{API}/motion/move_to", json={"x": 2.0, "y": 0.0, "theta": 0.0})
    assert goal.status_code == 202
    g = goal.get_json()
    assert g["kind"] == "move_to" and g["status"] in ("pending", "active") and g["target"]["x"] == 2.0
    assert client.get(f"{API}/navigation/goals/current").get_json()["id"] == g["id"]
    assert client.get(f"{API}/robot").get_json()["mode"] == "move_to"
    canceled = client.delete(f"{API}/navigation/goals/{g['id']}").get_json()
    assert canceled["status"] == "canceled" and canceled["reason"]
    assert client.get(f"{API}/navigation/goals/{g['id']}").get_json()["status"] == "canceled"
    err(client.get(f"{API}/navigation/goals/current"), 404, "no_active_goal")


def test_openapi_document_validates_and_covers_every_route(client, app):
    doc = client.get(f"{API}/openapi.json").get_json()
    validate(doc)
    documented = {(r.method.upper(), r.path) for r in ROUTES}
    served = set()
    for rule in app.url_map.iter_rules():
        if rule.endpoint == "static":
            continue
        path = rule.rule.removeprefix(API).replace("<", "{").replace(">", "}")
        served |= {(m, path) for m in rule.methods - {"HEAD", "OPTIONS"}}
    assert served == documented
    for path, ops in doc["paths"].items():
        for op in ops.values():
            assert op["responses"], path
    schemas = doc["components"]["schemas"]
    assert "MoveTowardRequest" in schemas and "ErrorResponse" in schemas and "GoalResponse" in schemas
    assert schemas["MoveTowardRequest"]["properties"]["vx"]["maximum"] == 1.0
    assert not any("$defs" in json.dumps(s) for s in schemas.values())


def test_no_route_answers_500_to_garbage(client):
    """Every documented POST route with a string, a list and a nested object as its body."""
    for spec in ROUTES:
        if spec.method != "post":
            continue
        for body in ('"x"', "[]", '{"a": {"b": [1, {"c": null}]}}', "{}", "1e400"):
            r = client.post(API + spec.path, data=body, content_type="application/json")
            assert r.status_code < 500, (spec.path, body, r.get_data(as_text=True))
            if r.status_code >= 400:
                err(r, r.status_code)
    client.post(f"{API}/motion/stop")


def test_move_toward_cancels_a_move_to_and_says_so(client):
    g = client.post(f"{API}/motion/move_to", json={"x": 1.5, "y": 0.0, "theta": 0.0}).get_json()
    assert client.post(f"{API}/motion/move_toward", json={"vx": 0.2, "vy": 0, "wz": 0}).get_json()["accepted"]
    goal = client.get(f"{API}/navigation/goals/{g['id']}").get_json()
    assert goal["status"] == "canceled" and "teleop" in goal["reason"]
    assert client.get(f"{API}/robot").get_json()["mode"] == "teleop"
    assert client.post(f"{API}/motion/stop").get_json() == {"stopped": True}
    robot = _wait_for(client, lambda r: not r["moving"])
    assert robot["mode"] == "idle" and not robot["moving"]
    assert math.isfinite(robot["pose"]["x"])


def test_speech_reaches_the_sim_with_the_voice_pitch(client, app):
    client.post(f"{API}/state/politeness", json={"dop": -1})
    said = client.post(f"{API}/speech", json={"text": "Follow me to the desk."}).get_json()
    log = app.extensions["polinav"].backend.speech_log()
    last = log[-1]
    text = getattr(last, "text", None) or last["text"]
    pitch = getattr(last, "pitch_shift", None) or getattr(last, "pitch", None)
    assert text == "Follow me to the desk."
    if pitch is not None:
        assert pitch == pytest.approx(said["voice_pitch"])
    assert said["voice_pitch"] > 1.0


def test_a_failed_robot_is_503_and_unhealthy(tmp_path):
    with in_process_app(tmp_path, navigation=False) as broken:
        c = broken.test_client()
        broken.extensions["polinav"].backend.inject_fault("motor board not responding")
        deadline = time.monotonic() + 10   # the fault strikes at the sim's next step
        while (health := c.get(f"{API}/health").get_json())["status"] == "ok" and time.monotonic() < deadline:
            time.sleep(0.01)
        assert health["status"] == "degraded" and health["backend_health"]["status"] == "error"
        assert "motor board" in health["backend_health"]["reason"]
        for path, body in (("/motion/move_toward", {"vx": 0.1, "vy": 0, "wz": 0}),
                           ("/motion/move_to", {"x": 0.5, "y": 0, "theta": 0}),
                           ("/speech", {"text": "Hello there."}),             # say
                           ("/state/politeness", {"dop": 0.8})):              # head angles and LEDs
            e = err(c.post(API + path, json=body), 503, "robot_unavailable")
            assert "motor board" in e["message"]
        assert health["backend"] == "sim" and c.get(f"{API}/health").status_code == 200  # monitors poll it
        motion = broken.extensions["polinav"].motion     # the refused move_to is not left pending
        refused = [g for g in motion._goals.values() if g.kind == "move_to"]
        assert refused and all(g.status == "aborted" and "motor board" in g.reason for g in refused)
        assert c.get(f"{API}/robot").status_code in (200, 503)


def _first_still(backend, timeout_robot_s: float = 3.0) -> float:
    """Robot time at which the base first reports zero velocity (polled from the sim)."""
    t_end = backend.time() + timeout_robot_s
    while backend.time() < t_end:
        v = backend.get_robot_velocity()
        if max(abs(v.vx), abs(v.vy), abs(v.wz)) < 1e-3:
            return backend.time()
        time.sleep(0.002)
    return math.inf


def test_deadman_and_stop_in_robot_time(tmp_path):
    """At the real pace (time-scale 1): the dead-man stops the base about deadman_s of robot time
    after the last command but not while commands keep coming, POST /motion/stop leaves it
    stationary within 100 ms, and a stop cancels a running move_to well before its target."""
    with in_process_app(tmp_path, time_scale=1.0, navigation=False) as app1:
        c, backend = app1.test_client(), app1.extensions["polinav"].backend
        c.post(f"{API}/motion/move_toward", json={"vx": 0.0, "vy": 0.0, "wz": 0.8})
        t_cmd = backend.time()
        time.sleep(0.1)
        assert abs(backend.get_robot_velocity().wz) > 0.05      # it turns
        t_still = _first_still(backend)
        # robot seconds: not before the dead-man, and not much after it plus the 0.1 s stop
        # (the slack covers this test's own polling on a loaded machine)
        assert 0.5 - 0.05 <= t_still - t_cmd <= 0.5 + 0.1 + 0.25, t_still - t_cmd
        t0 = prev = backend.time()
        while backend.time() - t0 < 1.5:   # a held key: commands every 0.1 s keep it going past 0.5 s
            now = backend.time()
            c.post(f"{API}/motion/move_toward", json={"vx": 0.0, "vy": 0.0, "wz": 0.8})
            if now - t0 > 0.3 and backend.time() - prev < 0.3:   # (a stalled test may leave real gaps)
                assert abs(backend.get_robot_velocity().wz) > 0.05
                assert c.get(f"{API}/robot").get_json()["mode"] == "teleop"
            prev = now
            time.sleep(0.1)
        t_stop = backend.time()
        c.post(f"{API}/motion/stop")
        assert _first_still(backend) - t_stop <= 0.1 + 0.15   # the 0.1 s stop + request handling

        goal = c.post(f"{API}/motion/move_to", json={"x": 0.0, "y": 0.0, "theta": 3.0}).get_json()
        time.sleep(0.5)                                       # a 3 rad turn takes > 3 s at 1 rad/s
        assert c.post(f"{API}/motion/stop").get_json() == {"stopped": True}
        g = c.get(f"{API}/navigation/goals/{goal['id']}").get_json()
        assert g["status"] == "canceled" and "stop" in g["reason"]
        _first_still(backend)
        theta = backend.get_true_position().theta
        assert abs(math.remainder(theta - goal["target"]["map_theta"], 2 * math.pi)) > 0.5  # stopped early
        time.sleep(0.2)
        assert abs(math.remainder(backend.get_true_position().theta - theta, 2 * math.pi)) < 0.01
