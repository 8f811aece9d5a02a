"""Navigation over a building's Wi-Fi (issue 15): the corridor drive past a box on the fake NAOqi
robot with the `building` field profile (Xtion noise, holes, 0.07 s camera latency, the Wi-Fi
relay: ~8-14 ms one way, 3 Mbit/s), lasers + depth for the localizer, the depth virtual laser as
the obstacle layer's source, as tests/test_naoqi_field_conditions.py drives it on the cable.

Per run: arrived or not, the qi round trips the navigator thread made per control cycle (by
method: `NaoqiLink.call_counts`), control cycles per robot s, wall and CPU seconds, the load.
Every round trip over the Wi-Fi costs 20-30 robot ms at x2, and the depth frames (153.6 kB each)
share the one TCP connection, so the calls per cycle decide whether the loop keeps its rate.

    python -m benchmarks.bench_naoqi_wifi --runs 3 --scale 2 [--field building|ethernet|ideal]
    python -m benchmarks.bench_naoqi_wifi --latency 100   # getRobotPosition with and without the stream
"""
from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time
from collections import Counter

START = (5.0, 6.0, 0.0)      # the lab's corridor, facing along it
BOX = (6.5, 6.0, 0.4, 0.4)
BEYOND = (8.0, 6.0, 0.0)


def drive(scale: float, field: str, timeout_s: float = 120.0) -> dict:
    """One corridor drive past the box; what it cost in round trips."""
    from robot_sim.fake_naoqi.process import FakeRobotProcess
    from server.backends.base import Pose2D
    from server.backends.naoqi import NaoqiBackend
    from server.goals import Goal
    from server.navigation.config import NavConfig
    from server.navigation.map_io import load_map
    from tests.test_navigation_sim import MAP, box_clearance
    from server.navigation.navigator import Navigator

    with FakeRobotProcess(start=START, time_scale=scale, field=field) as proc:
        backend = NaoqiBackend(proc.url, start=Pose2D(*START), time_scale=scale)
        backend.start()
        config = NavConfig.load()
        config.costmap.obstacle_layer.source = "depth"
        nav = Navigator(backend, load_map(MAP), config)
        insp = proc.inspector()
        box_id = insp.addBox(*BOX)
        nav.start()
        try:
            time.sleep(0.5)
            backend.call_counts.clear()
            cycles0, t0, cpu0, robot0 = nav.cycles, time.perf_counter(), time.process_time(), backend.time()
            goal = nav.go_to_pose(Pose2D(*BEYOND), Goal(kind="navigate", target={}))
            clearance = math.inf
            while not goal.wait(0.1) and time.perf_counter() - t0 < timeout_s:
                x, y, th = insp.truePosition()
                clearance = min(clearance, box_clearance(Pose2D(x, y, th), BOX))
            cycles = max(nav.cycles - cycles0, 1)
            calls = Counter({m: n for (thread, m), n in backend.call_counts.items() if thread == "navigator"})
            robot_s = max(backend.time() - robot0, 1e-9)
            threads = Counter()
            for (thread, _m), n in backend.call_counts.items():
                threads[thread] += n
            x, y, _ = insp.truePosition()
            return {"per_robot_s": {t: n / robot_s for t, n in threads.items()},"status": goal.status, "reason": goal.reason, "clearance": clearance,
                    "final": math.hypot(x - BEYOND[0], y - BEYOND[1]), "cycles": cycles,
                    "per_cycle": sum(calls.values()) / cycles, "by_method": {m: n / cycles for m, n in calls.items()},
                    "rate": cycles / max(backend.time() - robot0, 1e-9), "wall": time.perf_counter() - t0,
                    "cpu": time.process_time() - cpu0, "load": os.getloadavg()[0]}
        finally:
            if goal.is_active:
                nav.cancel_task("benchmark over")
            nav.shutdown()
            backend.shutdown()
            insp.removeBox(box_id)


