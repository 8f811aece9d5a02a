"""ROS map_server maps (YAML + PGM/PNG), read and written like map_server/map_saver do.

The YAML keys: image, resolution, origin [x, y, yaw], negate, occupied_thresh, free_thresh,
and optional mode (trinary | scale | raw; default trinary). The image's top row is the map's
far edge (largest y), so row 0 of `data` here is the bottom row (y = origin.y), as ROS'
OccupancyGrid is laid out.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml
from PIL import Image

FREE, UNKNOWN, OCCUPIED = 0, -1, 100


class MapError(ValueError):
    """A map file that cannot be read; the message says what is wrong and where."""


@dataclass
class OccupancyGrid:
    """data[row, col]: 0 free, 100 occupied, -1 unknown (scale mode: 1..99 in between)."""

    data: np.ndarray          # int8, shape (height, width), row 0 = y at origin
    resolution: float         # m per cell
    origin: tuple[float, float, float]  # pose of cell (0, 0)'s corner in the map frame
    name: str = "map"

    @property
    def height(self) -> int:
        return int(self.data.shape[0])

    @property
    def width(self) -> int:
        return int(self.data.shape[1])

    @property
    def occupied(self) -> np.ndarray:
        return self.data >= 65 if self.data.max(initial=0) > 1 else self.data == OCCUPIED

    @property
    def unknown(self) -> np.ndarray:
        return self.data == UNKNOWN

    def world_to_cell(self, x: float, y: float) -> tuple[int, int]:
        """(row, col) of the cell holding (x, y); may be outside the grid."""
        ox, oy, yaw = self.origin
        dx, dy = x - ox, y - oy
        if yaw:
            c, s = math.cos(-yaw), math.sin(-yaw)
            dx, dy = c * dx - s * dy, s * dx + c * dy
        return int(math.floor(dy / self.resolution)), int(math.floor(dx / self.resolution))

    def cell_to_world(self, row: float, col: float) -> tuple[float, float]:
        """Centre of cell (row, col) in the map frame."""
        ox, oy, yaw = self.origin
        dx, dy = (col + 0.5) * self.resolution, (row + 0.5) * self.resolution
        if yaw:
            c, s = math.cos(yaw), math.sin(yaw)
            dx, dy = c * dx - s * dy, s * dx + c * dy
        return ox + dx, oy + dy

    def world_to_cells(self, xs: np.ndarray, ys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Vectorised `world_to_cell`: int arrays (rows, cols), possibly outside the grid."""
        ox, oy, yaw = self.origin
        dx, dy = np.asarray(xs, dtype=np.float64) - ox, np.asarray(ys, dtype=np.float64) - oy
        if yaw:
            c, s = math.cos(-yaw), math.sin(-yaw)
            dx, dy = c * dx - s * dy, s * dx + c * dy
        return np.floor(dy / self.resolution).astype(np.intp), np.floor(dx / self.resolution).astype(np.intp)

    def cells_to_world(self, rows: np.ndarray, cols: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Vectorised `cell_to_world`: centres of the cells (float arrays x, y)."""
        ox, oy, yaw = self.origin
        dx = (np.asarray(cols, dtype=np.float64) + 0.5) * self.resolution
        dy = (np.asarray(rows, dtype=np.float64) + 0.5) * self.resolution
        if yaw:
            c, s = math.cos(yaw), math.sin(yaw)
            dx, dy = c * dx - s * dy, s * dx + c * dy
        return ox + dx, oy + dy

    def in_bounds(self, row: int, col: int) -> bool:
        return 0 <= row < self.height and 0 <= col < self.width

    def extent(self) -> tuple[float, float, float, float]:
        """(xmin, xmax, ymin, ymax) of the grid (origin yaw ignored), for plotting."""
        ox, oy, _ = self.origin
        return ox, ox + self.width * self.resolution, oy, oy + self.height * self.resolution


def load_map(yaml_path: str | Path) -> OccupancyGrid:
    """Read a map_server YAML and its image, honouring negate, thresholds, mode and origin."""
    yaml_path = Path(yaml_path)
    try:
        meta = yaml.safe_load(yaml_path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise MapError(f"cannot read map file {yaml_path}: {exc}") from exc
    if not isinstance(meta, dict):
        raise MapError(f"{yaml_path}: expected a YAML mapping with image, resolution, origin")
    for key in ("image", "resolution", "origin"):
        if key not in meta:
            raise MapError(f"{yaml_path}: missing key '{key}'")
    try:
        resolution = float(meta["resolution"])
        origin = tuple(float(v) for v in meta["origin"])
        negate = int(meta.get("negate", 0))
        occ_th = float(meta.get("occupied_thresh", 0.65))
        free_th = float(meta.get("free_thresh", 0.196))
    except (TypeError, ValueError) as exc:
        raise MapError(f"{yaml_path}: bad number in map metadata: {exc}") from exc
    if len(origin) != 3 or not resolution > 0:
        raise MapError(f"{yaml_path}: origin must be [x, y, yaw] and resolution > 0")
    mode = str(meta.get("mode", "trinary"))
    image_path = (yaml_path.parent / str(meta["image"])).resolve()
    try:
        with Image.open(image_path) as img:
            has_alpha = img.mode in ("LA", "RGBA")
            pixels = np.asarray(img.convert("LA" if has_alpha else "L"), dtype=np.float64)
    except OSError as exc:
        raise MapError(f"{yaml_path}: cannot read image {image_path}: {exc}") from exc
    gray = pixels[..., 0] if pixels.ndim == 3 else pixels
    p = gray / 255.0 if negate else (255.0 - gray) / 255.0  # probability of occupancy
    data = np.full(gray.shape, UNKNOWN, dtype=np.int8)
    if mode == "raw":
        data = np.clip(gray, -1, 100).astype(np.int8)
    else:
        data[p > occ_th] = OCCUPIED
        data[p < free_th] = FREE
        if mode == "scale":
            mid = (p >= free_th) & (p <= occ_th)
            data[mid] = np.clip(1 + 98 * (p[mid] - free_th) / max(occ_th - free_th, 1e-9), 1, 99).astype(np.int8)
        if has_alpha:
            data[pixels[..., 1] < 255] = UNKNOWN
    return OccupancyGrid(np.flipud(data).copy(), resolution, origin, yaml_path.stem)  # type: ignore[arg-type]


def save_map(grid: OccupancyGrid, yaml_path: str | Path) -> Path:
    """Write grid as map_saver does (trinary PGM: 0 occupied, 254 free, 205 unknown)."""
    yaml_path = Path(yaml_path)
    image_path = yaml_path.with_suffix(".pgm")
    img = np.full(grid.data.shape, 205, dtype=np.uint8)
    img[grid.data == FREE] = 254
    img[grid.occupied] = 0
    Image.fromarray(np.flipud(img)).save(image_path)
    meta = {
        "image": image_path.name, "mode": "trinary", "resolution": grid.resolution,
        "origin": [float(v) for v in grid.origin], "negate": 0,
        "occupied_thresh": 0.65, "free_thresh": 0.196,
    }
    yaml_path.write_text(yaml.safe_dump(meta, sort_keys=False))
    return yaml_path
