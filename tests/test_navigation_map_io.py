"""map_io on small synthetic map_server maps written here (no ../shared data): negate, the
occupied/free thresholds, trinary vs scale, the origin, unknown cells, image row order, and a
save -> load round trip. Expected cells follow map_server's rule: p = (255 - v) / 255 (v / 255
with negate), occupied if p > occupied_thresh, free if p < free_thresh, else unknown (trinary)
or a value in between (scale)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

from server.navigation.map_io import FREE, OCCUPIED, UNKNOWN, MapError, OccupancyGrid, load_map, save_map

# image rows top (largest y) to bottom; pixel values 0..255
PIXELS = np.array([[0, 254, 205, 100],
                   [80, 254, 254, 0],
                   [254, 254, 30, 160]], dtype=np.uint8)


def write_map(folder: Path, pixels: np.ndarray = PIXELS, **meta) -> Path:
    Image.fromarray(pixels, mode="L").save(folder / "m.pgm")
    doc = {"image": "m.pgm", "resolution": 0.1, "origin": [-1.5, 2.0, 0.0], "negate": 0,
           "occupied_thresh": 0.65, "free_thresh": 0.196} | meta
    (folder / "m.yaml").write_text(yaml.safe_dump(doc))
    return folder / "m.yaml"


def expected(pixels: np.ndarray, negate: int = 0, occ: float = 0.65, free: float = 0.196) -> np.ndarray:
    p = pixels / 255.0 if negate else (255.0 - pixels) / 255.0
    out = np.where(p > occ, OCCUPIED, np.where(p < free, FREE, UNKNOWN))
    return np.flipud(out)   # data row 0 is the image's bottom row


def test_trinary_with_row_order_and_unknown(tmp_path):
    g = load_map(write_map(tmp_path))
    assert g.data.shape == (3, 4)
    assert (g.data == expected(PIXELS)).all()
    assert g.data[2, 0] == OCCUPIED and g.data[0, 0] == FREE      # image top-left is the map's top row
    assert g.unknown[2, 2] and g.unknown[2, 3]                     # 205 (map_saver's unknown) and 100
    assert g.occupied.sum() == 4 and set(np.unique(g.data)) == {FREE, UNKNOWN, OCCUPIED}


def test_negate_inverts_the_probability(tmp_path):
    g = load_map(write_map(tmp_path, negate=1))
    assert (g.data == expected(PIXELS, negate=1)).all()
    assert g.data[2, 0] == FREE and g.data[2, 1] == OCCUPIED       # black is free, white occupied


def test_thresholds_are_honoured(tmp_path):
    g = load_map(write_map(tmp_path, occupied_thresh=0.5, free_thresh=0.3))
    assert (g.data == expected(PIXELS, occ=0.5, free=0.3)).all()
    assert g.data[2, 3] == OCCUPIED        # 100: p 0.61, above the lowered occupied threshold
    assert g.data[2, 2] == FREE            # 205: p 0.196, below the raised free threshold
    assert (load_map(write_map(tmp_path)).data != g.data).any()


def test_scale_mode_keeps_the_in_between_values(tmp_path):
    ramp = np.array([[255, 190, 150, 120, 100, 0]], dtype=np.uint8)   # p 0, .25, .41, .53, .61, 1
    g = load_map(write_map(tmp_path, ramp, mode="scale"))
    row = g.data[0].astype(int)
    assert row[0] == FREE and row[-1] == OCCUPIED
    mid = row[1:-1]
    assert ((mid >= 1) & (mid <= 99)).all() and (np.diff(mid) > 0).all(), row   # darker = more likely occupied
    trinary = load_map(write_map(tmp_path, ramp)).data[0]
    assert (trinary[1:-1] == UNKNOWN).all()


def test_origin_and_resolution_place_the_cells(tmp_path):
    g = load_map(write_map(tmp_path, origin=[-1.5, 2.0, 0.0], resolution=0.1))
    assert g.origin == (-1.5, 2.0, 0.0) and g.resolution == 0.1
    assert g.world_to_cell(-1.45, 2.05) == (0, 0) and g.world_to_cell(-1.15, 2.25) == (2, 3)
    xs, ys = g.cells_to_world(np.array([0, 2]), np.array([0, 3]))
    assert np.allclose(xs, [-1.45, -1.15]) and np.allclose(ys, [2.05, 2.25])
    assert g.extent() == pytest.approx((-1.5, -1.1, 2.0, 2.3))
    assert not g.in_bounds(*g.world_to_cell(-1.55, 2.05)) and not g.in_bounds(*g.world_to_cell(-1.45, 2.31))


def test_save_then_load_round_trip(tmp_path):
    data = np.full((5, 7), FREE, dtype=np.int8)
    data[0, :], data[4, 2:5], data[2, 6] = OCCUPIED, UNKNOWN, OCCUPIED
    grid = OccupancyGrid(data, 0.05, (3.0, -2.0, 0.0), "room")
    path = save_map(grid, tmp_path / "room.yaml")
    back = load_map(path)
    assert (back.data == data).all() and back.resolution == 0.05 and back.origin == (3.0, -2.0, 0.0)
    pgm = np.asarray(Image.open(tmp_path / "room.pgm"))
    assert set(np.unique(pgm)) == {0, 205, 254} and (pgm[-1] == 0).all()   # map_saver's values, top row last
    meta = yaml.safe_load(path.read_text())
    assert meta["mode"] == "trinary" and meta["negate"] == 0 and meta["image"] == "room.pgm"


def test_broken_maps_are_clear_errors(tmp_path):
    (tmp_path / "a.yaml").write_text("image: m.pgm\nresolution: 0.1\n")
    with pytest.raises(MapError, match="missing key 'origin'"):
        load_map(tmp_path / "a.yaml")
    with pytest.raises(MapError, match="cannot read image"):
        load_map(write_map(tmp_path, image="nope.pgm"))
    with pytest.raises(MapError, match="resolution > 0"):
        load_map(write_map(tmp_path, resolution=0))
