"""Navigation figures on this machine: planning on the lab map (compiled MCP vs plain-Python
A*), costmap build (lab, shared warehouse), localizer update per scan, localizer accuracy on
the sim with odometry noise, and the 12 department pairs driven on the pybullet sim (time, path
length, control-loop rate, and the localizer's maximum error per pair with odometry noise)."""
from __future__ import annotations

import itertools
import math
import time
from pathlib import Path

import numpy as np
import yaml

from server.backends.base import Pose2D
from server.navigation.config import NavConfig
from server.navigation.costmap import Costmap
from server.navigation.localizer import Localizer
from server.navigation.map_io import load_map
from server.navigation.planner import GlobalPlanner, astar_python, traversal_costs
from server.navigation.raycast import simulated_scan

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "data" / "maps"
LOCS = yaml.safe_load((ROOT / "data" / "locations.yaml").read_text())


def stats(values: list[float]) -> str:
    a = np.asarray(values)
    return f"median {np.median(a):8.2f}  p95 {np.percentile(a, 95):8.2f}  p99 {np.percentile(a, 99):8.2f}  (n={a.size})"


def bench_planning(config: NavConfig) -> None:
    grid = load_map(ROOT / "data" / "maps" / "lab.yaml")
    cm = Costmap(grid, config.costmap)
    planner = GlobalPlanner(config.planner)
    pts = [(l["x"], l["y"]) for l in LOCS["locations"]] + [(LOCS["start"]["x"], LOCS["start"]["y"])]
    pairs = list(itertools.permutations(pts, 2))
    planner.plan(cm, *pairs[0])  # warm the caches (labels, traversal costs, MCP graph)
    fast, cold, search_only, slow = [], [], [], []
    costs = traversal_costs(cm.cost, planner.config)
    for rep in range(3):
        for s, g in pairs:
            fast.append(planner.plan(cm, s, g).planning_ms)
            if rep == 0:  # the first plan after a costmap change rebuilds the cost array and graph
                planner._cache.clear()
                cold.append(planner.plan(cm, s, g).planning_ms)
            sc, gc = grid.world_to_cell(*s), grid.world_to_cell(*g)
            t0 = time.perf_counter()
            planner._search(costs, sc, gc)
            search_only.append((time.perf_counter() - t0) * 1000)
            if rep == 0:
                t0 = time.perf_counter()
                astar_python(costs, sc, gc)
                slow.append((time.perf_counter() - t0) * 1000)
    print(f"lab map {grid.width}x{grid.height} @ {grid.resolution} m, {len(pairs)} location pairs")
    print(f"  plan (MCP + waypoints), ms      {stats(fast)}")
    print(f"  plan after a costmap change, ms {stats(cold)}")
    print(f"  MCP search only (new graph), ms {stats(search_only)}")
    print(f"  plain-Python A*, ms             {stats(slow)}")
    print(f"  speed-up of the search (median) {np.median(slow) / np.median(search_only):.1f}x")


def bench_costmaps(config: NavConfig) -> None:
    maps = [ROOT / "data" / "maps" / "lab.yaml"]
    for name in ("nav2/warehouse.yaml", "nav2/depot.yaml"):
        if (SHARED / name).exists():
            maps.append(SHARED / name)
    for path in maps:
        grid = load_map(path)
        times = []
        for _ in range(3 if grid.data.size > 500_000 else 10):
            t0 = time.perf_counter()
            cm = Costmap(grid, config.costmap)
            times.append((time.perf_counter() - t0) * 1000)
        line = f"costmap build {path.stem} {grid.width}x{grid.height}, ms  {stats(times)}"
        if grid.data.size > 500_000:
            planner = GlobalPlanner(config.planner)
            labels = cm.free_labels()
            big = np.argmax(np.bincount(labels.ravel())[1:]) + 1
            cells = np.argwhere(labels == big)
            rng = np.random.default_rng(0)
            plans = []
            for _ in range(8):
                a, b = cells[rng.integers(len(cells), size=2)]
                p = planner.plan(cm, grid.cell_to_world(*a), grid.cell_to_world(*b))
                plans.append(p.planning_ms)
            line += f"\n  planning on {path.stem} (coarsened x{p.coarsening}), ms  {stats(plans)}"
        print(line)


