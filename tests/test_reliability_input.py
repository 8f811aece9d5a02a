"""Property-based tests of every request body, query and path parameter, through Flask's test
client over the real app (pybullet sim, navigator, test room): whatever arrives — any JSON
value, NaN/inf, huge numbers, wrong types, missing or unknown fields, 10,000-deep nesting,
bodies over the limit, other content types — the answer is a 4xx in the contract's error shape
naming the field where there is one, never a 5xx and never a command that was half-taken."""
from __future__ import annotations

import json
import math
import string
from urllib.parse import quote

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from server.openapi import ROUTES
from tests.support.live_server import in_process_app

API = "/api/v1"
FUZZ = settings(max_examples=60, deadline=None, database=None, derandomize=True,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
POSTS = [r.path for r in ROUTES if r.method == "post" and r.body is not None]
# one valid body per route; the properties break one field of it at a time
VALID = {"/motion/move_toward": {"vx": 0.0, "vy": 0.0, "wz": 0.0},
         "/motion/move_to": {"x": 0.0, "y": 0.0, "theta": 0.0},
         "/navigation/goals": {"x": 1.0, "y": 2.0, "theta": 0.0},
         "/state/politeness": {"dop": 0.0},
         "/speech": {"text": "Hello."},
         "/sim/obstacles": {"x": 5.5, "y": 3.5, "size_x": 0.2, "size_y": 0.2},
         "/motion/stop": {}, "/state/reset": {}, "/robot/leave_station": {},
         "/robot/tablet": {"url": "http://192.168.1.20:8000/"},
         # map building (docs/mapping.md)
         "/mapping": {"explore": False}, "/mapping/save": {"name": "fuzz_map"},
         "/map": {"yaml": "data/maps/lab.yaml"}, "/locations": {"id": "fuzz", "name": "Fuzz"},
         "/locations/save": {"name": "fuzz_locations"}}
NUMERIC = [(path, key) for path, body in VALID.items() for key, value in body.items() if isinstance(value, float)]
# Optional fields (navigation goals' x, y, theta): null means "not given", which is valid
# (PUT /state/behaviour's model is checked field by field in tests/test_study_server.py)
NULLABLE = {(r.path, name) for r in ROUTES if r.method == "post" and r.body is not None
            for name, info in r.body.model_fields.items() if not info.is_required() and info.default is None}
REQUIRED = [(r.path, name) for r in ROUTES if r.method == "post" and r.body is not None
            for name, info in r.body.model_fields.items() if info.is_required()]

json_leaf = st.one_of(st.none(), st.booleans(), st.integers(), st.floats(allow_nan=False, allow_infinity=False),
                      st.text(max_size=20))
json_value = st.recursive(json_leaf, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                             st.dictionaries(st.text(max_size=8), inner, max_size=4)),
                          max_leaves=12)
# what a number field must refuse: other types, and numbers that are not finite or far too large
not_a_number = st.one_of(st.none(), st.booleans(), st.text(max_size=10), st.lists(json_leaf, max_size=3),
                         st.dictionaries(st.text(max_size=5), json_leaf, max_size=3))
# ... and numbers (as JSON text) beyond every range of the API, up to 400 digits and 1e999
huge = st.one_of(st.integers(min_value=10**6, max_value=10**400).map(str),
                 st.integers(max_value=-10**6, min_value=-10**400).map(str),
                 st.floats(min_value=1e6, allow_infinity=False).map(repr),
                 st.sampled_from(["1e999", "-1e999", "1e308", "-0.1e400"]))
non_finite_literal = st.sampled_from(["NaN", "Infinity", "-Infinity"])


@pytest.fixture(scope="module")
def app(tmp_path_factory):
    with in_process_app(tmp_path_factory.mktemp("world")) as application:
        yield application


@pytest.fixture(scope="module")
def client(app):
    return app.test_client()


def post_raw(client, path: str, raw: str | bytes, content_type: str = "application/json"):
    r = client.post(API + path, data=raw, content_type=content_type)
    if r.status_code < 300 and path.startswith(("/motion/", "/navigation/")):
        client.post(f"{API}/motion/stop")          # a valid command moved the robot: reset it
    return r


