"""The page's server side without a browser: the token-adding proxy, the live snapshot, the
chat endpoints' errors and the command line — against a LIVE robot server (real sim)."""
from __future__ import annotations

import socket
import subprocess
import sys

import pytest

from dialogue.web.app import create_web_app
from tests.support.live_server import ROOT, LiveServer, free_port

TOKEN = "web-app-token-55"


@pytest.fixture(scope="module")
def server():
    with LiveServer(time_scale=20, token=TOKEN) as srv:
        yield srv


@pytest.fixture(scope="module")
def web(server):
    return create_web_app(server.url, TOKEN).test_client()


def test_proxy_adds_the_token_and_passes_answers_through(web, server):
    assert server.session.get(f"{server.base}/api/v1/robot", headers={"Authorization": ""}).status_code == 401
    r = web.get("/api/v1/robot")
    assert r.status_code == 200 and "pose" in r.get_json()
    r = web.post("/api/v1/navigation/goals", json={"location_id": "nowhere"})
    assert r.status_code == 404 and r.get_json()["error"]["code"] == "unknown_location"
    r = web.post("/api/v1/motion/move_toward", data="{bad", content_type="application/json")
    assert r.status_code == 400 and r.get_json()["error"]["code"] == "malformed_json"
    r = web.get("/api/v1/navigation/plan?location_id=retail")
    assert r.status_code == 200 and r.get_json()["length_m"] > 1
    png = web.get("/api/v1/map/grid.png")
    assert png.status_code == 200 and png.mimetype == "image/png" and png.data[:4] == b"\x89PNG"


def test_wrong_token_is_the_servers_401(server):
    bad = create_web_app(server.url, "not-the-token").test_client()
    r = bad.get("/api/v1/robot")
    assert r.status_code == 401 and r.get_json()["error"]["code"] == "unauthorized"
    live = bad.get("/web/live").get_json()
    assert live["connected"] is False and "token" in live["error"]


def test_live_snapshot_has_everything_the_page_draws(web, server):
    server.post("/speech", json={"text": "Welcome to the lab."})
    live = web.get("/web/live?speech_after=0&chat_after=0").get_json()
    assert live["connected"] is True
    assert {"pose", "head", "leds", "mode"} <= set(live["robot"])
    assert "actuators" in live["state"] and live["goal"] is None and live["obstacles"] == []
    assert len(live["scan"]["ranges"]) > 10
    assert live["speech"]["utterances"][-1]["text"] == "Welcome to the lab."
    assert "chat" not in live                        # no chat hub in this app
    assert "scan" not in web.get("/web/live?scan=0").get_json()
    for bad in ("speech_after=-1", "chat_after=x", "speech_after=1e9"):
        r = web.get(f"/web/live?{bad}")
        assert r.status_code == 400 and r.get_json()["error"]["field"] in ("speech_after", "chat_after")


def test_chat_without_models_and_bad_requests_are_clear(web):
    r = web.post("/chat/turn", json={"text": "hello"})
    assert r.status_code == 503 and r.get_json()["error"]["code"] == "chat_unavailable"
    assert web.post("/chat/reset").status_code == 503
    assert web.get("/nothing-here").get_json()["error"]["code"] == "not_found"
    assert web.put("/api/v1/robot").status_code == 405
    r = web.post("/api/v1/speech", data=b"x" * (70 * 1024), content_type="application/json")
    assert r.status_code == 413


def test_unreachable_server_is_a_502_not_a_crash():
    dead = create_web_app(f"http://127.0.0.1:{free_port()}/api/v1", None, timeout=1.0).test_client()
    r = dead.get("/api/v1/robot")
    assert r.status_code == 502 and r.get_json()["error"]["code"] == "robot_unreachable"
    live = dead.get("/web/live").get_json()
    assert live["connected"] is False and "cannot be reached" in live["error"]
    assert dead.get("/").status_code == 200 and b"polinav" in dead.get("/").data


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "dialogue.web", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=60)


def test_cli_refuses_public_address_taken_port_and_bad_url():
    r = _cli("--host", "0.0.0.0", "--no-chat")
    assert r.returncode == 2 and "no login" in r.stderr
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        sock.listen()
        r = _cli("--port", str(sock.getsockname()[1]), "--no-chat")
    assert r.returncode == 2 and "cannot listen" in r.stderr and "Traceback" not in r.stderr
    r = _cli("--server", "localhost:5000", "--no-chat")
    assert r.returncode == 2 and "http" in r.stderr
