"""Lockstep pacing of the real threaded PepperSim by its controller (`pace`): a hold stops the
sim at that time while its lease is live, a release or a lapsed lease lets it go on, sleepers
(the holder included) are never deadlocked, and shutdown with a live hold returns. The
navigator-under-load test is in tests/test_navigation_lockstep.py."""
from __future__ import annotations

import threading
import time

import pytest

from robot_sim.sim import PepperSim
from robot_sim.testing import room_mask
from server.backends.base import RobotBackend
from server.backends.naoqi import NaoqiBackend
from server.backends.sim import SimBackend

WAIT_WALL = 30.0   # generous bound for waits on a loaded machine (a hang guard, not a speed check)


def make_sim(lease_s: float, time_scale: float = 20.0) -> PepperSim:
    sim = PepperSim(room_mask(), 0.05, start=(2.0, 2.0, 0.0), time_scale=time_scale,
                    config={"lockstep": {"lease_s": lease_s}})
    sim.start()
    return sim


def wait_for(cond, wall_s: float = WAIT_WALL) -> bool:
    deadline = time.monotonic() + wall_s
    while not cond():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.005)
    return True


def test_a_hold_stops_the_sim_at_that_time_and_a_release_lets_it_go_on():
    sim = make_sim(lease_s=60.0)
    try:
        until = sim.time() + 0.3
        sim.pace(until)
        assert wait_for(lambda: sim.time() >= until - sim.dt - 1e-9), "the sim never reached the hold"
        for _ in range(20):                      # while the lease is live, sim time stays at the hold
            time.sleep(0.01)
            assert sim.time() <= until + 1e-9
        h = sim.health()["details"]
        assert h["holds"] == 1 and h["held_wall_s"] > 0 and h["hold_lease_expiries"] == 0
        sim.pace(until + 0.2)                    # renewing further moves the hold on
        assert wait_for(lambda: sim.time() >= until + 0.2 - sim.dt - 1e-9)
        assert sim.time() <= until + 0.2 + 1e-9
        sim.pace(None)
        assert wait_for(lambda: sim.time() > until + 1.0), "released, yet the sim did not go on"
        assert sim.health()["details"]["holds"] == 0
        assert sim.health()["details"]["real_time_factor"] > 0
    finally:
        sim.shutdown()


def test_the_earliest_of_several_holds_wins_and_holds_are_per_caller():
    sim = make_sim(lease_s=60.0)
    try:
        t0 = sim.time()
        sim.pace(t0 + 0.5)
        other = threading.Thread(target=sim.pace, args=(t0 + 0.2,))
        other.start(); other.join()
        assert wait_for(lambda: sim.time() >= t0 + 0.2 - sim.dt - 1e-9)
        time.sleep(0.05)
        assert sim.time() <= t0 + 0.2 + 1e-9
        sim.pace(t0 + 0.5, key=other.ident)      # the other caller (by key) moves its hold on
        assert wait_for(lambda: sim.time() >= t0 + 0.5 - sim.dt - 1e-9)
        assert sim.time() <= t0 + 0.5 + 1e-9
    finally:
        sim.shutdown()


def test_a_client_that_never_renews_cannot_freeze_the_sim():
    sim = make_sim(lease_s=0.3)
    try:
        until = sim.time() + 0.1
        dead = threading.Thread(target=sim.pace, args=(until,))   # holds once, then is gone
        dead.start(); dead.join()
        assert wait_for(lambda: sim.time() > until + 1.0), "a lapsed hold still froze the sim"
        assert sim.health()["details"]["hold_lease_expiries"] == 1
        assert sim.health()["details"]["holds"] == 0
    finally:
        sim.shutdown()


def test_sleepers_are_not_deadlocked_by_a_hold():
    sim = make_sim(lease_s=60.0)
    try:
        done: list[float] = []
        t0 = sim.time()

        def holder() -> None:      # holds just ahead, then sleeps well past its own hold
            sim.pace(sim.time() + 0.05)
            sim.sleep(0.5)
            done.append(sim.time())

        th = threading.Thread(target=holder)
        th.start(); th.join(WAIT_WALL)
        assert not th.is_alive() and done and done[0] >= t0 + 0.5 - 1e-9
        assert sim.health()["details"]["hold_lease_expiries"] == 0   # not saved by the lease
        sim.pace(None, key=th.ident)   # a finished thread's hold would otherwise live out its lease

        def between_steps() -> None:  # a hold between two steps stops the sim at the earlier one;
            t = sim.time()            # a sleep to just past that step must still return
            sim.pace(t + 2.5 * sim.dt)
            assert wait_for(lambda: sim.time() >= t + 2 * sim.dt - 1e-9)
            sim.sleep(0.3 * sim.dt)
            done.append(sim.time())

        th = threading.Thread(target=between_steps)
        th.start(); th.join(WAIT_WALL)
        assert not th.is_alive() and len(done) == 2
        assert sim.health()["details"]["hold_lease_expiries"] == 0
        sim.pace(None, key=th.ident)
        # another thread's sleep advances up to a live hold
        sim.pace(sim.time() + 0.4)
        t1 = sim.time()
        sim_sleeper = threading.Thread(target=sim.sleep, args=(0.2,))
        sim_sleeper.start(); sim_sleeper.join(WAIT_WALL)
        assert not sim_sleeper.is_alive() and sim.time() >= t1 + 0.2 - 1e-9
    finally:
        sim.shutdown()


def test_shutdown_with_a_live_hold_returns_and_wakes_sleepers():
    sim = make_sim(lease_s=600.0)
    sim.pace(sim.time())                        # held where it is, for ten minutes
    sleeper = threading.Thread(target=sim.sleep, args=(2.0,))   # 2 sim s = 0.1 s wall at x20
    sleeper.start()
    closer = threading.Thread(target=sim.shutdown)
    closer.start(); closer.join(WAIT_WALL)
    assert not closer.is_alive(), "shutdown hung on a live hold"
    sleeper.join(WAIT_WALL)
    assert not sleeper.is_alive(), "a sleeper hung after shutdown"
    assert sim.health()["status"] == "stopped"


def test_pace_rejects_bad_times_and_is_a_no_op_on_a_real_robot():
    sim = PepperSim(room_mask(), 0.05, start=(2.0, 2.0, 0.0))
    try:
        with pytest.raises(ValueError):
            sim.pace(float("nan"))
    finally:
        sim.shutdown()
    assert NaoqiBackend.pace is RobotBackend.pace          # NAOqi inherits the documented no-op
    assert RobotBackend.pace(None, 1.0) is None            # type: ignore[arg-type]
    assert SimBackend.pace is not RobotBackend.pace
