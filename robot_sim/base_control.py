"""The omnidirectional base: velocity commands within NAOqi's limits, moveTo, stopMove,
external collision protection (checked in pybullet) and odometry with optional noise.

Kinematic: each step the velocity approaches the command within max_acc_*, the candidate
pose is integrated, checked against the obstacles with getClosestPoints, and only then the
body is moved (resetBasePositionAndOrientation). A step that would bring the base closer than
`security_distance` to an obstacle is refused, so the base never enters a wall; motion that
keeps or grows the clearance (turning, backing off, sliding along) stays allowed.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pybullet as pb

from .motion import MoveLimits, MoveToGoal, limit_xy, step_velocity, wrap

if TYPE_CHECKING:
    from .sim import PepperSim


def _finite(name: str, *vals: float) -> None:
    for v in vals:
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
            raise ValueError(f"{name}: values must be finite numbers, got {vals!r}")


_SECTORS = ("front", "front-left", "left", "back-left", "back", "back-right", "right", "front-right")


def _sector(bearing: float) -> str:
    """Eight 45-degree sectors, "front" centred on x."""
    return _SECTORS[int(round(math.degrees(wrap(bearing)) / 45.0)) % 8]


class BaseControl:
    SLIDE_AWAY = 0.003  # m/s pushed away from an obstacle while sliding along it

    def __init__(self, sim: "PepperSim", start, base_cfg: dict, move_cfg: dict,
                 odom_noise: dict | None, seed: int):
        self.sim = sim
        self.cfg = base_cfg
        self.hard = MoveLimits(float(base_cfg["max_vel_xy_limit"]), float(base_cfg["max_vel_theta_limit"]),
                               float(base_cfg["max_acc_xy"]) * 4, float(base_cfg["max_acc_theta"]) * 4)
        self.limits = MoveLimits(float(base_cfg["max_vel_xy"]), float(base_cfg["max_vel_theta"]),
                                 float(base_cfg["max_acc_xy"]), float(base_cfg["max_acc_theta"]))
        self.radius = float(base_cfg["radius"])
        self.security = float(base_cfg["security_distance"])
        self.tol = (float(move_cfg["tolerance_xy"]), float(move_cfg["tolerance_theta"]))
        self.true_pose = tuple(float(v) for v in start)
        self.odom_pose = self.true_pose
        self.velocity = (0.0, 0.0, 0.0)
        self.cmd = (0.0, 0.0, 0.0)
        self.goal: MoveToGoal | None = None
        self.emergency = False
        self.blocked = False
        self.last_stop_reason: str | None = None
        self.protection_stops = 0
        self.penetrations = 0
        noise = dict(odom_noise or {})
        unknown = set(noise) - {"xy", "theta"}
        if unknown:
            raise ValueError(f"odom_noise: unknown keys {sorted(unknown)} (use 'xy' and 'theta')")
        self.noise_xy = float(noise.get("xy", 0.0))
        self.noise_theta = float(noise.get("theta", 0.0))
        if not (0 <= self.noise_xy <= 1 and 0 <= self.noise_theta <= 1):
            raise ValueError("odom_noise values must be in [0, 1]")
        self.rng = np.random.default_rng(seed)

    # -- commands ------------------------------------------------------------------------------
    def set_limits(self, lim: MoveLimits) -> None:
        _finite("move config", lim.max_vel_xy, lim.max_vel_theta, lim.max_acc_xy, lim.max_acc_theta)
        if min(lim.max_vel_xy, lim.max_vel_theta, lim.max_acc_xy, lim.max_acc_theta) <= 0:
            raise ValueError(f"move config values must be > 0, got {lim}")
        h = self.hard
        if lim.max_vel_xy > h.max_vel_xy or lim.max_vel_theta > h.max_vel_theta:
            raise ValueError(f"max_vel_xy <= {h.max_vel_xy} m/s and max_vel_theta <= {h.max_vel_theta} rad/s"
                             f" (Pepper's limits), got {lim.max_vel_xy}, {lim.max_vel_theta}")
        if lim.max_acc_xy > h.max_acc_xy or lim.max_acc_theta > h.max_acc_theta:
            raise ValueError(f"max_acc_xy <= {h.max_acc_xy} and max_acc_theta <= {h.max_acc_theta}")
        self.limits = MoveLimits(float(lim.max_vel_xy), float(lim.max_vel_theta),
                                 float(lim.max_acc_xy), float(lim.max_acc_theta))

    def move_toward(self, fx: float, fy: float, fw: float) -> None:
        _finite("move_toward", fx, fy, fw)
        if max(abs(fx), abs(fy), abs(fw)) > 1.0:
            raise ValueError(f"move_toward fractions must be in [-1, 1], got {(fx, fy, fw)}")
        self.move(fx * self.limits.max_vel_xy, fy * self.limits.max_vel_xy, fw * self.limits.max_vel_theta)

    def move(self, vx: float, vy: float, wz: float) -> None:
        _finite("move", vx, vy, wz)
        vx, vy = limit_xy(vx, vy, self.limits.max_vel_xy)
        wz = max(-self.limits.max_vel_theta, min(self.limits.max_vel_theta, wz))
        self.goal = None
        self.emergency = False
        self.cmd = (vx, vy, wz)

    def move_to(self, x: float, y: float, theta: float) -> None:
        _finite("move_to", x, y, theta)
        if math.hypot(x, y) > 1000:
            raise ValueError("move_to: a relative move of more than 1000 m")
        ox, oy, oth = self.odom_pose
        c, s = math.cos(oth), math.sin(oth)
        self.goal = MoveToGoal(ox + c * x - s * y, oy + s * x + c * y, wrap(oth + theta), *self.tol)
        self.emergency = False
        self.last_stop_reason = None

    def move_is_active(self) -> bool:
        return self.goal is not None

    def stop(self) -> None:
        """stopMove: cancel everything and brake at the emergency deceleration."""
        self.goal = None
        self.cmd = (0.0, 0.0, 0.0)
        self.emergency = True

    def halt(self) -> None:
        """Immediate zero velocity (sim failure / shutdown)."""
        self.goal = None
        self.cmd = (0.0, 0.0, 0.0)
        self.velocity = (0.0, 0.0, 0.0)

    # -- collision checks ---------------------------------------------------------------------
    def clearance(self, query: float = 0.3) -> tuple[float, float | None, int]:
        """Nearest obstacle to the base: (distance or inf, bearing in the robot frame, body)."""
        client, robot = self.sim.client, self.sim.body.id
        x, y, th = self.true_pose
        r = self.radius + query
        obstacles = self.sim.world.obstacle_ids()
        near = pb.getOverlappingObjects([x - r, y - r, -0.1], [x + r, y + r, 2.5], physicsClientId=client) or ()
        best, bearing, who = math.inf, None, -1
        for body in {b for b, _ in near if b in obstacles}:
            for p in pb.getClosestPoints(robot, body, query, linkIndexA=-1, physicsClientId=client):
                if p[8] < best:
                    best, who = p[8], body
                    bx, by = p[6][0] - x, p[6][1] - y
                    bearing = wrap(math.atan2(by, bx) - th)
        return best, bearing, who

    def _try_pose(self, pose, before: float, sliding: bool) -> tuple[bool, float, float | None]:
        """Move there if the clearance stays >= security or does not shrink. Sliding and turning
        (no component toward the obstacle) may lose 0.1 mm of pybullet's shape-rotation jitter,
        but never below half the security distance, so they cannot creep into the wall."""
        self.true_pose = pose
        self.sim.body.set_pose(*pose)
        d, bearing, _ = self.clearance()
        ok = d >= self.security or d >= before - 1e-7 or (
            sliding and d >= before - 1e-4 and d >= self.security / 2)
        return ok, d, bearing

    # -- per step ----------------------------------------------------------------------------
    def step(self, dt: float) -> None:
        lim = self.limits
        done = False
        if self.goal is not None:
            target, done = self.goal.command(self.odom_pose, self.velocity, lim, dt)
            slow = (math.hypot(self.velocity[0], self.velocity[1]) <= lim.max_acc_xy * dt + 1e-9
                    and abs(self.velocity[2]) <= lim.max_acc_theta * dt + 1e-9)
            if done and slow:  # on target and slow enough to stop within one step's acceleration
                self.goal = None
                self.velocity = (0.0, 0.0, 0.0)
                return
        else:
            target = self.cmd
        if self.emergency:
            v = step_velocity(self.velocity, (0.0, 0.0, 0.0), float(self.cfg["emergency_dec_xy"]),
                              float(self.cfg["emergency_dec_theta"]), dt)
            if v == (0.0, 0.0, 0.0):
                self.emergency = False
        else:
            prev = self._carried(dt) if self.goal is not None else self.velocity
            v = step_velocity(prev, target, lim.max_acc_xy, lim.max_acc_theta, dt)
        if v == (0.0, 0.0, 0.0):
            self.velocity = v
            return
        old = self.true_pose
        before, bearing, _ = self.clearance()
        accepted = None
        # full motion, then without the part toward the obstacle, then turning only
        for i, cand in enumerate(self._candidates(v, before, bearing)):
            ok, d, _ = self._try_pose(self._integrate(old, cand, dt), before, sliding=i > 0)
            if ok:
                accepted = (cand, d)
                break
        if accepted is None:
            self.true_pose = old
            self.sim.body.set_pose(*old)
            self._protect(before, v)
            return
        cand, d = accepted
        if cand != v:
            self._protect(before, v, partial=True)
        elif d > self.security + 0.01:
            self.blocked = False  # hysteresis: one blocked episode counts once
        self.velocity = cand
        if d < 0:
            self.penetrations += 1
        self._odometry(old, self.true_pose, cand, dt)

    def _carried(self, dt: float) -> tuple[float, float, float]:
        """Last step's velocity seen from this step's heading: a turning base keeps its
        world-frame velocity (inertia), so moveTo's line stays straight while it turns."""
        vx, vy, wz = self.velocity
        c, s = math.cos(wz * dt), math.sin(wz * dt)
        return c * vx + s * vy, -s * vx + c * vy, wz

    def _candidates(self, v, before: float, bearing: float | None):
        yield v
        if before < self.security + 0.05 and bearing is not None:
            ux, uy = math.cos(bearing), math.sin(bearing)
            toward = v[0] * ux + v[1] * uy
            if toward > 0:  # slide: drop the part toward the obstacle, plus a hair away from it
                away = toward + self.SLIDE_AWAY
                yield (v[0] - away * ux, v[1] - away * uy, v[2])
            yield (0.0, 0.0, v[2])

    @staticmethod
    def _integrate(pose, v, dt):
        x, y, th = pose
        mid = th + v[2] * dt / 2
        c, s = math.cos(mid), math.sin(mid)
        return (x + (c * v[0] - s * v[1]) * dt, y + (s * v[0] + c * v[1]) * dt, wrap(th + v[2] * dt))

    def _protect(self, before: float, v, partial: bool = False) -> None:
        _, bearing, _ = self.clearance()
        if not self.blocked:
            self.protection_stops += 1
        self.blocked = True
        b = bearing if bearing is not None else 0.0
        self.last_stop_reason = (f"collision protection: obstacle {max(before, 0.0):.2f} m away at "
                                 f"{math.degrees(b):+.0f} deg ({_sector(b)}); motion toward it stopped")
        if self.goal is not None:
            self.goal = None
            self.cmd = (0.0, 0.0, 0.0)
        if not partial:
            self.velocity = (0.0, 0.0, 0.0)

    def _odometry(self, old, new, v, dt) -> None:
        """Odometry integrates the same step in the robot frame, with noise if configured:
        per step variance noise_xy^2 * distance (so std ~ noise_xy * sqrt(metres travelled))."""
        if self.noise_xy == 0 and self.noise_theta == 0:
            dx, dy, dth = v[0] * dt, v[1] * dt, v[2] * dt
        else:
            ds = math.hypot(v[0], v[1]) * dt
            sxy = self.noise_xy * math.sqrt(ds)
            sth = self.noise_theta * math.sqrt(abs(v[2]) * dt + ds)
            dx = v[0] * dt + self.rng.normal(0, sxy)
            dy = v[1] * dt + self.rng.normal(0, sxy)
            dth = v[2] * dt + self.rng.normal(0, sth)
        ox, oy, oth = self.odom_pose
        mid = oth + dth / 2
        c, s = math.cos(mid), math.sin(mid)
        self.odom_pose = (ox + c * dx - s * dy, oy + s * dx + c * dy, wrap(oth + dth))
