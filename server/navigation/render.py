"""`GET /map.png`: the map with the locations, the robot, its path and the latest scan.

PIL rather than matplotlib: a map render is a few ms, so a page can poll it. The image is the
map's own pixels (scaled to at most `max_size` px on the long side; map row 0 at the bottom,
as map_server shows it), so what a user sees is exactly what the planner plans on."""
from __future__ import annotations

import io
import math

import numpy as np
from PIL import Image, ImageDraw

from server.backends.base import LaserScan, Pose2D
from server.navigation.map_io import FREE, UNKNOWN, OccupancyGrid

COLOURS = [(31, 119, 180), (44, 160, 44), (214, 39, 40), (148, 103, 189), (255, 127, 14), (23, 190, 207)]


def render_map_png(grid: OccupancyGrid, locations: list[dict], pose: Pose2D | None, path: list,
                   scan_points=None, max_size: int = 900, costmap=None) -> bytes:
    """PNG bytes. `path` is [[x, y], ...] in the map frame; `scan_points` is an N×2 array of
    map-frame points (or a (LaserScan, Pose2D) pair); `costmap` tints the inflation band."""
    img = np.full(grid.data.shape + (3,), 205, dtype=np.uint8)          # unknown: grey
    img[grid.data == FREE] = 254
    img[grid.occupied] = 0
    if costmap is not None:
        cost = costmap.cost
        band = (cost > 0) & ~grid.occupied & (grid.data != UNKNOWN)
        tint = (cost[band].astype(np.float64) / 254.0)[:, None]
        img[band] = (img[band] * (1 - 0.45 * tint) + np.array([120, 160, 255]) * 0.45 * tint).astype(np.uint8)
    img = np.flipud(img)
    scale = max(1.0, min(max_size / max(grid.width, grid.height), 8.0)) if max(grid.width, grid.height) < max_size \
        else max_size / max(grid.width, grid.height)
    size = (max(1, round(grid.width * scale)), max(1, round(grid.height * scale)))
    pic = Image.fromarray(img).resize(size, Image.NEAREST)
    draw = ImageDraw.Draw(pic)

    def px(x: float, y: float) -> tuple[float, float]:
        r, c = _cell_float(grid, x, y)
        return c * scale, (grid.height - r) * scale

    if path:
        pts = [px(float(p[0]), float(p[1])) for p in path]
        if len(pts) > 1:
            draw.line(pts, fill=(0, 170, 0), width=max(2, round(scale * 0.8)))
    points = _scan_points(scan_points)
    if points is not None:
        for x, y in points:
            u, v = px(x, y)
            draw.rectangle([u - 1.5, v - 1.5, u + 1.5, v + 1.5], fill=(230, 0, 0))
    rad = max(4.0, 0.25 / grid.resolution * scale)
    for k, loc in enumerate(locations):
        u, v = px(float(loc["x"]), float(loc["y"]))
        colour = COLOURS[k % len(COLOURS)]
        draw.ellipse([u - rad * 0.6, v - rad * 0.6, u + rad * 0.6, v + rad * 0.6], outline=colour, width=2)
        draw.text((u + rad * 0.7, v - 6), str(loc.get("name") or loc.get("id", "")), fill=colour)
    if pose is not None:
        u, v = px(pose.x, pose.y)
        draw.ellipse([u - rad, v - rad, u + rad, v + rad], fill=(255, 200, 0), outline=(0, 0, 0))
        draw.line([(u, v), (u + 1.6 * rad * math.cos(pose.theta), v - 1.6 * rad * math.sin(pose.theta))],
                  fill=(0, 0, 0), width=2)
    out = io.BytesIO()
    pic.save(out, format="PNG")
    return out.getvalue()


def _cell_float(grid: OccupancyGrid, x: float, y: float) -> tuple[float, float]:
    """Continuous (row, col) of a map point (cell corners at integers)."""
    ox, oy, yaw = grid.origin
    dx, dy = x - ox, y - oy
    if yaw:
        c, s = math.cos(-yaw), math.sin(-yaw)
        dx, dy = c * dx - s * dy, s * dx + c * dy
    return dy / grid.resolution, dx / grid.resolution


def scan_to_points(scan: LaserScan, pose: Pose2D) -> np.ndarray:
    """Map-frame end points of the scan's returns."""
    r = np.asarray(scan.ranges, dtype=np.float64)
    a = scan.angle_min + scan.angle_increment * np.arange(r.size) + pose.theta
    ok = np.isfinite(r) & (r >= scan.range_min) & (r < scan.range_max)
    return np.column_stack([pose.x + r[ok] * np.cos(a[ok]), pose.y + r[ok] * np.sin(a[ok])])


def _scan_points(scan_points) -> np.ndarray | None:
    if scan_points is None:
        return None
    if isinstance(scan_points, tuple) and len(scan_points) == 2 and isinstance(scan_points[0], LaserScan):
        return scan_to_points(*scan_points)
    pts = np.asarray(scan_points, dtype=np.float64)
    return pts.reshape(-1, 2) if pts.size else None
