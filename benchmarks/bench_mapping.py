"""Map building (server/mapping): scan-matching time per scan, loop-closure search and
pose-graph optimisation times, grid re-render time, map quality and ATE per run on the lab
(stepped sim, odometry noise 0.03, the operator's route, 3 seeds), memory; then exploration
of the lab in a live server (robot and wall seconds, coverage; capped). Run:
`python -m benchmarks mapping` (or `python -m benchmarks.bench_mapping --no-explore`). The first 200
robot s of exploration on 4 seeds (medians) come before the whole-lab run: one run alone is chaotic."""
from __future__ import annotations

import math
import os
import resource
import sys
import time
from pathlib import Path

import numpy as np

LAB = "data/maps/lab.yaml"


def _pct(values, name: str, unit: str = "ms") -> str:
    v = np.asarray(values, dtype=float)
    if not len(v):
        return f"{name}: none"
    return (f"{name}: n={len(v)} median {np.median(v):.2f} {unit}, p95 {np.percentile(v, 95):.2f}, "
            f"p99 {np.percentile(v, 99):.2f}, max {v.max():.2f}")


def driven_runs(seeds=(0, 1, 2), config=None, label: str = "") -> list[dict]:
    """The operator's route on the lab (stepped sim, noise 0.03) per seed, with `config`
    (default data/mapping.yaml; `label`: the settings, printed): ATE, wall precision / recall."""
    from server.backends.base import Pose2D
    from server.backends.sim import SimBackend
    from server.mapping.evaluate import ate, map_quality
    from server.mapping.simdrive import LAB_ROUTE, drive
    from server.navigation.map_io import load_map
    world = load_map(LAB)
    match, opt, loops, rebuild, out = [], [], [], [], []
    for seed in seeds:
        backend = SimBackend(LAB, start=Pose2D(2.5, 2.5, 1.5708), odom_noise=0.03, seed=seed)
        try:
            res = drive(backend, LAB_ROUTE, config=config)
        finally:
            backend.shutdown()
        slam = res.slam
        grid = slam.occupancy_grid().to_occupancy()
        q = map_quality(grid, world)
        e = ate(slam.trajectory())
        st = slam.stats
        match += st.match_ms
        opt += st.optimise_ms
        loops += st.loop_ms
        rebuild += st.rebuild_ms
        out.append({"seed": seed, "ate": e["rmse"], "precision": q.precision, "recall": q.recall})
        print(f"lab run seed {seed}{label}: {res.scans} scans, {len(slam.nodes)} nodes, {len(slam.graph.loops)} loop closures "
              f"({st.loop_tries} tried); wall precision {q.precision:.3f} recall {q.recall:.3f}; ATE rmse "
              f"{e['rmse'] * 100:.1f} cm max {e['max'] * 100:.1f} cm; raw odometry rmse {res.odom_rmse * 100:.1f} cm; "
              f"{res.robot_s:.0f} robot s in {res.wall_s:.1f} wall s ({res.robot_s / res.wall_s:.1f}x real time; "
              f"{res.robot_s / res.cpu_s:.1f}x per CPU second; load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores)", flush=True)
    print(_pct(match, "scan match (ICP incl. target build) per scan"))
    print(_pct(loops, "loop-closure search per node that had candidates"))
    print(_pct(opt, "gtsam LM optimisation per accepted closure"))
    print(_pct(rebuild, "grid re-render from optimised poses"))
    print(f"peak RSS so far {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")
    return out


def _explore_lab(seed: int, max_robot_s: float, config=None):
    """Exploration of the lab on a stepped sim (noise 0.03): (backend — the caller shuts it
    down —, result, built grid, wall quality, ATE, coverage of the reachable free space)."""
    from server.backends.base import Pose2D
    from server.backends.sim import SimBackend
    from server.mapping.evaluate import ate, coverage, map_quality
    from server.mapping.simdrive import explore
    from server.navigation.map_io import load_map
    world = load_map(LAB)
    backend = SimBackend(LAB, start=Pose2D(2.5, 2.5, 1.5708), odom_noise=0.03, seed=seed, time_scale=20.0)
    try:
        res = explore(backend, config=config, max_robot_s=max_robot_s)
        grid = res.session.occupancy(name="explored")
        return (backend, res, grid, map_quality(grid, world), ate(res.session.trajectory()),
                coverage(grid, world, (2.5, 2.5)))
    except BaseException:
        backend.shutdown()
        raise


