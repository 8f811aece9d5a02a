"""Pepper's three base lasers (rayTestBatch) and the head depth camera as a virtual laser.

Both return `Scan`s in the robot frame (x forward, y left, angles CCW from x), ranges measured
from the robot centre. The lasers' combined scan runs from the right sector's first ray to the
left sector's last ray at one laser's angular step; angles between sectors (where Pepper has
no laser) are NaN, rays that hit nothing within range are inf.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pybullet as pb


@dataclass(frozen=True)
class Scan:
    angle_min: float
    angle_max: float
    angle_increment: float
    range_min: float
    range_max: float
    ranges: list[float]
    stamp: float = 0.0
    source: str = "laser"
    hit_ids: list[int] = field(default_factory=list, compare=False)  # body hit per ray (-1: none)


class Lasers:
    """Three 60-degree, 15-ray sectors; a static ray pattern rotated to the base pose."""

    def __init__(self, client: int, cfg: dict):
        self.client = client
        self.height = float(cfg["height"])
        self.r0 = float(cfg["start_radius"])
        self.range_max = float(cfg["range_max"])
        n, fov = int(cfg["rays"]), float(cfg["fov"])
        self.increment = fov / (n - 1)
        yaws = sorted(float(y) for y in cfg["yaws"])
        self.angle_min = yaws[0] - fov / 2
        self.angle_max = yaws[-1] + fov / 2
        count = int(round((self.angle_max - self.angle_min) / self.increment)) + 1
        self.angles = self.angle_min + self.increment * np.arange(count)
        covered = np.zeros(count, dtype=bool)
        for yaw in yaws:
            lo = yaw - fov / 2
            start = int(round((lo - self.angle_min) / self.increment))
            covered[start:start + n] = True
        self.covered = covered
        self.ray_angles = self.angles[covered]

    def scan(self, x: float, y: float, theta: float, stamp: float) -> Scan:
        a = self.ray_angles + theta
        c, s = np.cos(a), np.sin(a)
        z = np.full_like(a, self.height)
        frm = np.stack([x + self.r0 * c, y + self.r0 * s, z], axis=1)
        to = np.stack([x + self.range_max * c, y + self.range_max * s, z], axis=1)
        hits = pb.rayTestBatch(frm.tolist(), to.tolist(), physicsClientId=self.client)
        span = self.range_max - self.r0
        ranges = np.full(len(self.angles), np.nan)
        ids = np.full(len(self.angles), -1, dtype=np.int64)
        measured = np.array([self.r0 + h[2] * span if h[0] >= 0 else np.inf for h in hits])
        ranges[self.covered] = measured
        ids[self.covered] = [h[0] for h in hits]
        return Scan(self.angle_min, self.angle_max, self.increment, self.r0, self.range_max,
                    ranges.tolist(), stamp, "laser", ids.tolist())


class DepthCamera:
    """The head's depth camera rendered by TinyRenderer, turned into a planar scan like
    depthimage_to_laserscan: metric depth from the z-buffer, a band of `scan_height` rows
    around the image centre, the nearest point per column, re-expressed in the robot frame."""

    def __init__(self, client: int, cfg: dict):
        self.client = client
        self.w, self.h = int(cfg["width"]), int(cfg["height"])
        self.near, self.far = float(cfg["near"]), float(cfg["far"])
        self.vfov = float(cfg["vfov_deg"])
        self.hfov = math.radians(float(cfg["hfov_deg"]))
        self.range_min, self.range_max = float(cfg["range_min"]), float(cfg["range_max"])
        self.band = max(1, int(cfg["scan_height"]))
        # the scan uses only the band of rows: render just those (the same pixel rays, through a
        # frustum cropped to the band), ~h/band times fewer pixels than the full image
        self.r0 = self.h // 2 - self.band // 2
        top = self.near * math.tan(math.radians(self.vfov) / 2)
        right = top * self.w / self.h
        self.band_proj = pb.computeProjectionMatrix(-right, right, top * (1 - 2 * (self.r0 + self.band) / self.h),
                                                    top * (1 - 2 * self.r0 / self.h), self.near, self.far)
        self.fy = (self.h / 2) / math.tan(math.radians(self.vfov) / 2)
        # the frustum's pixels are square (its width is top * w / h): the configured hfov (58 deg)
        # is 0.18 deg wider than what is rendered (57.8); a focal length from it put the edge
        # columns' rays 1.5 mrad off (4.5 mm on a wall 3 m away), docs/mapping.md "Eighth round"
        self.fx = self.fy
        self.increment = self.hfov / (self.w - 1)

    def render_image(self, cam_pos, cam_orn, width: int, height: int, vfov_deg: float) -> np.ndarray:
        """The same camera at another size / vertical field of view (the fake NAOqi robot's
        ALVideoDevice renders QVGA at the sensor generation's field of view)."""
        proj = pb.computeProjectionMatrixFOV(float(vfov_deg), width / height, self.near, self.far)
        return render_depth(self.client, cam_pos, cam_orn, int(width), int(height), proj, self.near, self.far)

    def scan(self, cam_pos, cam_orn, base_x: float, base_y: float, base_theta: float,
             stamp: float) -> Scan:
        r0 = self.r0
        band = render_depth(self.client, cam_pos, cam_orn, self.w, self.band, self.band_proj, self.near, self.far)
        u = np.arange(self.w)
        # TinyRenderer samples a pixel at its corner, not its centre, and its rows come flipped:
        # column u looks along (u - w/2), row v along (v + 1 - h/2) (measured: these put the
        # returns on the walls within 0.01 mm; the pixel centres put them up to 10 mm off)
        x_img = (u - self.w / 2) / self.fx                 # right of the optical axis, per metre of z
        v = np.arange(r0, r0 + self.band)
        y_img = ((v + 1 - self.h / 2) / self.fy)[:, None]  # below the axis, per metre of z
        valid = (band < self.far * 0.999)
        ray_len = band * np.sqrt(1 + x_img[None, :] ** 2 + y_img ** 2)
        band = np.where(valid & (ray_len >= self.range_min), band, np.inf)
        col = np.argmin(band, axis=0)
        zc = band[col, u]
        finite = np.isfinite(zc)
        zc0 = np.where(finite, zc, 0.0)
        # camera-link frame (x = optical axis, y left, z up) -> world, then onto the floor plane
        rot = np.array(pb.getMatrixFromQuaternion(cam_orn)).reshape(3, 3)
        local = np.stack([zc0, -x_img * zc0, -y_img[col, 0] * zc0])
        world = np.asarray(cam_pos)[:, None] + rot @ local
        px, py = world[0], world[1]
        fwd = rot[:2, 0] / max(float(np.linalg.norm(rot[:2, 0])), 1e-9)
        c, s = math.cos(base_theta), math.sin(base_theta)
        dx, dy = px - base_x, py - base_y
        rx, ry = c * dx + s * dy, -s * dx + c * dy
        rng = np.hypot(rx, ry)
        ang = np.arctan2(ry, rx)
        # uniform bins centred on the camera's heading in the robot frame
        cam_yaw = math.atan2(fwd[1], fwd[0]) - base_theta
        cam_yaw = math.atan2(math.sin(cam_yaw), math.cos(cam_yaw))
        amin = cam_yaw - self.hfov / 2
        # a column that saw nothing looks along its camera ray (far away, so seen from the base
        # centre at the same angle); a bin no column falls into was not observed at all: NaN,
        # as between the lasers' sectors, not inf ("nothing within range"). The camera sits ahead
        # of the base centre, so the outermost bins (seen from the centre) get no column.
        ray = rot[:2, :] @ np.stack([np.ones(self.w), -x_img, -y_img[col, 0]])
        ray_ang = np.arctan2(ray[1], ray[0]) - base_theta
        ang = np.where(finite, ang, ray_ang)
        rel = np.arctan2(np.sin(ang - amin), np.cos(ang - amin))
        idx = np.round(rel / self.increment).astype(int)
        inside = (idx >= 0) & (idx < self.w)
        ranges = np.full(self.w, np.nan)
        ranges[idx[inside]] = np.inf
        ok = inside & finite & (rng <= self.range_max)
        np.minimum.at(ranges, idx[ok], rng[ok])
        # a bin between two columns on one surface gets the range where its own ray crosses the
        # segment joining them (at its true angle): the nearest column's range at the bin's angle
        # put returns up to half a bin (9.5 mm at 3 m) off the wall, docs/mapping.md
        k, r = _bins_on_segments(rx, ry, ang, finite & (rng <= self.range_max), amin, self.increment, self.w)
        crossed = np.full(self.w, np.inf)
        np.minimum.at(crossed, k, r)
        ranges = np.where(np.isfinite(crossed), crossed, ranges)
        return Scan(amin, amin + self.increment * (self.w - 1), self.increment, self.range_min,
                    self.range_max, ranges.tolist(), stamp, "depth")


MAX_JOIN = 0.1   # m: neighbouring columns farther apart than this are on different surfaces (not joined)


def _bins_on_segments(rx: np.ndarray, ry: np.ndarray, ang: np.ndarray, ok: np.ndarray, amin: float,
                      inc: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(bin, range) for every bin centre ray that crosses a segment between neighbouring
    columns' points (robot frame) both valid and closer than MAX_JOIN: the wall between them."""
    d = np.stack([rx[1:] - rx[:-1], ry[1:] - ry[:-1]], axis=1)
    seg = ok[1:] & ok[:-1] & (np.hypot(d[:, 0], d[:, 1]) < MAX_JOIN)
    a0 = np.arctan2(np.sin(ang[:-1] - amin), np.cos(ang[:-1] - amin)) / inc
    a1 = np.arctan2(np.sin(ang[1:] - amin), np.cos(ang[1:] - amin)) / inc
    lo, hi = np.ceil(np.minimum(a0, a1)).astype(int), np.floor(np.maximum(a0, a1)).astype(int)
    count = np.where(seg, np.maximum(hi - lo + 1, 0), 0)
    j = np.repeat(np.arange(len(count)), count)
    k = lo[j] + np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
    phi = amin + k * inc
    ux, uy = np.cos(phi), np.sin(phi)
    px, py, dx, dy = rx[:-1][j], ry[:-1][j], d[j, 0], d[j, 1]
    den = ux * dy - uy * dx
    good = (np.abs(den) > 1e-12) & (k >= 0) & (k < n)
    r = np.where(good, (px * dy - py * dx) / np.where(good, den, 1.0), np.inf)
    good &= r > 0
    return k[good], r[good]


def render_depth(client: int, cam_pos, cam_orn, w: int, h: int, proj, near: float, far: float) -> np.ndarray:
    """Metric z-depth image (h, w) from pybullet's z-buffer, seen from the camera pose
    (x = optical axis); `far` where nothing was hit."""
    rot = np.array(pb.getMatrixFromQuaternion(cam_orn)).reshape(3, 3)
    fwd, up = rot[:, 0], rot[:, 2]
    target = np.asarray(cam_pos) + fwd
    view = pb.computeViewMatrix(list(cam_pos), target.tolist(), up.tolist())
    _, _, _, depth, _ = pb.getCameraImage(w, h, view, proj, renderer=pb.ER_TINY_RENDERER,
                                          flags=pb.ER_NO_SEGMENTATION_MASK, physicsClientId=client)
    d = np.asarray(depth, dtype=np.float64).reshape(h, w)
    return far * near / (far - (far - near) * d)


def cast_robot_rays(client: int, pose, starts, ends, height: float) -> list[float | None]:
    """Rays given in the robot frame (x, y pairs at `height` above the floor) cast from the base
    pose (x, y, theta): the distance to the first hit along each, None where nothing was hit."""
    x, y, th = (float(v) for v in pose)
    c, s = math.cos(th), math.sin(th)
    frm = [[x + c * a - s * b, y + s * a + c * b, height] for a, b in starts]
    to = [[x + c * a - s * b, y + s * a + c * b, height] for a, b in ends]
    hits = pb.rayTestBatch(frm, to, physicsClientId=client)
    out: list[float | None] = []
    for (a0, b0), (a1, b1), h in zip(starts, ends, hits):
        out.append(h[2] * math.hypot(a1 - a0, b1 - b0) if h[0] >= 0 else None)
    return out
