"""Costmap and global planner on synthetic grids and the shared map_server maps (no sim)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from server.backends.base import LaserScan, Pose2D
from server.navigation.config import CostmapConfig, NavConfig, PlannerConfig
from server.navigation.costmap import INSCRIBED, LETHAL, Costmap, inflation_cost
from server.navigation.map_io import FREE, OCCUPIED, UNKNOWN, OccupancyGrid, load_map, save_map
from server.navigation.planner import GlobalPlanner, NoPath, astar_python, traversal_costs


def room(width: int = 80, height: int = 60, res: float = 0.05) -> OccupancyGrid:
    """A walled rectangle (1-cell walls), origin off zero so frames are exercised."""
    data = np.full((height, width), FREE, dtype=np.int8)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = OCCUPIED
    return OccupancyGrid(data, res, (-1.3, 2.1, 0.0), "room")


def wall_with_door(door_rows: tuple[int, int]) -> OccupancyGrid:
    """A room split by a vertical wall at column 40 with a doorway between door_rows."""
    g = room()
    g.data[:, 40] = OCCUPIED
    g.data[door_rows[0]:door_rows[1], 40] = FREE
    return g


def test_inflation_law_values():
    cfg = CostmapConfig(robot_radius=0.3, inflation_radius=0.9, cost_scaling_factor=4.0)
    d = np.array([0.0, 0.1, 0.3, 0.5, 0.8, 0.95])
    cost = inflation_cost(d, cfg.robot_radius, cfg.inflation_radius, cfg.cost_scaling_factor)
    assert cost[0] == LETHAL and cost[1] == INSCRIBED and cost[2] == INSCRIBED
    assert cost[3] == int(252 * math.exp(-4.0 * 0.2))
    assert cost[4] == int(252 * math.exp(-4.0 * 0.5))
    assert cost[5] == 0


def test_costmap_cells_follow_law_from_wall():
    g = room()
    cfg = CostmapConfig()
    cm = Costmap(g, cfg)
    row = 30
    for col in range(1, 25):
        d = col * g.resolution  # distance between cell centres and the wall column 0
        expect = inflation_cost(np.array([d]), cfg.robot_radius, cfg.inflation_radius, cfg.cost_scaling_factor)[0]
        assert cm.static_cost[row, col] == expect, col
    assert cm.static_cost[row, 0] == LETHAL


def test_unknown_is_lethal_for_planning():
    g = room()
    g.data[20:40, 50:70] = UNKNOWN
    cm = Costmap(g, CostmapConfig())
    assert cm.static_cost[30, 60] == LETHAL
    x, y = g.cell_to_world(30, 60)
    with pytest.raises(NoPath, match="unknown"):
        GlobalPlanner().plan(cm, g.cell_to_world(30, 10), (x, y))


def test_path_goes_through_middle_of_doorway():
    g = wall_with_door((20, 40))           # doorway rows 20..39: centre at row 29.5
    cm = Costmap(g, CostmapConfig())
    start, goal = g.cell_to_world(8, 10), g.cell_to_world(52, 70)   # diagonal, biased off-centre
    plan = GlobalPlanner().plan(cm, start, goal)
    pts = np.array(plan.path)
    door_x = g.cell_to_world(0, 40)[0]
    # where the path crosses the wall column
    k = int(np.argmax(pts[:, 0] >= door_x))
    t = (door_x - pts[k - 1, 0]) / (pts[k, 0] - pts[k - 1, 0])
    y_cross = pts[k - 1, 1] + t * (pts[k, 1] - pts[k - 1, 1])
    y_centre = g.cell_to_world(29.5, 0)[1]
    assert abs(y_cross - y_centre) < 0.06, (y_cross, y_centre)
    assert int(cm.segment_costs(pts).max()) < INSCRIBED


def test_planner_matches_plain_astar_cost():
    rng = np.random.default_rng(3)
    g = room(70, 50)
    for _ in range(12):
        r, c = rng.integers(5, 45), rng.integers(5, 65)
        g.data[r:r + rng.integers(2, 6), c:c + rng.integers(2, 6)] = OCCUPIED
    cm = Costmap(g, CostmapConfig())
    planner = GlobalPlanner(PlannerConfig())
    costs = traversal_costs(cm.cost, planner.config)
    free = np.argwhere(np.isfinite(costs))
    labels = cm.free_labels()
    checked = 0
    for _ in range(10):
        s, e = (tuple(int(v) for v in free[i]) for i in rng.integers(len(free), size=2))
        if labels[s] != labels[e]:
            continue
        cells_fast, total_fast = planner._search(costs, s, e)
        cells_ref, total_ref = astar_python(costs, s, e)
        assert cells_fast is not None and cells_ref is not None
        assert total_fast == pytest.approx(total_ref, rel=1e-9, abs=1e-9)
        plan = planner.plan(cm, g.cell_to_world(*s), g.cell_to_world(*e))
        assert plan.cost == pytest.approx(total_ref, rel=1e-9)
        straight = math.dist(g.cell_to_world(*s), g.cell_to_world(*e))
        assert plan.length_m >= straight - 1e-6
        checked += 1
    assert checked >= 5


def test_goal_in_wall_and_too_close_and_outside():
    g = room()
    cm = Costmap(g, CostmapConfig())
    p = GlobalPlanner()
    start = g.cell_to_world(30, 40)
    with pytest.raises(NoPath, match="inside a wall"):
        p.plan(cm, start, g.cell_to_world(0, 40))
    with pytest.raises(NoPath, match="too close"):
        p.plan(cm, start, g.cell_to_world(2, 40))
    with pytest.raises(NoPath, match="outside the map"):
        p.plan(cm, start, (100.0, 100.0))
    with pytest.raises(NoPath, match="valid coordinates"):
        p.plan(cm, start, (float("nan"), 1.0))


def test_enclosed_area_is_no_path():
    g = room()
    g.data[20:41, 50] = g.data[20:41, 70] = OCCUPIED
    g.data[20, 50:71] = g.data[40, 50:71] = OCCUPIED
    cm = Costmap(g, CostmapConfig())
    with pytest.raises(NoPath, match="cannot reach"):
        GlobalPlanner().plan(cm, g.cell_to_world(30, 10), g.cell_to_world(30, 60))


def test_wall_forces_detour():
    g = wall_with_door((40, 59))
    cm = Costmap(g, CostmapConfig())
    s, e = g.cell_to_world(15, 20), g.cell_to_world(15, 60)
    plan = GlobalPlanner().plan(cm, s, e)
    assert plan.length_m > 1.5 * math.dist(s, e)
    assert plan.path[0] == pytest.approx(s) and plan.path[-1] == pytest.approx(e)


def scan_from(points_robot: list[tuple[float, float]], n: int = 181) -> LaserScan:
    """A scan whose only returns are the given robot-frame points (others: no return)."""
    inc = math.pi / (n - 1)
    ranges = [math.inf] * n
    for x, y in points_robot:
        i = round((math.atan2(y, x) + math.pi / 2) / inc)
        ranges[i] = math.hypot(x, y)
    return LaserScan(-math.pi / 2, math.pi / 2, inc, 0.05, 3.0, ranges)


def test_obstacle_layer_marks_inflates_clears_and_decays():
    g = room()
    cfg = CostmapConfig()
    cm = Costmap(g, cfg)
    pose = Pose2D(*g.cell_to_world(30, 20), 0.0)
    assert cm.update_scan(pose, scan_from([(1.0, 0.0)]), now=0.0)
    hit = (pose.x + 1.0, pose.y)
    assert cm.cost_at(*hit) == LETHAL
    assert cm.cost_at(hit[0] - 0.2, hit[1]) == INSCRIBED
    assert cm.static_cost[g.world_to_cell(*hit)] < INSCRIBED
    # the same beam now passes through (the obstacle moved away): cleared by raytrace
    assert cm.update_scan(pose, scan_from([]), now=1.0)
    assert cm.cost_at(*hit) == cm.static_cost[g.world_to_cell(*hit)]
    # a mark not seen again decays
    cm.update_scan(pose, scan_from([(1.0, 0.5)]), now=2.0)
    assert cm.num_marks >= 1
    side = LaserScan(-0.1, 0.1, 0.1, 0.05, 3.0, [math.inf, math.inf, math.inf])  # looks elsewhere
    cm.update_scan(Pose2D(pose.x, pose.y, math.pi), side, now=2.0 + cfg.obstacle_layer.decay_s + 0.1)
    assert cm.num_marks == 0
    # hits on the map's own wall are the static layer's, not new marks
    to_wall = pose.x - g.cell_to_world(30, 0)[0] - 0.5 * g.resolution   # the wall's face, behind
    cm.update_scan(Pose2D(pose.x, pose.y, math.pi), scan_from([(to_wall, 0.0)]), now=20.0)
    assert cm.num_marks == 0


def test_obstacle_layer_nan_beams_neither_mark_nor_clear():
    """NaN = not observed (the gaps between Pepper's lasers): a mark behind a NaN beam stays,
    the same beam as inf ("nothing within range") clears it."""
    g = room()
    cm = Costmap(g, CostmapConfig())
    pose = Pose2D(*g.cell_to_world(30, 20), 0.0)
    hit = (pose.x + 1.0, pose.y)
    assert cm.update_scan(pose, scan_from([(1.0, 0.0)]), now=0.0)
    assert cm.cost_at(*hit) == LETHAL
    blind = scan_from([])
    blind = LaserScan(blind.angle_min, blind.angle_max, blind.angle_increment, blind.range_min, blind.range_max,
                      [math.nan] * len(blind.ranges))
    assert not cm.update_scan(pose, blind, now=1.0)          # nothing seen: nothing changes
    assert cm.cost_at(*hit) == LETHAL and cm.num_marks >= 1
    assert cm.update_scan(pose, scan_from([]), now=2.0)      # inf along that beam: cleared
    assert cm.cost_at(*hit) == cm.static_cost[g.world_to_cell(*hit)]


def test_map_round_trip_shared_maps(shared_data, tmp_path):
    for name in ("nav2/depot", "turtlebot3/world"):
        g = load_map(shared_data / "maps" / f"{name}.yaml")
        back = load_map(save_map(g, tmp_path / f"{name.replace('/', '_')}.yaml"))
        assert back.origin == g.origin and back.resolution == g.resolution
        assert np.array_equal(back.occupied, g.occupied) and np.array_equal(back.unknown, g.unknown)


@pytest.mark.parametrize("name", ["nav2/warehouse", "nav2/depot", "turtlebot3/world"])
def test_planning_on_shared_maps(shared_data, name):
    g = load_map(shared_data / "maps" / f"{name}.yaml")
    cm = Costmap(g, NavConfig.load().costmap)
    planner = GlobalPlanner(NavConfig.load().planner)
    labels = cm.free_labels()
    biggest = np.argmax(np.bincount(labels.ravel())[1:]) + 1
    cells = np.argwhere(labels == biggest)
    rng = np.random.default_rng(1)
    for _ in range(3):
        a, b = cells[rng.integers(len(cells), size=2)]
        s, e = g.cell_to_world(*a), g.cell_to_world(*b)
        plan = planner.plan(cm, s, e)
        pts = np.array(plan.path)
        assert int(cm.segment_costs(pts).max()) < INSCRIBED
        assert plan.length_m >= math.dist(s, e) - 1e-6
        assert plan.path[-1] == pytest.approx(e)
    if name == "nav2/warehouse":
        assert plan.coarsening > 1


def _farthest_from_walls(cm: Costmap, path: list) -> float:
    """The largest distance from a map wall along the waypoint polyline (sampled every 2.5 cm)."""
    pts = np.asarray(path, dtype=np.float64)
    samples = np.vstack([a + (b - a) * t for a, b in zip(pts, pts[1:]) for t in np.linspace(0, 1, 40)])
    rows, cols = cm.grid.world_to_cells(samples[:, 0], samples[:, 1])
    return float(cm.static_dist[rows, cols].max())


def test_coastal_routes_keep_a_wall_within_laser_range_on_every_lab_pair():
    """Pepper's lasers reach 3 m: with the coastal term every route between two departments stays
    within 2.5 m of a wall (the tourism room's middle is ~3.3 m from all of them); without it
    the straight shortcut across that room is taken."""
    import itertools
    from pathlib import Path
    import yaml
    root = Path(__file__).resolve().parents[1]
    locs = {l["id"]: l for l in yaml.safe_load((root / "data" / "locations.yaml").read_text())["locations"]}
    config = NavConfig.load()
    assert config.planner.coastal_cost > 0
    grid = load_map(root / "data" / "maps" / "lab.yaml")
    cm = Costmap(grid, config.costmap)
    coastal, plain = GlobalPlanner(config.planner), GlobalPlanner(PlannerConfig(**{**vars(config.planner),
                                                                                 "coastal_cost": 0.0}))
    worst_plain = 0.0
    for a, b in itertools.permutations(locs, 2):
        start, goal = (locs[a]["x"], locs[a]["y"]), (locs[b]["x"], locs[b]["y"])
        plan = coastal.plan(cm, start, goal)
        assert _farthest_from_walls(cm, plan.path) <= 2.5, (a, b)
        assert int(cm.segment_costs(plan.path).max()) < INSCRIBED, (a, b)
        worst_plain = max(worst_plain, _farthest_from_walls(cm, plain.plan(cm, start, goal).path))
    assert worst_plain > 2.8, worst_plain   # the term is what keeps the walls in view
