"""NaoqiBackend over the real qi protocol on loopback, against the fake NAOqi robot (a child
process with the pybullet Pepper, time scale 1): round-trip latency of backend calls (p50/p95/p99),
how fast stop answers while a moveTo runs, connect and reconnect times.

`python -m benchmarks naoqi` (or `python -m benchmarks.bench_naoqi [--robot-url tcp://PEPPER:9559]`
to measure a real robot's network instead: then only the read-only calls are timed)."""
from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np


def _stats(name: str, seconds: list[float]) -> None:
    ms = np.asarray(seconds) * 1000.0
    print(f"{name:<34} n={len(ms):4d}  p50 {np.percentile(ms, 50):7.2f} ms  p95 {np.percentile(ms, 95):7.2f} ms"
          f"  p99 {np.percentile(ms, 99):7.2f} ms  max {ms.max():7.2f} ms", flush=True)


def _time(fn, n: int) -> list[float]:
    out = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return out


def _read_only(backend, n: int) -> None:
    _stats("get_robot_position (1 qi call)", _time(backend.get_robot_position, n))
    _stats("get_robot_velocity", _time(backend.get_robot_velocity, n))
    _stats("get_angles HeadYaw+HeadPitch", _time(lambda: backend.get_angles(["HeadYaw", "HeadPitch"]), n))
    _stats("move_is_active", _time(backend.move_is_active, n))
    _stats("get_scan (90 ALMemory keys)", _time(backend.get_scan, max(20, n // 3)))


def _commands(backend, n: int) -> None:
    _stats("move_toward (teleop command)", _time(lambda: backend.move_toward(0.0, 0.0, 0.05), n))
    backend.stop_move()
    _stats("set_angles HeadPitch", _time(lambda: backend.set_angles(["HeadPitch"], [0.0]), n))
    _stats("fade_rgb FaceLeds (async)", _time(lambda: backend.fade_rgb("FaceLeds", (1.0, 1.0, 1.0)), n))
    stops, until_still = [], []
    for k in range(8):  # stop while a moveTo runs: must not wait behind it
        backend.move_to(0.4 if k % 2 == 0 else -0.4, 0.0, 0.0)
        while backend.get_robot_velocity().vx == 0.0:
            time.sleep(0.01)
        time.sleep(0.3)
        t0 = time.perf_counter()
        backend.stop_move()
        stops.append(time.perf_counter() - t0)
        while backend.move_is_active():
            time.sleep(0.005)
        until_still.append(time.perf_counter() - t0)
    _stats("stop_move during a moveTo (call)", stops)
    _stats("stop_move -> move_is_active False", until_still)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="bench_naoqi")
    ap.add_argument("--robot-url", help="a real robot (read-only calls only); default: the fake robot")
    ap.add_argument("-n", type=int, default=300)
    args = ap.parse_args(argv or [])
    from server.backends.naoqi import NaoqiBackend

    if args.robot_url:
        backend = NaoqiBackend(args.robot_url)
        backend.start()
        try:
            _read_only(backend, args.n)
        finally:
            backend.shutdown()
        return 0

    from robot_sim.fake_naoqi.process import FakeRobotProcess

    with FakeRobotProcess(time_scale=1.0) as robot:
        connects = []
        for _ in range(5):
            b = NaoqiBackend(robot.url, start=robot.start_pose)
            t0 = time.perf_counter()
            b.start()
            connects.append(time.perf_counter() - t0)
            b.shutdown()
        _stats("connect (session + 4 services)", connects)
        backend = NaoqiBackend(robot.url, start=robot.start_pose, reconnect_backoff=(0.1, 0.5))
        backend.start()
        try:
            _read_only(backend, args.n)
            _commands(backend, args.n // 3)
            heal = []
            for _ in range(2):
                robot.kill()
                while backend.health().status == "ok":
                    time.sleep(0.01)
                robot.launch()
                t0 = time.perf_counter()
                while backend.health().status != "ok":
                    time.sleep(0.01)
                heal.append(time.perf_counter() - t0)
            print(f"reconnect after the robot returns   {statistics.median(heal) * 1000:.0f} ms median of "
                  f"{len(heal)} (backoff 0.1..0.5 s)", flush=True)
        finally:
            backend.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