def bench_localizer(config: NavConfig) -> None:
    grid = load_map(ROOT / "data" / "maps" / "lab.yaml")
    loc = Localizer(grid, config.localizer)
    pose = Pose2D(LOCS["start"]["x"], LOCS["start"]["y"], LOCS["start"]["theta"])
    loc.set_initial_pose(pose, pose)
    times = []
    for k in range(60):
        odom = Pose2D(pose.x, pose.y + 0.06 * k, pose.theta)
        scan = simulated_scan(grid, odom, n=45, fov=4.2, range_max=3.0, stamp=float(k))
        t0 = time.perf_counter()
        loc.update(odom, scan, float(k))
        times.append((time.perf_counter() - t0) * 1000)
    print(f"localizer update ({config.localizer.num_particles} particles, <= {config.localizer.max_beams} beams), ms  "
          f"{stats(times)}")


def bench_localizer_sim(config: NavConfig, time_scale: float = 15.0, noise: float = 0.03) -> None:
    """The tracking test's route on the sim with odometry noise: estimate vs ground truth."""
    try:
        from server.backends.sim import SimBackend
        from server.goals import Goal
        from server.navigation.navigator import Navigator
    except ImportError as exc:
        print(f"localizer on the sim skipped: {exc}")
        return
    locs = {l["id"]: l for l in LOCS["locations"]}
    start = Pose2D(LOCS["start"]["x"], LOCS["start"]["y"], LOCS["start"]["theta"])
    backend = SimBackend(ROOT / "data" / "maps" / "lab.yaml", start, time_scale=time_scale, odom_noise=noise)
    backend.start()
    nav = Navigator(backend, backend.grid, config)
    nav.start()
    nav.set_initial_pose(Pose2D(start.x + 0.25, start.y - 0.17, start.theta + math.radians(10)), 0.3, 0.2)
    errors, odo, statuses = [], [], []
    try:
        for lid in ("education", "retail", "healthcare"):
            loc = locs[lid]
            goal = nav.go_to_pose(Pose2D(loc["x"], loc["y"], loc["theta"]), Goal(kind="navigate", target={}))
            while not goal.wait(0.02):
                t = backend.time()
                o, truth = backend.get_robot_position(), backend.get_true_position()
                if t > 10.0 and backend.time() == t:
                    est = nav.localizer.pose(o)
                    errors.append(math.hypot(est.x - truth.x, est.y - truth.y) * 100)
                    odo.append(math.hypot(o.x - truth.x, o.y - truth.y) * 100)
            statuses.append(goal.status)
        rate = nav.cycles / max(backend.time(), 1e-9)
        print(f"localizer on the sim (odometry noise {noise}, time scale {time_scale}, start off by 0.3 m / 10 deg), "
              f"goals {statuses}, {backend.time():.0f} robot s, control loop {rate:.1f} cycles per robot s")
        print(f"  estimate error after 10 s, cm  {stats(errors)}  max {max(errors):.1f}")
        print(f"  raw odometry error, cm         {stats(odo)}  max {max(odo):.1f}")
    finally:
        nav.shutdown()
        backend.shutdown()


