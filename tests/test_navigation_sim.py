"""The navigator driving the real pybullet sim (SimBackend) on the lab map, at a high time
scale: every ordered pair of departments, a goal behind a wall, a box in the corridor, and the
localizer with odometry noise. One sim session per scenario group keeps the wall time down."""
from __future__ import annotations

import itertools
import math
from pathlib import Path

import pytest
import yaml

from server.backends.base import Pose2D
from server.goals import Goal
from server.navigation.config import NavConfig
from server.navigation.navigator import Navigator

pytest.importorskip("pybullet")
sim_backend = pytest.importorskip("server.backends.sim")

ROOT = Path(__file__).resolve().parents[1]
MAP = ROOT / "data" / "maps" / "lab.yaml"
LOCS = yaml.safe_load((ROOT / "data" / "locations.yaml").read_text())
BY_ID = {loc["id"]: loc for loc in LOCS["locations"]}
TIME_SCALE = 15.0


def angle_diff(a: float, b: float) -> float:
    return abs((a - b + math.pi) % (2 * math.pi) - math.pi)


def session(start: Pose2D, noise: float | None = None, **overrides):
    backend = sim_backend.SimBackend(MAP, start, time_scale=TIME_SCALE, odom_noise=noise)
    backend.start()
    config = NavConfig.load()
    for key, value in overrides.items():
        section, name = key.split("__")
        setattr(getattr(config, section), name, value)
    nav = Navigator(backend, backend.grid, config)
    nav.start()
    return backend, nav


def go(nav: Navigator, loc: dict, timeout_wall: float = 60.0) -> Goal:
    goal = nav.go_to_pose(Pose2D(loc["x"], loc["y"], loc["theta"]),
                          Goal(kind="navigate", target={"location_id": loc.get("id")}))
    assert goal.wait(timeout_wall), f"goal still {goal.status} after {timeout_wall} s wall time"
    return goal


@pytest.fixture(scope="module")
def tour():
    """All 12 ordered pairs in one session: a route that visits every (from, to) once."""
    ids = list(BY_ID)
    pairs = list(itertools.permutations(ids, 2))
    first = BY_ID[ids[0]]
    # odometry is exact here (noise off), so the pose is odometry: the accuracy figures are the
    # controller's; the localizer's own accuracy is the last test's
    backend, nav = session(Pose2D(first["x"], first["y"], first["theta"]), localizer__mode="odometry")
    results = []
    try:
        here = ids[0]
        todo = pairs[:]
        while todo:  # greedy Eulerian-ish walk: prefer an unused pair starting here
            nxt = next((p for p in todo if p[0] == here), todo[0])
            if nxt[0] != here:  # reposition without counting
                go(nav, BY_ID[nxt[0]])
            goal = go(nav, BY_ID[nxt[1]])
            truth = backend.get_true_position()
            results.append((nxt, goal.as_dict(), truth, backend.collision_count()))
            todo.remove(nxt)
            here = nxt[1]
    finally:
        nav.shutdown()
        backend.shutdown()
    return results


def test_every_pair_reached_without_collision(tour):
    assert len(tour) == 12
    for (a, b), goal, truth, collisions in tour:
        loc = BY_ID[b]
        assert goal["status"] == "succeeded", (a, b, goal["reason"])
        assert math.hypot(truth.x - loc["x"], truth.y - loc["y"]) < 0.05, (a, b, truth)
        assert angle_diff(truth.theta, loc["theta"]) < math.radians(5), (a, b, truth)
        assert collisions == 0, (a, b)


def test_goal_behind_wall_is_planned_around():
    start = LOCS["start"]
    backend, nav = session(Pose2D(start["x"], start["y"], start["theta"]))
    try:
        for loc in BY_ID.values():
            plan = nav.plan(Pose2D(loc["x"], loc["y"], loc["theta"]))
            straight = math.hypot(loc["x"] - start["x"], loc["y"] - start["y"])
            blocked = max(nav.costmap().segment_costs([(start["x"], start["y"]), (loc["x"], loc["y"])])) >= 253
            if blocked:
                assert plan.length_m > 1.15 * straight, (loc["id"], plan.length_m, straight)
                return
        pytest.fail("no department is behind a wall from the start")
    finally:
        nav.shutdown()
        backend.shutdown()