def latency(scale: float, field: str, own_session: bool, stream: bool, n: int) -> list[float]:
    """`getRobotPosition` round trips (wall ms) at ~20 Hz robot time, standing in the start hall,
    while a thread streams the depth camera as the navigator does (or not)."""
    import threading

    from robot_sim.fake_naoqi.process import FakeRobotProcess
    from server.backends.base import Pose2D
    from server.backends.naoqi import NaoqiBackend

    with FakeRobotProcess(start=START, time_scale=scale, field=field) as proc:
        backend = NaoqiBackend(proc.url, start=Pose2D(*START), time_scale=scale, depth_own_session=own_session)
        backend.start()
        done = threading.Event()

        def depth() -> None:
            while not done.is_set():
                backend.get_depth_scan()
                backend.sleep(0.05)

        thread = threading.Thread(target=depth, daemon=True)
        try:
            if stream:
                backend.get_depth_scan()   # subscribed, first frame in
                thread.start()
                backend.sleep(1.0)
            out = []
            for _ in range(n):
                t0 = time.perf_counter()
                backend.get_robot_position()
                out.append((time.perf_counter() - t0) * 1000.0)
                backend.sleep(0.05)
            return out
        finally:
            done.set()
            if stream:
                thread.join(timeout=5.0)
            backend.shutdown()


def _pct(xs: list[float], q: float) -> float:
    s = sorted(xs)
    return s[min(len(s) - 1, int(round(q * (len(s) - 1))))]


def main_latency(args: argparse.Namespace) -> int:
    print(f"getRobotPosition latency over the '{args.field}' link, x{args.scale:g}, {args.latency} reads per row "
          f"(load at start {os.getloadavg()[0]:.1f}; 2 shared cores: wall figures inflated by load)", flush=True)
    for own, stream in ((True, False), (False, True), (True, True)):
        ms = latency(args.scale, args.field, own, stream, args.latency)
        label = ("no depth stream" if not stream else
                 "depth on its own session" if own else "depth on the one connection")
        cpu = time.process_time()
        print(f"  {label:<28} p50 {statistics.median(ms):6.1f}  p95 {_pct(ms, 0.95):6.1f}  p99 {_pct(ms, 0.99):6.1f}  "
              f"max {max(ms):6.1f} wall ms  load {os.getloadavg()[0]:.1f}  (CPU so far {cpu:.1f} s)", flush=True)
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="bench_naoqi_wifi")
    ap.add_argument("--runs", type=int, default=2)
    ap.add_argument("--scale", type=float, default=2.0, help="the fake robot's time scale")
    ap.add_argument("--field", default="building", help="field.yaml profile: building, ethernet, ideal")
    ap.add_argument("--timeout", type=float, default=120.0, help="wall s per drive")
    ap.add_argument("--latency", type=int, default=0,
                    help="instead: N getRobotPosition reads standing, without/with the depth stream, on one "
                         "connection and with the depth camera's own session")
    args = ap.parse_args(argv or [])
    if args.latency:
        return main_latency(args)
    print(f"corridor drive past a box over the '{args.field}' link, x{args.scale:g}, {args.runs} runs "
          f"(load at start {os.getloadavg()[0]:.1f}; 2 shared cores: wall figures inflated by load)", flush=True)
    results = []
    for _ in range(args.runs):
        r = drive(args.scale, args.field, args.timeout)
        results.append(r)
        top = ", ".join(f"{m} {n:.1f}" for m, n in sorted(r["by_method"].items(), key=lambda kv: -kv[1]))
        print(f"  {r['status']:<9} final {r['final']:.3f} m  clearance {r['clearance']:.3f} m  "
              f"{r['per_cycle']:.1f} round trips/cycle ({top})  {r['rate']:.1f} cycles/robot s  "
              f"{r['wall']:.0f} s wall, {r['cpu']:.1f} s CPU (this process)  load {r['load']:.1f}  {r['reason'] or ''}",
              flush=True)
        print("    qi calls per robot s by thread: " + ", ".join(
            f"{t} {n:.1f}" for t, n in sorted(r["per_robot_s"].items(), key=lambda kv: -kv[1])), flush=True)
    ok = sum(r["status"] == "succeeded" and r["clearance"] > 0 for r in results)
    print(f"arrived {ok}/{len(results)}; round trips per cycle median "
          f"{statistics.median(r['per_cycle'] for r in results):.1f}; cycles per robot s median "
          f"{statistics.median(r['rate'] for r in results):.1f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
