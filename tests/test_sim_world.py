"""The world built from occupancy grids: merged wall rectangles, the lab map and locations,
the warehouse map from ../shared."""
from __future__ import annotations

import math

import numpy as np
import pybullet as pb
import pytest
import yaml
from hypothesis import given, settings, strategies as st
from hypothesis.extra.numpy import arrays

from robot_sim import PepperSim
from robot_sim.make_lab_map import render
from robot_sim.world import merge_rectangles
from server.navigation.map_io import load_map
from tests.conftest import DATA


@settings(max_examples=60, deadline=None)
@given(arrays(np.bool_, st.tuples(st.integers(1, 25), st.integers(1, 25))))
def test_merged_rectangles_cover_exactly_the_wall_cells(mask):
    cover = np.zeros(mask.shape, dtype=int)
    for r0, c0, r1, c1 in merge_rectangles(mask):
        assert r0 < r1 and c0 < c1
        cover[r0:r1, c0:c1] += 1
    assert np.array_equal(cover, mask.astype(int))   # every wall cell once, no free cell


def test_bad_masks_are_refused():
    with pytest.raises(ValueError):
        merge_rectangles(np.zeros((3, 3, 3), dtype=bool))


@pytest.fixture(scope="module")
def lab():
    grid = load_map(DATA / "maps" / "lab.yaml")
    locs = yaml.safe_load((DATA / "locations.yaml").read_text())
    sim = PepperSim(grid.occupied | grid.unknown, grid.resolution, grid.origin,
                    start=(locs["start"]["x"], locs["start"]["y"], locs["start"]["theta"]))
    yield grid, locs, sim
    sim.shutdown()


def test_lab_map_is_reproducible_from_its_layout():
    img, meta = render(yaml.safe_load((DATA / "maps" / "lab_layout.yaml").read_text()))
    from PIL import Image
    with Image.open(DATA / "maps" / "lab.pgm") as saved:
        assert np.array_equal(np.asarray(saved), img)
    on_disk = yaml.safe_load((DATA / "maps" / "lab.yaml").read_text())
    assert on_disk["resolution"] == meta["resolution"] == 0.05 and on_disk["origin"] == meta["origin"]


def test_lab_walls_are_merged_and_where_the_map_says(lab):
    grid, _, sim = lab
    walls = grid.occupied | grid.unknown
    assert len(sim.world.wall_bodies) < len(sim.world.rects) < walls.sum() / 50
    # vertical rays at random cells: a ray hits a wall body exactly where the map has a wall
    rng = np.random.default_rng(0)
    rows, cols = rng.integers(0, grid.height, 400), rng.integers(0, grid.width, 400)
    centres = [grid.cell_to_world(r, c) for r, c in zip(rows, cols)]
    hits = pb.rayTestBatch([[x, y, 3.0] for x, y in centres], [[x, y, 0.5] for x, y in centres],
                           physicsClientId=sim.client)
    hit = np.array([h[0] in sim.world.wall_bodies for h in hits])
    assert np.array_equal(hit, walls[rows, cols])
    assert hit.any() and not hit.all()


def test_lab_is_about_20_by_14_m_with_four_departments(lab):
    grid, locs, _ = lab
    xmin, xmax, ymin, ymax = grid.extent()
    assert 19 <= xmax - xmin <= 22 and 13 <= ymax - ymin <= 16
    assert sorted(loc["id"] for loc in locs["locations"]) == ["education", "healthcare", "retail", "tourism"]
    for loc in locs["locations"]:
        assert set(loc) == {"id", "name", "x", "y", "theta", "description"}


def clearance_m(grid, x: float, y: float) -> float:
    """Distance from (x, y) to the nearest wall/unknown cell centre."""
    rr, cc = np.nonzero(grid.occupied | grid.unknown)
    ox, oy, _ = grid.origin
    wx, wy = ox + (cc + 0.5) * grid.resolution, oy + (rr + 0.5) * grid.resolution
    return float(np.min(np.hypot(wx - x, wy - y))) - grid.resolution / 2


def test_locations_and_start_are_well_inside_free_space(lab):
    grid, locs, sim = lab
    for p in [locs["start"], *locs["locations"]]:
        assert clearance_m(grid, p["x"], p["y"]) >= 0.8, p
    d, _ = sim.clearance()
    assert d > 0.5


def line_is_blocked(sim, a, b) -> bool:
    """Does the straight line a -> b, at laser height, cross a wall?"""
    hit = pb.rayTestBatch([[a["x"], a["y"], 0.1]], [[b["x"], b["y"], 0.1]], physicsClientId=sim.client)[0]
    return hit[0] in sim.world.wall_bodies


def test_some_departments_are_behind_walls_from_each_other(lab):
    _, locs, sim = lab
    by_id = {p["id"]: p for p in locs["locations"]}
    assert line_is_blocked(sim, by_id["retail"], by_id["healthcare"])
    assert line_is_blocked(sim, by_id["education"], by_id["tourism"])
    assert line_is_blocked(sim, locs["start"], by_id["retail"])


def test_lab_doorways_are_at_least_1_2_m_wide():
    layout = yaml.safe_load((DATA / "maps" / "lab_layout.yaml").read_text())
    for door in layout["doors"]:
        xa, ya, xb, yb = door["rect"]
        assert max(abs(xb - xa), abs(yb - ya)) >= 1.2, door["name"]


@pytest.mark.shared
def test_warehouse_map_builds_and_is_walled(shared_data):
    grid = load_map(shared_data / "maps" / "nav2" / "warehouse.yaml")
    walls = grid.occupied | grid.unknown
    free = np.argwhere(grid.data == 0)
    r, c = free[len(free) // 2]
    x, y = grid.cell_to_world(r, c)
    sim = PepperSim(walls, grid.resolution, grid.origin, start=(x, y, 0.0))
    try:
        assert grid.width == 1006 and grid.height == 1674
        assert len(sim.world.rects) < walls.sum() / 20 and len(sim.world.wall_bodies) < len(sim.world.rects) / 4
        scan = sim.scan_now()
        assert len(scan.ranges) == 57
        # one occupied cell seen from above is a wall in the sim
        rr, cc = np.argwhere(grid.occupied)[0]
        wx, wy = grid.cell_to_world(rr, cc)
        hit = pb.rayTestBatch([[wx, wy, 3.0]], [[wx, wy, 0.5]], physicsClientId=sim.client)[0]
        assert hit[0] in sim.world.wall_bodies
        assert math.isfinite(sim.build_seconds)
    finally:
        sim.shutdown()
