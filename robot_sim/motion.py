"""Base kinematics with NAOqi's limits: acceleration-limited velocity tracking and the
moveTo controller (straight line, trapezoidal profile). Pure math: no pybullet here, so the
same code is testable alone and deterministic."""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class MoveLimits:
    """Absolute limits, like base.MoveConfig (the sim keeps its own copy: no server import)."""

    max_vel_xy: float = 0.35
    max_vel_theta: float = 1.0
    max_acc_xy: float = 0.3
    max_acc_theta: float = 0.75


def wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


def approach(current: float, target: float, max_delta: float) -> float:
    if target > current:
        return min(target, current + max_delta)
    return max(target, current - max_delta)


def limit_xy(vx: float, vy: float, vmax: float) -> tuple[float, float]:
    n = math.hypot(vx, vy)
    if n > vmax > 0:
        return vx * vmax / n, vy * vmax / n
    return (vx, vy) if vmax > 0 else (0.0, 0.0)


def step_velocity(v: tuple[float, float, float], target: tuple[float, float, float],
                  acc_xy: float, acc_theta: float, dt: float) -> tuple[float, float, float]:
    """Move the velocity toward `target` within the accelerations: the xy change is limited as a
    vector (so the direction of travel stays straight), the yaw rate on its own."""
    dvx, dvy = target[0] - v[0], target[1] - v[1]
    n = math.hypot(dvx, dvy)
    lim = acc_xy * dt
    if n > lim:
        dvx, dvy = dvx * lim / n, dvy * lim / n
    return v[0] + dvx, v[1] + dvy, approach(v[2], target[2], acc_theta * dt)


@dataclass
class MoveToGoal:
    """A relative moveTo turned into an absolute target in the odometry frame."""

    x: float
    y: float
    theta: float
    tol_xy: float
    tol_theta: float

    def command(self, pose: tuple[float, float, float], v: tuple[float, float, float],
                lim: MoveLimits, dt: float) -> tuple[tuple[float, float, float], bool]:
        """The velocity (robot frame) to command this step and whether the goal is reached.
        Speeds obey v <= sqrt(2 a d) so the robot brakes at max_acc and lands on the target;
        translation and rotation are scaled to finish together (NAOqi's moveTo does both)."""
        px, py, pth = pose
        ex, ey = self.x - px, self.y - py
        d = math.hypot(ex, ey)
        eth = wrap(self.theta - pth)
        if d <= self.tol_xy and abs(eth) <= self.tol_theta:
            return (0.0, 0.0, 0.0), True
        vxy = min(lim.max_vel_xy, math.sqrt(2 * lim.max_acc_xy * d), d / dt)
        wz = min(lim.max_vel_theta, math.sqrt(2 * lim.max_acc_theta * abs(eth)), abs(eth) / dt)
        # synchronise: the slower of the two sets the pace of the other (straight line, smooth turn)
        t_xy = d / max(vxy, 1e-9) if d > self.tol_xy else 0.0
        t_th = abs(eth) / max(wz, 1e-9) if abs(eth) > self.tol_theta else 0.0
        t = max(t_xy, t_th, dt)
        if t_th > t_xy and d > 0:
            vxy = min(vxy, d / t)
        elif t_xy > t_th and abs(eth) > 0:
            wz = min(wz, abs(eth) / t)
        if d > 0:
            c, s = math.cos(pth), math.sin(pth)
            ux, uy = ex / d, ey / d
            wx, wy = vxy * ux, vxy * uy
            cmd_x, cmd_y = c * wx + s * wy, -s * wx + c * wy
        else:
            cmd_x = cmd_y = 0.0
        return (cmd_x, cmd_y, math.copysign(wz, eth)), False
