"""`python -m server.teleop` driven through a pseudo-terminal against a live server: held keys
move the robot, releasing them stops it, q quits; without a terminal it refuses clearly.
(Space vs. release differ only in how soon they stop: that is timing, not tested here.)"""
from __future__ import annotations

import os
import pty
import subprocess
import sys
import time

import pytest

from tests.support.live_server import ROOT, LiveServer, write_test_world


@pytest.fixture(scope="module")
def srv(tmp_path_factory):
    map_yaml, loc_yaml = write_test_world(tmp_path_factory.mktemp("world"))
    with LiveServer("--map", str(map_yaml), "--locations", str(loc_yaml), time_scale=1.0) as server:
        yield server


def _mode_and_speed(srv) -> tuple[str, float]:
    r = srv.get("/robot").json()
    return r["mode"], abs(r["velocity"]["wz"])


def test_keys_drive_and_release_stops(srv):
    master, slave = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-m", "server.teleop", "--server", srv.url, "--speed", "0.8"],
                            cwd=ROOT, stdin=slave, stdout=slave, stderr=slave)
    os.close(slave)
    before = srv.get("/robot").json()["true_pose"]["theta"]
    try:
        seen_turning = False
        for _ in range(25):                 # hold "a" (turn left) like a key's auto-repeat, ~1.25 s
            os.write(master, b"a")
            time.sleep(0.05)
            mode, wz = _mode_and_speed(srv)
            seen_turning |= mode == "teleop" and wz > 0.05
        assert seen_turning
        deadline = time.monotonic() + 10    # released: teleop (or the dead-man) stops the robot
        while _mode_and_speed(srv)[0] != "idle" and time.monotonic() < deadline:
            time.sleep(0.05)
        mode, _ = _mode_and_speed(srv)
        assert mode == "idle"
        os.write(master, b"q")
        assert proc.wait(timeout=10) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(5)
        os.close(master)
    assert srv.get("/robot").json()["true_pose"]["theta"] - before > 0.1   # it turned left


def test_without_a_terminal_it_says_so():
    out = subprocess.run([sys.executable, "-m", "server.teleop"], cwd=ROOT, stdin=subprocess.DEVNULL,
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and "not a tty" in out.stderr
