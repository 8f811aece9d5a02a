"""The static world: occupancy-grid walls merged into rectangles, a floor, and box obstacles.

One pybullet body per occupied cell would mean a million bodies on a warehouse map, so cells
are merged (horizontal runs per row, then identical runs in consecutive rows stacked into
one rectangle, all in numpy) and the rectangles of each tile are packed into one compound
body; pybullet's broadphase then finds the few bodies near the robot cheaply.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet as pb


@dataclass(frozen=True)
class GridSpec:
    """What the sim needs from a map: the wall mask and where its cells are (map_server frame)."""

    walls: np.ndarray                    # bool (height, width); row 0 = y at origin
    resolution: float                    # m per cell
    origin: tuple[float, float, float]   # x, y, yaw of cell (0, 0)'s corner


def merge_rectangles(mask: np.ndarray) -> np.ndarray:
    """Cover the True cells of `mask` with disjoint rectangles; returns int array (n, 4) of
    row0, col0, row1, col1 (exclusive ends). Vectorised: row runs, then vertical stacking."""
    mask = np.asarray(mask, dtype=bool)
    if mask.ndim != 2:
        raise ValueError(f"wall mask must be 2-D, got shape {mask.shape}")
    h, w = mask.shape
    if not mask.any():
        return np.zeros((0, 4), dtype=np.int64)
    padded = np.zeros((h, w + 2), dtype=np.int8)
    padded[:, 1:-1] = mask
    d = np.diff(padded, axis=1)
    sr, sc = np.nonzero(d == 1)      # run starts (row-major order)
    er, ec = np.nonzero(d == -1)     # run ends (exclusive), same order
    assert np.array_equal(sr, er)
    order = np.lexsort((sr, ec, sc))  # group identical (c0, c1), rows ascending
    r, c0, c1 = sr[order], sc[order], ec[order]
    new = np.ones(len(r), dtype=bool)
    new[1:] = ~((c0[1:] == c0[:-1]) & (c1[1:] == c1[:-1]) & (r[1:] == r[:-1] + 1))
    starts = np.flatnonzero(new)
    last = np.r_[starts[1:], len(r)] - 1
    return np.stack([r[starts], c0[starts], r[last] + 1, c1[starts]], axis=1).astype(np.int64)


def _rect_boxes(rects: np.ndarray, spec: GridSpec) -> tuple[np.ndarray, np.ndarray]:
    """Centres (n, 2) and half sizes (n, 2) in the map frame, before the origin's yaw."""
    res = spec.resolution
    r0, c0, r1, c1 = rects.T.astype(np.float64)
    centres = np.stack([(c0 + c1) * 0.5 * res, (r0 + r1) * 0.5 * res], axis=1)
    halves = np.stack([(c1 - c0) * 0.5 * res, (r1 - r0) * 0.5 * res], axis=1)
    return centres, halves


