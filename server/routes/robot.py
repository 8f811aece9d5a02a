"""GET /robot (pose, velocity, head, LEDs, mode) and GET /robot/scan — read from the backend
on every request, so what a client sees is what the robot reports."""
from __future__ import annotations

import math

from flask import Blueprint

from server.errors import ApiError
from server.routes import PREFIX, answer, runtime
from server.schemas import RobotResponse, ScanResponse

bp = Blueprint("robot", __name__, url_prefix=PREFIX)
MOVING_EPS = 1e-3


def _pose(p) -> dict[str, float]:
    return {"x": p.x, "y": p.y, "theta": p.theta}


@bp.get("/robot")
def get_robot():
    rt = runtime()
    b = rt.backend
    # the map-frame pose is the navigator's localised one (odometry corrected by the scan matcher)
    pose = rt.navigator.get_pose() if rt.navigator is not None else b.get_robot_position()
    vel = b.get_robot_velocity()
    yaw, pitch = b.get_angles(["HeadYaw", "HeadPitch"])
    goal = rt.motion.active_goal()
    payload = {
        "pose": _pose(pose), "velocity": {"vx": vel.vx, "vy": vel.vy, "wz": vel.wz},
        "head": {"yaw": yaw, "pitch": pitch}, "leds": {"rgb": list(b.get_rgb("FaceLeds"))},
        "mode": rt.motion.mode,
        "moving": max(abs(vel.vx), abs(vel.vy), abs(vel.wz)) > MOVING_EPS,
        "goal_id": goal.id if goal is not None else None,
    }
    true_pose = b.get_true_position()
    if true_pose is not None:
        payload["true_pose"] = _pose(true_pose)
    if rt.navigator is not None:
        payload["odom_pose"] = _pose(b.get_robot_position())
    return answer(RobotResponse, payload)


@bp.get("/robot/scan")
def get_scan():
    rt = runtime()
    if rt.config.scan_source == "depth":
        scan = rt.backend.get_depth_scan()
    else:
        scan = rt.backend.get_scan()
    if scan is None:
        raise ApiError(404, "no_scan", f"This robot has no {rt.config.scan_source} scan.")
    ranges = [r if isinstance(r, (int, float)) and math.isfinite(r) else None for r in scan.ranges]
    return answer(ScanResponse, {
        "angle_min": scan.angle_min, "angle_max": scan.angle_max, "angle_increment": scan.angle_increment,
        "range_min": scan.range_min, "range_max": scan.range_max, "ranges": ranges,
        "stamp": scan.stamp, "source": scan.source})
