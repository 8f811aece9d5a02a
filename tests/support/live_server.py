"""`LiveServer`: the real `python -m server` as a subprocess on a free 127.0.0.1 port.

    from tests.support.live_server import LiveServer

    with LiveServer(time_scale=20) as srv:             # waits until GET /health answers
        r = srv.get("/robot")                           # requests.Response (token header added)
        srv.post("/motion/move_to", json={"x": 0.5, "y": 0, "theta": 0})
        srv.url                                         # "http://127.0.0.1:PORT/api/v1"
        srv.restart()                                   # same port, same options, fresh process
        srv.kill()                                      # SIGKILL (crash test); srv.start() again
    # leaving the block stops it (SIGTERM, then SIGKILL after `stop_timeout`)

Arguments: `*args` extra command-line options (e.g. "--map", "x.yaml", "--backend", "naoqi",
"--robot-url", ...); `time_scale` (default 20); `token` (passed with --token and sent as
`Authorization: Bearer` by the helpers); `port` (default: a free one); `env` (extra
environment); `host`; `startup_timeout` (wall seconds to wait for /health, default 90);
`wait_ok` (wait for /health status "ok", not only for any answer; default True).
`in_process_app(folder)` is the same app in-process (for Flask's test client), over the test world.
`.log_text()` is the server's stdout+stderr so far (printed on start-up failure).
Every instance is also stopped at interpreter exit, so a failing test never leaks a server.
"""
from __future__ import annotations

import atexit
import contextlib
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
import weakref
from pathlib import Path
from typing import Any

import requests

ROOT = Path(__file__).resolve().parents[2]
_ALIVE: "weakref.WeakSet[LiveServer]" = weakref.WeakSet()


def free_port(host: str = "127.0.0.1") -> int:
    with socket.socket() as sock:
        sock.bind((host, 0))
        return sock.getsockname()[1]


class LiveServerError(RuntimeError):
    """The server did not come up; the message holds the tail of its log."""