def bench_tour(config: NavConfig, time_scale: float = 15.0, noise: float = 0.03) -> None:
    """All 12 department pairs with odometry noise and AMCL: per pair the localizer's maximum
    error against the ground truth (sampled from one sim step each), time, path, final error."""
    try:
        from server.backends.sim import SimBackend
        from server.goals import Goal
        from server.navigation.navigator import Navigator
    except ImportError as exc:
        print(f"sim tour skipped: {exc}")
        return
    locs = {l["id"]: l for l in LOCS["locations"]}
    first = next(iter(locs.values()))
    backend = SimBackend(ROOT / "data" / "maps" / "lab.yaml", Pose2D(first["x"], first["y"], first["theta"]),
                         time_scale=time_scale, odom_noise=noise)
    backend.start()
    nav = Navigator(backend, backend.grid, config)
    nav.start()
    here, todo = first["id"], list(itertools.permutations(locs, 2))
    print(f"sim tour, time scale {time_scale}, odometry noise {noise}, localizer {config.localizer.mode}: from -> to, "
          "robot seconds, path m, max estimate error cm, final ground-truth error m / deg")
    worst = []
    try:
        while todo:
            pair = next((p for p in todo if p[0] == here), todo[0])
            for target in ([pair[0]] if pair[0] != here else []) + [pair[1]]:
                loc = locs[target]
                goal = nav.go_to_pose(Pose2D(loc["x"], loc["y"], loc["theta"]), Goal(kind="navigate", target={}))
                errors = [0.0]
                deadline = time.monotonic() + 120
                while not goal.wait(0.01) and time.monotonic() < deadline:
                    t = backend.time()
                    o, truth = backend.get_robot_position(), backend.get_true_position()
                    if backend.time() == t:
                        est = nav.localizer.pose(o)
                        errors.append(math.hypot(est.x - truth.x, est.y - truth.y) * 100)
            t = backend.get_true_position()
            loc = locs[pair[1]]
            length = sum(math.dist(a, b) for a, b in zip(goal.path, goal.path[1:]))
            err = math.hypot(t.x - loc["x"], t.y - loc["y"])
            dth = math.degrees(abs((t.theta - loc["theta"] + math.pi) % (2 * math.pi) - math.pi))
            worst.append(max(errors))
            print(f"  {pair[0]:>10} -> {pair[1]:<10} {goal.status:9} {goal.elapsed_s:6.1f} s  {length:5.1f} m  "
                  f"max {max(errors):5.1f} cm  {err:.3f} m / {dth:.1f} deg  collisions {backend.collision_count()}")
            todo.remove(pair)
            here = pair[1]
        print(f"  max estimate error per pair, cm  {stats(worst)}  max {max(worst):.1f}; "
              f"pairs over 10 cm: {sum(w > 10 for w in worst)}")
        h = backend.health().details
        print(f"  control loop {nav.cycles / max(backend.time(), 1e-9):.1f} cycles per robot s "
              f"(target {config.controller.frequency_hz:.0f}); lockstep {config.controller.lockstep}: sim real-time "
              f"factor {h['real_time_factor']} (asked {time_scale:g}), held {h['held_fraction']:.0%} of the wall time")
    finally:
        nav.shutdown()
        backend.shutdown()


def _spin(stop) -> None:
    while not stop.is_set():
        pass


def bench_lockstep(config: NavConfig, time_scale: float = 15.0, robot_s: float = 8.0) -> None:
    """Control cycles per robot second with an idle navigator, with and without lockstep, under two
    kinds of hog: busy processes (one more than the cores: a model training beside the server) and
    two busy threads in the server's own process (they starve the loop through the GIL until a
    cycle outlasts the hold's 1 s wall lease, so lockstep helps less there)."""
    import dataclasses
    import os
    import subprocess
    import sys
    import threading

    from server.backends.sim import SimBackend
    from server.navigation.navigator import Navigator
    start = Pose2D(LOCS["start"]["x"], LOCS["start"]["y"], LOCS["start"]["theta"])
    n_proc = (os.cpu_count() or 1) + 1
    for kind in (f"{n_proc} busy processes", "2 busy threads in-process (GIL)"):
        for lockstep in (True, False):
            cfg = dataclasses.replace(config, controller=dataclasses.replace(config.controller, lockstep=lockstep))
            backend = SimBackend(ROOT / "data" / "maps" / "lab.yaml", start, time_scale=time_scale)
            backend.start()
            nav = Navigator(backend, backend.grid, cfg)
            nav.start()
            stop = threading.Event()
            procs, threads = [], []
            try:
                if "processes" in kind:
                    procs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(n_proc)]
                else:
                    threads = [threading.Thread(target=_spin, args=(stop,), daemon=True) for _ in range(2)]
                    for th in threads:
                        th.start()
                t0, c0, w0 = backend.time(), nav.cycles, time.monotonic()
                while backend.time() - t0 < robot_s and time.monotonic() - w0 < 60:
                    time.sleep(0.05)
                rate = (nav.cycles - c0) / max(backend.time() - t0, 1e-9)
                lapses = backend.health().details.get("hold_lease_expiries", 0)
                print(f"control loop under {kind}, lockstep {lockstep}: {rate:.1f} cycles per robot s, "
                      f"sim at {(backend.time() - t0) / (time.monotonic() - w0):.1f}x (asked {time_scale:g}x), "
                      f"hold leases lapsed {lapses}")
            finally:
                stop.set()
                for th in threads:
                    th.join()
                for p in procs:
                    p.kill()
                    p.wait()
                nav.shutdown()
                backend.shutdown()


def main() -> int:
    config = NavConfig.load()
    bench_planning(config)
    bench_costmaps(config)
    bench_localizer(config)
    bench_localizer_sim(config)
    bench_lockstep(config)
    bench_tour(config)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
