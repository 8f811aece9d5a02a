"""Lockstep (`controller.lockstep`) on the real pybullet sim at x15, with an artificial CPU hog
in the same process (a busy thread fights the navigator and the sim thread for the GIL, as the
other engineers' training fights them for the cores): the sim waits for the control loop, so
the loop keeps its 15 cycles per robot second; without lockstep it falls (printed, not asserted:
how far depends on the machine). Shutdown with the loop's hold live returns."""
from __future__ import annotations

import threading
import time

import pytest

from server.backends.base import Pose2D
from server.goals import Goal
from tests.test_navigation_sim import BY_ID, session

ROBOT_S = 6.0        # robot seconds measured, while a goal runs (localizer, costmap, controller busy)
WALL_LIMIT = 120.0   # hang guard on a loaded machine


def busy(stop: threading.Event) -> None:
    x = 0
    while not stop.is_set():
        x += 1


def cycles_per_robot_second(lockstep: bool, hog: bool) -> tuple[float, float, dict]:
    """(cycles per robot s, robot s measured, sim lockstep health) while driving retail -> tourism."""
    start, to = BY_ID["retail"], BY_ID["tourism"]
    backend, nav = session(Pose2D(start["x"], start["y"], start["theta"]), noise=0.03, controller__lockstep=lockstep)
    stop = threading.Event()
    hogs = [threading.Thread(target=busy, args=(stop,), daemon=True) for _ in range(2 if hog else 0)]
    try:
        goal = nav.go_to_pose(Pose2D(to["x"], to["y"], to["theta"]), Goal(kind="navigate", target={"location_id": "tourism"}))
        for h in hogs:
            h.start()
        t0, c0 = backend.time(), nav.cycles
        deadline = time.monotonic() + WALL_LIMIT
        while backend.time() - t0 < ROBOT_S and time.monotonic() < deadline and goal.is_active:
            time.sleep(0.02)
        t1, c1 = backend.time(), nav.cycles
        details = backend.health().details
    finally:
        stop.set()
        for h in hogs:
            h.join()
        nav.shutdown()
        backend.shutdown()
    return (c1 - c0) / max(t1 - t0, 1e-9), t1 - t0, details


@pytest.mark.timeout(300)
def test_lockstep_keeps_the_control_rate_under_a_cpu_hog():
    rate, robot_s, details = cycles_per_robot_second(lockstep=True, hog=True)
    free_rate, free_s, _ = cycles_per_robot_second(lockstep=False, hog=True)
    print(f"cycles per robot s under a GIL hog: lockstep {rate:.1f} ({robot_s:.1f} robot s, real-time factor "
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