class LiveServer:
    def __init__(self, *args: str, time_scale: float = 20.0, token: str | None = None, port: int | None = None,
                 env: dict[str, str] | None = None, host: str = "127.0.0.1", startup_timeout: float = 90.0,
                 stop_timeout: float = 10.0, wait_ok: bool = True, python: str | None = None) -> None:
        self.args, self.time_scale, self.token = list(args), time_scale, token
        self.host, self.port = host, port or free_port(host)
        self.env, self.startup_timeout, self.stop_timeout, self.wait_ok = env or {}, startup_timeout, stop_timeout, wait_ok
        self.python = python or sys.executable
        self.proc: subprocess.Popen | None = None
        self.startup_s: float | None = None   # wall seconds from spawn to /health (last start)
        self._log = tempfile.NamedTemporaryFile(prefix="polinav-server-", suffix=".log", delete=False)
        self.session = requests.Session()
        if token:
            self.session.headers["Authorization"] = f"Bearer {token}"

    # --- addresses ------------------------------------------------------------------------
    @property
    def base(self) -> str:
        return f"http://{self.host}:{self.port}"

    @property
    def url(self) -> str:
        return f"{self.base}/api/v1"

    def command(self) -> list[str]:
        cmd = [self.python, "-m", "server", "--host", self.host, "--port", str(self.port),
               "--time-scale", str(self.time_scale)]
        if self.token:
            cmd += ["--token", self.token]
        return cmd + self.args

    # --- life cycle -----------------------------------------------------------------------
    def start(self) -> "LiveServer":
        if self.running:
            return self
        env = {**os.environ, "PYTHONUNBUFFERED": "1", **self.env}
        t0 = time.perf_counter()
        self.proc = subprocess.Popen(self.command(), cwd=ROOT, env=env, stdout=self._log, stderr=subprocess.STDOUT,
                                     stdin=subprocess.DEVNULL)
        _ALIVE.add(self)
        try:
            self._wait_healthy()
        except BaseException:
            self.kill()
            raise
        self.startup_s = time.perf_counter() - t0
        return self

    def _wait_healthy(self) -> None:
        deadline = time.monotonic() + self.startup_timeout
        last = "no answer"
        while time.monotonic() < deadline:
            if self.proc is not None and self.proc.poll() is not None:
                raise LiveServerError(f"server exited with status {self.proc.returncode}:\n{self.log_text()[-3000:]}")
            try:
                r = requests.get(f"{self.url}/health", timeout=2)
                if r.status_code == 200 and (not self.wait_ok or r.json().get("status") == "ok"):
                    return
                last = f"{r.status_code} {r.text[:200]}"
            except requests.RequestException as exc:
                last = type(exc).__name__
            time.sleep(0.1)
        raise LiveServerError(f"server not healthy after {self.startup_timeout} s ({last}):\n{self.log_text()[-3000:]}")

    @property
    def running(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def stop(self) -> int | None:
        """SIGTERM (graceful: the robot is stopped), SIGKILL after stop_timeout; the exit status."""
        if self.proc is None:
            return None
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(self.stop_timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5)
        code = self.proc.returncode
        self.proc = None
        return code

    def kill(self) -> None:
        """SIGKILL at once (a crash, for recovery tests)."""
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(5)
        self.proc = None

    def restart(self) -> "LiveServer":
        self.stop()
        return self.start()

    def log_text(self) -> str:
        self._log.flush()
        return Path(self._log.name).read_text(errors="replace")

    def __enter__(self) -> "LiveServer":
        return self.start()

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def close(self) -> None:
        self.stop()
        self.session.close()
        try:
            self._log.close()
            os.unlink(self._log.name)
        except OSError:
            pass

    # --- requests (path relative to /api/v1; the token header is added) ---------------------
    def request(self, method: str, path: str, **kw: Any) -> requests.Response:
        kw.setdefault("timeout", 30)
        return self.session.request(method, f"{self.url}{path}", **kw)

    def get(self, path: str, **kw: Any) -> requests.Response:
        return self.request("GET", path, **kw)

    def post(self, path: str, json: Any = None, **kw: Any) -> requests.Response:
        return self.request("POST", path, json=json if json is not None else {}, **kw)

    def delete(self, path: str, **kw: Any) -> requests.Response:
        return self.request("DELETE", path, **kw)

    def wait_goal(self, goal_id: str, timeout: float = 60.0) -> dict[str, Any]:
        """Poll GET /navigation/goals/{id} until it is final (wall timeout); the goal object."""
        deadline = time.monotonic() + timeout
        while True:
            goal = self.get(f"/navigation/goals/{goal_id}").json()
            if goal.get("status") in ("succeeded", "aborted", "canceled") or time.monotonic() > deadline:
                return goal
            time.sleep(0.05)


@atexit.register
def _cleanup() -> None:
    for srv in list(_ALIVE):
        try:
            srv.kill()
        except Exception:
            pass


def write_test_world(folder: str | Path) -> tuple[Path, Path]:
    """A small world for server tests, written into `folder`: a 6 m x 4 m room (5 cm cells,
    walls 10 cm thick) with a closed 1 m closet at x 4.5..5.5, y 0.3..1.3; locations "hall"
    (1, 2) — the start — "desk" (4, 2.8) and "closet" (5, 0.8, unreachable). Returns the map
    YAML and locations YAML paths (pass them as --map / --locations)."""
    import numpy as np
    import yaml

    from server.navigation.map_io import OccupancyGrid, save_map

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    res = 0.05
    data = np.zeros((80, 120), dtype=np.int8)   # rows = y (0 at the bottom), cols = x
    data[:2, :] = data[-2:, :] = 100
    data[:, :2] = data[:, -2:] = 100
    r0, r1, c0, c1 = int(0.3 / res), int(1.3 / res), int(4.5 / res), int(5.5 / res)
    data[r0:r1, c0:c0 + 2] = data[r0:r1, c1 - 2:c1] = 100
    data[r0:r0 + 2, c0:c1] = data[r1 - 2:r1, c0:c1] = 100
    map_yaml = save_map(OccupancyGrid(data=data, resolution=res, origin=(0.0, 0.0, 0.0), name="testroom"),
                        folder / "testroom.yaml")
    locations = {"start": {"x": 1.0, "y": 2.0, "theta": 0.0}, "locations": [
        {"id": "hall", "name": "Hall", "x": 1.0, "y": 2.0, "theta": 0.0, "description": "where the robot waits"},
        {"id": "desk", "name": "Desk", "x": 4.0, "y": 2.8, "theta": 1.5708, "description": "the reception desk"},
        {"id": "closet", "name": "Closet", "x": 5.0, "y": 0.8, "theta": 0.0, "description": "closed off"},
    ]}
    loc_yaml = folder / "locations.yaml"
    loc_yaml.write_text(yaml.safe_dump(locations, sort_keys=False))
    return Path(map_yaml), loc_yaml


@contextlib.contextmanager
def in_process_app(folder: str | Path, time_scale: float = 20.0, **config: Any):
    """The real Flask app (real sim backend, navigator) over `write_test_world(folder)`, for
    Flask's test client; shut down (robot stopped, sim released) when the block ends."""
    from server import create_app, shutdown_app
    from server.config import ServerConfig

    navigation = config.pop("navigation", True)
    map_yaml, loc_yaml = write_test_world(folder)
    app = create_app(ServerConfig(map_path=map_yaml, locations_path=loc_yaml, time_scale=time_scale, **config),
                     navigation=navigation)
    try:
        yield app
    finally:
        shutdown_app(app)