def explore_stepped(seed: int = 0, max_robot_s: float = 1500.0, tour: bool = True, config=None) -> None:
    """Exploration of the lab on a stepped sim (no server: deterministic, as fast as the CPU
    allows), then the saved map used for navigation with the localizer on: every ordered pair
    of the lab's departments."""
    import tempfile
    from server.navigation.map_io import load_map, save_map
    backend, res, grid, q, e, cov = _explore_lab(seed, max_robot_s, config)
    try:
        s = res.session
        odom = np.sqrt(np.mean(np.square(res.odom_errors))) if res.odom_errors else float("nan")
        print(f"exploration seed {seed} (stepped): {s.status} ({s.reason}), {res.robot_s:.0f} robot s in "
              f"{res.wall_s:.0f} wall s ({res.robot_s / res.wall_s:.1f}x, {res.robot_s / res.cpu_s:.1f}x per CPU s, load average {os.getloadavg()[0]:.1f}); coverage of the reachable free space "
              f"{cov * 100:.1f} %; wall precision {q.precision:.3f} recall "
              f"{q.recall:.3f}; ATE rmse {e['rmse'] * 100:.1f} cm max {e['max'] * 100:.1f} cm (raw odometry "
              f"{odom * 100:.1f} cm); {len(s.slam.graph.loops)} loop closures; {s.explorer.goals_reached} goals; "
              f"protection stops {res.protection_stops}", flush=True)
        if tour:
            with tempfile.TemporaryDirectory() as folder:
                built = load_map(save_map(grid, Path(folder) / "explored.yaml"))
            tour_pairs(backend, built, s.pose())
    finally:
        backend.shutdown()


def explore_seeds(seeds=(0, 1, 2, 3), max_robot_s: float = 200.0, config=None, label: str = "") -> list[dict]:
    """Exploration of the lab on several seeds (stepped sim, noise 0.03), at most `max_robot_s`
    each, with where the error came from (the front end's estimate when each node was made,
    closures against the truth): one run is chaotic (one early wrong snap decides its whole
    ATE), so compare settings on the median and the worst (`label`: the settings, printed)."""
    from server.mapping.evaluate import ate_by_closures, closure_errors, online_errors
    out = []
    for seed in seeds:
        t0 = time.perf_counter()
        backend, res, grid, q, e, cov = _explore_lab(seed, max_robot_s, config)
        backend.shutdown()
        s = res.session
        slam = s.slam
        row = {"seed": seed, "status": s.status, "robot_s": res.robot_s, "coverage": cov, "precision": q.precision,
               "recall": q.recall, "ate": e["rmse"], "ate_max": e["max"], "closures": len(slam.graph.loops),
               "restarts": slam.stats.heading_restarts, "stops": res.protection_stops}
        cl, on = closure_errors(slam.nodes, slam.graph.loops), online_errors(slam.nodes)
        wrong = int(((cl[:, 0] > 0.05) | (cl[:, 1] > math.radians(1))).sum())
        row.update(wrong_closures=wrong, online_rmse=float(np.sqrt((on[:, 0] ** 2).mean())) if len(on) else math.nan,
                   online_heading_max=float(np.degrees(on[:, 1].max())) if len(on) else math.nan)
        out.append(row)
        by = ate_by_closures(slam.graph, slam.nodes)
        row.update({f"ate_closures_{k}": v for k, v in by.items()})
        print(f"  seed {seed} diagnosis: front-end estimate when each node was made: rmse "
              f"{row['online_rmse'] * 100:.1f} cm, heading error max {row['online_heading_max']:.1f} deg; "
              f"{wrong} of {len(cl)} closures > 5 cm or 1 deg off the true relative pose; the graph re-optimised "
              f"with no closures: ATE {by['none'] * 100:.1f} cm, with the right ones only {by['right'] * 100:.1f} cm, "
              f"with all {by['all'] * 100:.1f} cm", flush=True)
        print(f"exploration seed {seed}{label}: {s.status} ({s.reason}) after {res.robot_s:.0f} of "
              f"{max_robot_s:.0f} robot s ({res.cpu_s:.0f} CPU s, {time.perf_counter() - t0:.0f} wall s, load "
              f"{os.getloadavg()[0]:.1f}); coverage {cov * 100:.1f} %, wall precision {q.precision:.3f} recall "
              f"{q.recall:.3f}, ATE rmse {e['rmse'] * 100:.1f} cm max {e['max'] * 100:.1f} cm, {row['closures']} "
              f"loop closures, {row['restarts']} heading restarts, protection stops {row['stops']}", flush=True)
    if out:
        cov, ate = [r["coverage"] for r in out], [r["ate"] for r in out]
        pr = [min(r["precision"], r["recall"]) for r in out]
        print(f"exploration{label}, {len(out)} seeds: coverage median {np.median(cov) * 100:.1f} % worst "
              f"{min(cov) * 100:.1f} %; ATE median {np.median(ate) * 100:.1f} cm worst {max(ate) * 100:.1f} cm; "
              f"min(precision, recall) median {np.median(pr):.3f} worst {min(pr):.3f}", flush=True)
    return out


