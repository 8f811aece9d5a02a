"""Lockstep (`controller.lockstep`) on the real pybullet sim at x15, with CPU hogs: busy processes,
one more than there are cores here, fight the navigator and the sim thread for the cores (as a
model training beside the server does): the sim waits for the control loop, so the loop keeps its
15 cycles per robot second; without lockstep it falls (printed, not asserted: how far depends on
the machine). Shutdown with the loop's hold live returns.

Not tested here: busy *threads in the server's own process*. They starve the loop through the GIL
(the "convoy effect": each lock wait costs a GIL switch) until a cycle outlasts the hold's wall
lease and the sim runs free; `make bench` prints that case (docs/navigation.md, Limitations)."""
from __future__ import annotations

import os
import subprocess
import sys
import threading
import time

import pytest

from server.backends.base import Pose2D
from server.goals import Goal
from tests.test_navigation_sim import BY_ID, session

ROBOT_S = 6.0        # robot seconds measured, while a goal runs (localizer, costmap, controller busy)
WALL_LIMIT = 120.0   # hang guard on a loaded machine


def hog_processes(n: int) -> list[subprocess.Popen]:
    return [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(n)]


def cycles_per_robot_second(lockstep: bool, hog: bool) -> tuple[float, float, dict]:
    """(cycles per robot s, robot s measured, sim lockstep health) while driving retail -> tourism."""
    start, to = BY_ID["retail"], BY_ID["tourism"]
    backend, nav = session(Pose2D(start["x"], start["y"], start["theta"]), noise=0.03, controller__lockstep=lockstep)
    hogs: list[subprocess.Popen] = []
    try:
        goal = nav.go_to_pose(Pose2D(to["x"], to["y"], to["theta"]), Goal(kind="navigate", target={"location_id": "tourism"}))
        if hog:
            hogs = hog_processes((os.cpu_count() or 1) + 1)
        t0, c0 = backend.time(), nav.cycles
        deadline = time.monotonic() + WALL_LIMIT
        while backend.time() - t0 < ROBOT_S and time.monotonic() < deadline and goal.is_active:
            time.sleep(0.02)
        t1, c1 = backend.time(), nav.cycles
        details = backend.health().details
    finally:
        for h in hogs:
            h.kill()
            h.wait()
        nav.shutdown()
        backend.shutdown()
    return (c1 - c0) / max(t1 - t0, 1e-9), t1 - t0, details


@pytest.mark.timeout(300)
def test_lockstep_keeps_the_control_rate_under_a_cpu_hog():
    rate, robot_s, details = cycles_per_robot_second(lockstep=True, hog=True)
    free_rate, free_s, _ = cycles_per_robot_second(lockstep=False, hog=True)
    print(f"cycles per robot s under {(os.cpu_count() or 1) + 1} busy processes: lockstep {rate:.1f} ({robot_s:.1f} robot s, real-time factor "
          f"{details['real_time_factor']}, held {details['held_fraction']:.0%} of the wall time); "
          f"without lockstep {free_rate:.1f} ({free_s:.1f} robot s)")
    assert robot_s >= 0.5 * ROBOT_S, "the sim hardly advanced: lockstep froze it"
    assert rate >= 14.0
    assert details["held_wall_s"] > 0 and details["real_time_factor"] > 0
    assert free_s >= 0.5 * ROBOT_S


@pytest.mark.timeout(120)
def test_navigator_shutdown_with_its_hold_live_returns_and_releases():
    start = BY_ID["retail"]
    backend, nav = session(Pose2D(start["x"], start["y"], start["theta"]))
    try:
        t0 = backend.time()
        while backend.time() - t0 < 1.0 and nav.cycles < 10:
            time.sleep(0.01)
        closer = threading.Thread(target=nav.shutdown)
        closer.start(); closer.join(30.0)
        assert not closer.is_alive(), "navigator shutdown hung"
        assert backend.health().details["holds"] == 0          # released, not left to lapse
        t1 = backend.time()
        backend.sleep(1.0)                                      # the sim runs free again
        assert backend.time() >= t1 + 1.0 - 1e-9
        assert backend.health().details["hold_lease_expiries"] == 0
    finally:
        backend.shutdown()