class World:
    """Walls, floor and boxes in one pybullet client; the caller holds the sim lock."""

    MAX_SHAPES_PER_BODY = 16  # pybullet keeps at most 16 shapes of a compound (MAX_COMPOUND_COLLISION_SHAPES)

    def __init__(self, client: int, spec: GridSpec, wall_height: float = 2.0, tile: float = 4.0):
        self.client = client
        self.spec = spec
        self.wall_height = wall_height
        self.rects = merge_rectangles(spec.walls)
        self.wall_bodies: list[int] = []
        self._boxes: dict[int, dict] = {}
        self._build_floor()
        self._build_walls(tile)

    # -- construction ------------------------------------------------------------------
    def _build_floor(self) -> None:
        h, w = self.spec.walls.shape
        res, (ox, oy, yaw) = self.spec.resolution, self.spec.origin
        half = [w * res / 2 + 1.0, h * res / 2 + 1.0, 0.005]
        cx, cy = self._to_map(np.array([[w * res / 2, h * res / 2]]))[0]
        vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=[0.75, 0.72, 0.65, 1],
                                   physicsClientId=self.client)
        # visual only: the floor is seen by the depth camera but never "collides" with the base
        self.floor = pb.createMultiBody(0, -1, vis, basePosition=[cx, cy, -0.005],
                                        baseOrientation=pb.getQuaternionFromEuler([0, 0, yaw]),
                                        physicsClientId=self.client)

    def _to_map(self, pts: np.ndarray) -> np.ndarray:
        ox, oy, yaw = self.spec.origin
        c, s = math.cos(yaw), math.sin(yaw)
        return np.stack([ox + c * pts[:, 0] - s * pts[:, 1], oy + s * pts[:, 0] + c * pts[:, 1]], axis=1)

    def _build_walls(self, tile: float) -> None:
        if len(self.rects) == 0:
            return
        centres, halves = _rect_boxes(self.rects, self.spec)
        world_centres = self._to_map(centres)
        keys = np.floor(centres / max(tile, self.spec.resolution)).astype(np.int64)
        order = np.lexsort((keys[:, 1], keys[:, 0]))
        keys = keys[order]
        split = np.flatnonzero(np.any(np.diff(keys, axis=0) != 0, axis=1)) + 1
        yaw = self.spec.origin[2]
        orn = pb.getQuaternionFromEuler([0, 0, yaw])
        hz = self.wall_height / 2
        for chunk in np.split(order, split):
            for sub in np.array_split(chunk, max(1, math.ceil(len(chunk) / self.MAX_SHAPES_PER_BODY))):
                base = world_centres[sub].mean(axis=0)
                local = world_centres[sub] - base
                frames = [[float(x), float(y), hz] for x, y in local]
                # halves are in the map's (pre-yaw) axes: rotate each box by the origin yaw
                ext = [[float(a), float(b), hz] for a, b in halves[sub]]
                n = len(sub)
                col = pb.createCollisionShapeArray([pb.GEOM_BOX] * n, halfExtents=ext,
                                                   collisionFramePositions=frames,
                                                   collisionFrameOrientations=[orn] * n,
                                                   physicsClientId=self.client)
                vis = pb.createVisualShapeArray([pb.GEOM_BOX] * n, halfExtents=ext,
                                                visualFramePositions=frames,
                                                visualFrameOrientations=[orn] * n,
                                                rgbaColors=[[0.55, 0.55, 0.6, 1]] * n,
                                                physicsClientId=self.client) if n else -1
                body = pb.createMultiBody(0, col, vis, basePosition=[float(base[0]), float(base[1]), 0.0],
                                          physicsClientId=self.client)
                self.wall_bodies.append(body)

    # -- boxes (people, furniture not on the map) ----------------------------------------
    def add_box(self, x: float, y: float, size_x: float = 0.5, size_y: float = 0.5,
                height: float = 1.7, yaw: float = 0.0) -> int:
        for name, v in (("x", x), ("y", y), ("size_x", size_x), ("size_y", size_y),
                        ("height", height), ("yaw", yaw)):
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"add_box: {name} must be a finite number, got {v!r}")
        if min(size_x, size_y, height) <= 0 or max(size_x, size_y) > 50 or height > 10:
            raise ValueError("add_box: sizes must be in (0, 50] m and height in (0, 10] m")
        half = [size_x / 2, size_y / 2, height / 2]
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=self.client)
        vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=[0.8, 0.45, 0.2, 1],
                                   physicsClientId=self.client)
        body = pb.createMultiBody(0, col, vis, basePosition=[x, y, height / 2],
                                  baseOrientation=pb.getQuaternionFromEuler([0, 0, yaw]),
                                  physicsClientId=self.client)
        self._boxes[body] = {"id": body, "x": float(x), "y": float(y), "size_x": float(size_x),
                             "size_y": float(size_y), "height": float(height), "yaw": float(yaw)}
        return body

    def remove_box(self, box_id: int) -> None:
        if box_id not in self._boxes:
            raise KeyError(f"no box with id {box_id!r} (known: {sorted(self._boxes)})")
        pb.removeBody(box_id, physicsClientId=self.client)
        del self._boxes[box_id]

    def boxes(self) -> list[dict]:
        return [dict(b) for b in self._boxes.values()]

    def obstacle_ids(self) -> set[int]:
        return set(self.wall_bodies) | set(self._boxes)