def tour_pairs(backend, grid, pose, timeout_wall: float = 240.0) -> None:
    """Every ordered pair of data/locations.yaml's departments on `grid` with the localizer
    on (the sim now runs in its own thread), as after POST /map: starts at `pose`."""
    import itertools
    from server.config import load_locations
    from server.goals import Goal
    from server.navigation.config import NavConfig
    from server.navigation.navigator import Navigator
    from server.backends.base import Pose2D
    locs = load_locations("data/locations.yaml").locations
    pairs = list(itertools.permutations(locs, 2))
    backend.start()
    nav = Navigator(backend, grid, NavConfig.load())
    nav.set_initial_pose(pose, 0.05, 0.05)
    nav.start()
    ok, errors, stops0, t0 = 0, [], backend.collision_count(), backend.time()

    def go(loc_id: str):
        loc = locs[loc_id]
        goal = nav.go_to_pose(Pose2D(loc.x, loc.y, loc.theta), Goal(kind="navigate", target={"location_id": loc_id}))
        goal.wait(timeout_wall)
        truth = backend.get_true_position()
        return goal, math.hypot(truth.x - loc.x, truth.y - loc.y)

    try:
        here, todo = None, pairs[:]
        while todo:
            nxt = next((p for p in todo if p[0] == here), todo[0])
            if nxt[0] != here:
                go(nxt[0])
            goal, err = go(nxt[1])
            ok += goal.status == "succeeded"
            errors.append(err)
            if goal.status != "succeeded":
                print(f"  {nxt[0]} -> {nxt[1]}: {goal.status} ({goal.reason})", flush=True)
            todo.remove(nxt)
            here = nxt[1]
    finally:
        nav.shutdown()
    print(f"navigation on the explored map, localizer on: {ok}/{len(pairs)} ordered pairs succeeded, "
          f"protection stops {backend.collision_count() - stops0}, end-pose error to the true department pose "
          f"median {np.median(errors) * 100:.0f} cm, max {max(errors) * 100:.0f} cm; {backend.time() - t0:.0f} robot s",
          flush=True)


def exploration(cap_wall_s: float = 480.0) -> None:
    from server.mapping.evaluate import ate, coverage
    from server.navigation.map_io import load_map
    from tests.support.live_server import LiveServer
    import tempfile
    world = load_map(LAB)
    with tempfile.TemporaryDirectory() as maps, \
            LiveServer("--world", LAB, "--odom-noise", "0.03", time_scale=10, env={"POLINAV_MAPS_DIR": maps}) as s:
        t0 = time.monotonic()
        s.post("/mapping", json={"explore": True})
        m = s.get("/mapping").json()
        while time.monotonic() - t0 < cap_wall_s:
            m = s.get("/mapping").json()
            if m["status"] != "exploring":
                break
            time.sleep(2.0)
        wall = time.monotonic() - t0
        if m["status"] == "exploring":
            m = s.delete("/mapping").json()
        saved = s.post("/mapping/save", json={"name": "explored"}).json()
        cov = coverage(load_map(saved["yaml"]), world, (2.5, 2.5))
        e = ate(s.get("/mapping/trajectory").json()["trajectory"])
        print(f"exploration: status {m['status']} ({m['reason']}), {m['elapsed_s']:.0f} robot s, {wall:.0f} wall s, "
              f"coverage of the reachable free space {cov * 100:.1f} %, {m['area_m2']:.0f} m2 free, "
              f"{m['loop_closures']} loop closures, protection stops {m['protection_stops']}, "
              f"ATE rmse {e['rmse'] * 100:.1f} cm", flush=True)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if "--explore-only" not in argv:
        driven_runs()
    if "--no-explore" not in argv:
        explore_seeds()
        explore_stepped(0)
        exploration()
    return 0


if __name__ == "__main__":
    sys.exit(main())