def error_of(r, *statuses: int) -> dict:
    """The error object of a 4xx in the contract's shape (statuses: the allowed ones)."""
    assert r.status_code in statuses, (r.status_code, r.get_data(as_text=True)[:300])
    body = r.get_json()
    assert body is not None and set(body) == {"error"}, r.get_data(as_text=True)[:300]
    e = body["error"]
    assert set(e) == {"code", "message", "field"} and e["code"] and e["message"], e
    return e


def body_with(path: str, key: str, raw_value: str) -> str:
    """The valid body of `path` as JSON text with `key` set to the JSON text `raw_value`."""
    parts = [f"{json.dumps(k)}: {raw_value if k == key else json.dumps(v)}" for k, v in VALID[path].items()]
    if key not in VALID[path]:
        parts.append(f"{json.dumps(key)}: {raw_value}")
    return "{" + ", ".join(parts) + "}"


# --- any body at all ----------------------------------------------------------------------
@pytest.mark.parametrize("path", POSTS)
@FUZZ
@given(value=json_value)
def test_any_json_body_is_answered_in_shape(client, path, value):
    r = post_raw(client, path, json.dumps(value))
    if r.status_code >= 300:
        error_of(r, 400, 404, 409)


@pytest.mark.parametrize("path", POSTS)
@FUZZ
@given(raw=st.binary(max_size=200))
def test_any_bytes_are_answered_in_shape(client, path, raw):
    r = post_raw(client, path, raw)
    if r.status_code >= 300:
        error_of(r, 400, 404, 409)


# --- one field broken at a time: the error names it ----------------------------------------
@pytest.mark.parametrize("path,key", NUMERIC, ids=[f"{p}.{k}" for p, k in NUMERIC])
@FUZZ
@given(bad=not_a_number)
def test_a_number_field_of_another_type_is_named(client, path, key, bad):
    if bad is None and (path, key) in NULLABLE:
        return
    e = error_of(post_raw(client, path, body_with(path, key, json.dumps(bad))), 400)
    assert e["field"] == key and e["code"] == "wrong_type", e


@pytest.mark.parametrize("path,key", NUMERIC, ids=[f"{p}.{k}" for p, k in NUMERIC])
@FUZZ
@given(bad=huge)
def test_a_huge_or_infinite_number_is_named(client, path, key, bad):
    e = error_of(post_raw(client, path, body_with(path, key, bad)), 400)
    assert e["field"] == key and e["code"] in ("out_of_range", "not_finite"), e


@pytest.mark.parametrize("path,key", NUMERIC, ids=[f"{p}.{k}" for p, k in NUMERIC])
@settings(max_examples=3, deadline=None, database=None)
@given(literal=non_finite_literal)
def test_nan_and_infinity_literals_are_refused_naming_the_field(client, path, key, literal):
    e = error_of(post_raw(client, path, body_with(path, key, literal)), 400)
    assert e["field"] == key, e


@pytest.mark.parametrize("path,key", REQUIRED, ids=[f"{p}.{k}" for p, k in REQUIRED])
def test_a_missing_required_field_is_named(client, path, key):
    body = {k: v for k, v in VALID[path].items() if k != key}
    e = error_of(post_raw(client, path, json.dumps(body)), 400)
    assert e["field"] == key and e["code"] == "missing_field", e


@pytest.mark.parametrize("path", POSTS)
@FUZZ
@given(name=st.text(min_size=1, max_size=30), value=json_leaf)
@example(name="function-", value=None)  # found by the fuzz in a clean-clone run: a key shaped like
@example(name="model-x", value=1)       # pydantic's validator names was dropped from the error's field
def test_an_unknown_field_is_named(client, path, name, value):
    if name in VALID[path] or name in ("location_id", "theta", "size_x", "size_y"):
        return
    e = error_of(post_raw(client, path, body_with(path, name, json.dumps(value))), 400)
    assert e["code"] == "unknown_field" and e["field"] == name, e


@FUZZ
@given(text=st.text(max_size=600))
def test_any_speech_text_is_said_or_refused_naming_text(client, text):
    r = post_raw(client, "/speech", json.dumps({"text": text}))
    if r.status_code == 200:
        assert r.get_json()["text"] == text and text.strip()
    else:
        assert error_of(r, 400)["field"] == "text"


