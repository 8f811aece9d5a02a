"""The depth camera on a qi session of its own (server/backends/naoqi/depth_link.py) against the
fake robot over the real qi protocol: the robot sees a second connection once frames are asked
for; a stop goes through at once while frames stream; a frozen robot's depth call is reported in
the backend's words; the session follows the link through a robot killed and brought back, and
is closed with the backend."""
from __future__ import annotations

import math
import os
import signal
import threading

import pytest

from robot_sim.fake_naoqi.process import FakeRobotProcess
from server.backends.base import BackendUnavailable
from server.backends.naoqi import NaoqiBackend
from tests.test_naoqi_backend import SCALE, room_map, wait_until
from tests.test_naoqi_connection import _state


def connections_to(port: int) -> int:
    """ESTABLISHED TCP connections to 127.0.0.1:port (both ends are on this machine), as the
    kernel lists them: what the robot sees, not what the backend says of itself."""
    n = 0
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            with open(table) as f:
                rows = f.read().splitlines()[1:]
        except OSError:
            continue
        for row in rows:
            cols = row.split()
            if cols[3] == "01" and int(cols[2].rsplit(":", 1)[1], 16) == port:
                n += 1
    return n


def depth_returns(backend: NaoqiBackend) -> int:
    scan = backend.get_depth_scan()
    return 0 if scan is None else sum(math.isfinite(r) for r in scan.ranges)


def test_depth_frames_on_their_own_session_follow_the_link_and_never_hold_up_a_stop(tmp_path):
    proc = FakeRobotProcess(map_yaml=room_map(tmp_path), start=(-0.5, 0.0, 0.0), time_scale=SCALE)
    port = int(proc.url.rsplit(":", 1)[1])
    with proc:
        backend = NaoqiBackend(proc.url, start=proc.start_pose, time_scale=SCALE, connect_timeout=2.0,
                               call_timeout=0.5, reconnect_backoff=(0.2, 1.0))
        backend.start()
        streaming = threading.Event()
        errors: list[BaseException] = []

        def stream() -> None:
            while streaming.is_set():
                try:
                    backend.get_depth_scan()
                except BackendUnavailable as exc:
                    errors.append(exc)
                backend.sleep(0.05)

        try:
            assert connections_to(port) == 1
            wait_until(lambda: depth_returns(backend) > 50, what="a depth frame of the room's walls")
            assert connections_to(port) == 2   # the frames came on a second connection
            streaming.set()
            threading.Thread(target=stream, daemon=True).start()
            backend.move_toward(0.5, 0.0, 0.0)
            wait_until(lambda: backend.get_robot_velocity().vx > 0.05, what="the robot to move")
            backend.stop_move()
            wait_until(lambda: abs(backend.get_robot_velocity().vx) < 0.01, what="the stop")
            streaming.clear()
            assert errors == []

            os.kill(proc.proc.pid, signal.SIGSTOP)   # frozen: TCP stays up, nothing answers
            try:
                pid = proc.proc.pid
                wait_until(lambda: all(_state(pid, t) == "T" for t in os.listdir(f"/proc/{pid}/task")),
                           what="the robot process to stop")
                caught: list[BaseException] = []
                wait_until(lambda: _raises(lambda: backend.get_depth_scan(), caught), timeout=20.0,
                           what="a depth call to fail on the frozen robot")
                text = str(caught[-1])
                assert "did not answer" in text or "stopped answering" in text, text
                assert "Session closed" not in text and "Socket" not in text, text
                wait_until(lambda: backend.health().status == "disconnected", what="the link to be given up")
            finally:
                os.kill(proc.proc.pid, signal.SIGCONT)
            wait_until(lambda: backend.health().status == "ok", timeout=60.0, what="the reconnection")
            wait_until(lambda: _returns_quietly(backend) > 50, what="depth frames after the robot resumed")

            proc.kill()   # the robot vanishes: both sessions go
            wait_until(lambda: backend.health().status == "disconnected", what="the loss to be noticed")
            with pytest.raises(BackendUnavailable, match="robot at " + proc.url):
                backend.get_depth_scan()
            proc.launch()   # same port, a fresh robot
            wait_until(lambda: backend.health().status == "ok", timeout=60.0, what="the reconnection")
            wait_until(lambda: _returns_quietly(backend) > 50, what="depth frames from the fresh robot")
            wait_until(lambda: connections_to(port) == 2, what="two connections to the fresh robot")
            backend.shutdown()
            wait_until(lambda: connections_to(port) == 0, what="both sessions closed with the backend")
            assert "ALVideoDevice.unsubscribe" in [c[1] for c in proc.inspector().calls()]
        finally:
            streaming.clear()
            backend.shutdown()


def _raises(fn, into: list[BaseException]) -> bool:
    try:
        fn()
    except BackendUnavailable as exc:
        into.append(exc)
        return True
    return False


def _returns_quietly(backend: NaoqiBackend) -> int:
    try:
        return depth_returns(backend)
    except BackendUnavailable:   # a frame of the connection before, or the first after it, failed
        return 0
