"""The page's server side without a browser: the token-adding proxy, the live snapshot, the
chat endpoints' errors and the command line — against a LIVE robot server (real sim)."""
from __future__ import annotations

import os
import socket
import subprocess
import sys
import time

import pytest
import requests

from dialogue.web.app import create_web_app
from dialogue.web.auth import COOKIE
from tests.support.live_server import ROOT, LiveServer, free_port

TOKEN = "web-app-token-55"
PAGE_TOKEN = "page-token-7Qx2-not-the-robots"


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


def _leaks_robot_token(r) -> bool:
    return TOKEN.encode() in r.get_data() or any(TOKEN in v for _k, v in r.headers.items())


def test_page_token_gates_every_page_api_and_proxy_request(server):
    app = create_web_app(server.url, TOKEN, web_token=PAGE_TOKEN)
    anon = app.test_client()
    for method, path in (("GET", "/"), ("GET", "/static/app.js"), ("GET", "/web/config"), ("GET", "/web/live"),
                         ("POST", "/chat/turn"), ("POST", "/chat/reset"), ("GET", "/api/v1/robot"),
                         ("POST", "/api/v1/motion/move_toward"), ("DELETE", "/api/v1/navigation/goals/current"),
                         ("GET", "/api/v1/speech/latest.wav"), ("GET", "/nothing-here")):
        r = anon.open(path, method=method, json={"x": 0.5, "y": 0, "theta": 0})
        assert r.status_code == 401, (method, path, r.status_code)
        assert r.get_json()["error"]["code"] == "unauthorized" and "?token=" in r.get_json()["error"]["message"]
        assert not _leaks_robot_token(r)
    assert anon.get("/api/v1/robot", headers={"Authorization": f"Bearer {TOKEN}"}).status_code == 401  # robot's ≠ page's
    assert anon.get("/?token=wrong-token-of-the-same-len").status_code == 401
    assert anon.get(f"/web/live?token={PAGE_TOKEN}").status_code == 401       # the token in a URL only opens the page
    assert anon.get("/", headers={"Cookie": f"{COOKIE}={PAGE_TOKEN}"}).status_code == 401   # the cookie is not the token
    assert server.get("/robot").json()["mode"] == "idle"                      # nothing above reached the robot

    bearer = {"Authorization": f"Bearer {PAGE_TOKEN}"}
    r = anon.get("/api/v1/robot", headers=bearer)
    assert r.status_code == 200 and "pose" in r.get_json()
    assert anon.get("/web/live", headers=bearer).get_json()["connected"] is True


def test_page_token_in_the_url_sets_a_strict_httponly_cookie(server):
    browser = create_web_app(server.url, TOKEN, web_token=PAGE_TOKEN).test_client()
    r = browser.get(f"/?token={PAGE_TOKEN}")
    assert r.status_code == 303 and r.headers["Location"] == "/"             # the token leaves the address bar
    set_cookie = r.headers["Set-Cookie"]
    assert set_cookie.startswith(f"{COOKIE}=") and "HttpOnly" in set_cookie and "SameSite=Strict" in set_cookie
    assert PAGE_TOKEN not in set_cookie and TOKEN not in set_cookie
    for path in ("/", "/static/app.js", "/web/config", "/web/live", "/api/v1/robot", "/api/v1/map/grid.png"):
        r = browser.get(path)
        assert r.status_code == 200, path
        assert not _leaks_robot_token(r), path
    r = browser.post("/api/v1/navigation/goals", json={"location_id": "nowhere"})
    assert r.status_code == 404 and r.get_json()["error"]["code"] == "unknown_location"   # forwarded to the robot


def test_bad_page_tokens_are_refused_in_code():
    for bad in ("", "short", "has a space in it", TOKEN):
        with pytest.raises(ValueError):
            create_web_app("http://127.0.0.1:1/api/v1", TOKEN, web_token=bad)


def _cli(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "dialogue.web", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=60, env={**os.environ, "POLINAV_WEB_TOKEN": "", **(env or {})})


def test_cli_on_a_public_address_needs_a_page_token(server):
    r = _cli("--host", "0.0.0.0", "--no-chat")
    assert r.returncode == 2 and "needs a page token" in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    r = _cli("--host", "0.0.0.0", "--public", "--no-chat")                   # the old flag is no way round it
    assert r.returncode == 2 and "needs a page token" in r.stderr
    r = _cli("--host", "0.0.0.0", "--no-chat", "--web-token", "short")
    assert r.returncode == 2 and "at least 12 characters" in r.stderr
    r = _cli("--host", "0.0.0.0", "--no-chat", env={"POLINAV_TOKEN": TOKEN, "POLINAV_WEB_TOKEN": TOKEN})
    assert r.returncode == 2 and "differ from the robot token" in r.stderr

    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "dialogue.web", "--host", "0.0.0.0", "--port", str(port),
                             "--server", server.url, "--no-chat"], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True,
                            env={**os.environ, "POLINAV_TOKEN": TOKEN, "POLINAV_WEB_TOKEN": PAGE_TOKEN})
    try:
        url = f"http://127.0.0.1:{port}"
        deadline = time.monotonic() + 30
        while True:
            assert proc.poll() is None and time.monotonic() < deadline, "the page server did not start"
            try:
                first = requests.get(f"{url}/api/v1/robot", timeout=2)
                break
            except requests.ConnectionError:
                time.sleep(0.2)
        assert first.status_code == 401 and TOKEN not in first.text
        http = requests.Session()
        opened = http.get(f"{url}/?token={PAGE_TOKEN}", timeout=5)             # follows the 303 with the cookie
        assert opened.status_code == 200 and b"polinav" in opened.content and opened.url == f"{url}/"
        r = http.get(f"{url}/api/v1/robot", timeout=5)
        assert r.status_code == 200 and "pose" in r.json() and TOKEN not in r.text
        assert requests.get(f"{url}/web/live", headers={"Authorization": f"Bearer {PAGE_TOKEN}"},
                            timeout=5).json()["connected"] is True
    finally:
        proc.terminate()
        out = proc.communicate(timeout=10)[0]
    assert "/?token=<page token>" in out and PAGE_TOKEN not in out


def test_cli_refuses_taken_port_and_bad_url():
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        sock.listen()
        r = _cli("--port", str(sock.getsockname()[1]), "--no-chat")
    assert r.returncode == 2 and "cannot listen" in r.stderr and "Traceback" not in r.stderr
    r = _cli("--server", "localhost:5000", "--no-chat")
    assert r.returncode == 2 and "http" in r.stderr


def test_stale_models_leave_the_page_running_with_a_clear_chat_error(server):
    from dialogue.web.chat import ChatHub

    def stale_checkpoint(_text: str) -> dict:
        raise ValueError("checkpoint models/checkpoints/nlu/hrnn was trained for other labels")

    hub = ChatHub(server.url, TOKEN, nlu=stale_checkpoint, features=stale_checkpoint)
    assert hub.start() is False and "other labels" in hub.error and "make train" in hub.error
    web = create_web_app(server.url, TOKEN, hub).test_client()
    r = web.post("/chat/turn", json={"text": "hello"})
    assert r.status_code == 503 and "make train" in r.get_json()["error"]["message"]
    live = web.get("/web/live").get_json()
    assert live["connected"] is True and live["chat_status"]["ready"] is False