@FUZZ
@given(loc=st.one_of(st.text(max_size=80), st.integers(), st.lists(st.integers(), max_size=2)))
def test_any_location_id_is_navigated_or_refused_naming_it(client, loc):
    r = post_raw(client, "/navigation/goals", json.dumps({"location_id": loc}))
    if r.status_code >= 300:
        e = error_of(r, 400, 404, 409)
        assert e["field"] == "location_id" or e["code"] in ("unknown_location", "no_path"), e


# --- nesting, size, content type ---------------------------------------------------------
@pytest.mark.parametrize("path", POSTS)
@pytest.mark.parametrize("shape", ["object", "array", "in-a-field"])
def test_10000_deep_json_is_a_400(client, path, shape):
    depth = 10_000
    nested = {"object": '{"a":' * depth + "1" + "}" * depth,   # 60 kB: under the 64 KiB limit
              "array": "[" * depth + "]" * depth}.get(shape)
    if nested is None:
        key = next(iter(VALID[path]), "x")
        nested = body_with(path, key, "[" * depth + "]" * depth)
    e = error_of(post_raw(client, path, nested), 400)
    assert e["code"] in ("malformed_json", "wrong_type", "unknown_field"), e


@pytest.mark.parametrize("path", POSTS)
def test_a_body_over_the_limit_is_a_413(client, app, path):
    limit = app.config["MAX_CONTENT_LENGTH"]
    body = json.dumps({"text": "a" * limit})
    assert error_of(post_raw(client, path, body), 413)["code"] == "payload_too_large"


@pytest.mark.parametrize("path", [p for p in POSTS if VALID[p]])
@FUZZ
@given(ctype=st.one_of(st.sampled_from(["text/plain", "application/x-www-form-urlencoded", "multipart/form-data",
                                        "application/xml", "application/merge-patch+json", "text/json",
                                        "application/octet-stream"]),
                       st.tuples(st.sampled_from(["text", "image", "application", "x"]),
                                 st.text(string.ascii_lowercase + "-.+", min_size=1, max_size=12))
                       .map("/".join).filter(lambda c: c != "application/json")))
def test_another_content_type_is_a_415(client, path, ctype):
    e = error_of(post_raw(client, path, json.dumps(VALID[path]), content_type=ctype), 415)
    assert e["code"] == "unsupported_media_type", e


def test_json_with_a_charset_is_still_json(client):
    r = post_raw(client, "/state/politeness", json.dumps({"dop": 0.0}), "application/json; charset=utf-8")
    assert r.status_code == 200, r.get_data(as_text=True)


# --- queries and path parameters --------------------------------------------------------
QUERIES = [r.path for r in ROUTES if r.query is not None]


@pytest.mark.parametrize("path", QUERIES)
@FUZZ
@given(query=st.dictionaries(st.sampled_from(["x", "y", "theta", "location_id", "after", "z"])
                             | st.text(max_size=6), st.text(max_size=12) | huge, max_size=4))
def test_any_query_is_answered_in_shape(client, path, query):
    qs = "&".join(f"{quote(k)}={quote(v)}" for k, v in query.items())
    r = client.get(f"{API}{path}?{qs}")
    if r.status_code >= 300:
        e = error_of(r, 400, 404, 409)
        assert (e["code"] in ("no_path", "unknown_location", "missing_field") or e["field"] in query
                or e["field"] is None), (query, e)
    else:
        assert r.get_json() is not None


PARAM_ROUTES = [(r.method, r.path) for r in ROUTES if "{" in r.path]


@pytest.mark.parametrize("method,path", PARAM_ROUTES, ids=[f"{m} {p}" for m, p in PARAM_ROUTES])
@FUZZ
@given(value=st.text(min_size=1, max_size=200))
def test_any_path_parameter_is_answered_in_shape(client, method, path, value):
    url = API + path.replace(path[path.index("{"):path.index("}") + 1], quote(value, safe=""))
    r = client.open(url, method=method.upper())
    if r.status_code >= 300:
        error_of(r, 404, 405)
    elif method == "delete":
        client.post(f"{API}/motion/stop")


def test_the_robot_never_moved_from_a_refused_command(client):
    """After all of the above (every command refused or stopped at once), a last bad move is
    refused and the robot is idle."""
    error_of(post_raw(client, "/motion/move_toward", '{"vx": NaN, "vy": 0, "wz": 0}'), 400)
    robot = client.get(f"{API}/robot").get_json()
    assert robot["mode"] == "idle" and math.isfinite(robot["pose"]["x"])