def test_box_in_corridor_is_avoided_or_aborts_with_reason():
    retail, tourism = BY_ID["retail"], BY_ID["tourism"]
    backend, nav = session(Pose2D(retail["x"], retail["y"], retail["theta"]), localizer__mode="odometry")
    try:
        route = nav.plan(Pose2D(tourism["x"], tourism["y"], tourism["theta"]))
        # a box on the route, a few metres on, that the map does not know
        px, py = _point_along(route.path, 4.0)
        box = backend.add_box(px, py, 0.4, 0.4)
        goal = go(nav, tourism, timeout_wall=90)
        assert backend.collision_count() == 0
        assert goal.status in ("succeeded", "aborted")
        if goal.status == "succeeded":
            truth = backend.get_true_position()
            assert math.hypot(truth.x - tourism["x"], truth.y - tourism["y"]) < 0.05
            assert min(math.hypot(x - px, y - py) for x, y in goal.path) > 0.3  # went around it
        else:
            assert goal.reason and "blocked" in goal.reason
        backend.remove_box(box)
    finally:
        nav.shutdown()
        backend.shutdown()


def _point_along(path: list, distance: float) -> tuple[float, float]:
    done = 0.0
    for (x0, y0), (x1, y1) in zip(path, path[1:]):
        seg = math.hypot(x1 - x0, y1 - y0)
        if done + seg >= distance:
            f = (distance - done) / seg
            return x0 + f * (x1 - x0), y0 + f * (y1 - y0)
        done += seg
    return path[-1]


def test_cancel_and_preempt_on_sim():
    start = LOCS["start"]
    backend, nav = session(Pose2D(start["x"], start["y"], start["theta"]))
    try:
        tourism, education = BY_ID["tourism"], BY_ID["education"]
        a = nav.go_to_pose(Pose2D(tourism["x"], tourism["y"], tourism["theta"]), Goal(kind="navigate", target={}))
        backend.sleep(3.0)
        b = go(nav, education)
        assert a.status == "canceled" and a.reason == f"preempted by {b.id}"
        assert b.status == "succeeded"
        c = nav.go_to_pose(Pose2D(tourism["x"], tourism["y"], tourism["theta"]), Goal(kind="navigate", target={}))
        backend.sleep(2.0)
        assert nav.cancel_task() is c and c.status == "canceled"
        backend.sleep(0.5)
        v = backend.get_robot_velocity()
        assert math.hypot(v.vx, v.vy) < 1e-3 and abs(v.wz) < 1e-3
    finally:
        nav.shutdown()
        backend.shutdown()


def test_localizer_converges_and_tracks_with_odometry_noise():
    start = LOCS["start"]
    true_start = Pose2D(start["x"], start["y"], start["theta"])
    backend, nav = session(true_start, noise=0.03)
    try:
        nav.set_initial_pose(Pose2D(true_start.x + 0.25, true_start.y - 0.17, true_start.theta + math.radians(10)),
                             std_xy=0.3, std_theta=0.2)
        errors, odo = [], []
        for lid in ("education", "retail", "healthcare"):
            loc = BY_ID[lid]
            goal = nav.go_to_pose(Pose2D(loc["x"], loc["y"], loc["theta"]), Goal(kind="navigate", target={}))
            while not goal.wait(0.05):
                # odometry and ground truth of the same sim step (the sim moves up to 2 cm between
                # two reads at this time scale), and the estimate for exactly that odometry
                t = backend.time()
                o, truth = backend.get_robot_position(), backend.get_true_position()
                if t > 10.0 and backend.time() == t:  # converged by then
                    est = nav.localizer.pose(o)
                    errors.append(math.hypot(est.x - truth.x, est.y - truth.y))
                    odo.append(math.hypot(o.x - truth.x, o.y - truth.y))
            assert goal.status == "succeeded", goal.reason
        assert len(errors) > 50 and max(odo) > 0.15
        assert max(errors) < 0.10, max(errors)
        assert backend.collision_count() == 0
    finally:
        nav.shutdown()
        backend.shutdown()
