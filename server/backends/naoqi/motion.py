"""ALMotion for the naoqi backend: base velocity and moveTo, stop, the move config, odometry in
the map frame, head joints.

moveTo is left running as a `qi.Future`, so stop and teleop are never queued behind it.
ALMotion's odometry frame starts wherever NAOqi booted, so positions are composed with the
map-frame `start` pose captured at the first connection (map = start * odom0^-1 * odom).
Every motion command first asks the power/safety part whether the robot may move now
(`_check_can_move`): a docked or fallen Pepper ignores it silently otherwise.
"""
from __future__ import annotations

import math
import threading
from collections import deque
from typing import Any

from server.backends.base import BackendUnavailable, MoveConfig, Pose2D, Velocity2D, compose, inverse
from server.backends.naoqi.util import Waitable, clip, clip_joint, finite

WAKE_UP_TIMEOUT = 30.0  # s: ALMotion.wakeUp stiffens the joints and stands Pepper up
STOP_WAIT_S = 1.0       # wall s a stop waits for the robot's answer (a silent Wi-Fi: the API says so at once)
SAME_VELOCITY = (0.005, 0.01)   # m/s, rad/s: a `move` this close to the one the robot runs is not sent again...
RESEND_AFTER_S = 0.5            # ...unless that one is older than this (robot s): what the robot runs is re-said


class MotionPart:
    """Mixed into NaoqiBackend; uses NaoqiLink's `_call`, `_future`, `_lock`."""

    _lock: threading.RLock
    _start_pose: Pose2D

    def _init_motion(self) -> None:
        self._odom_to_map: Pose2D | None = None
        self._config = MoveConfig()
        self._move_future: Waitable | None = None
        self._move_target: Pose2D | None = None
        self._stop_reason: str | None = None
        self._odom_history: deque[tuple[float, Pose2D]] = deque(maxlen=64)
        self._sent_move: tuple[list[float], float] | None = None   # the `move` the robot runs, local time sent

    def _connect_motion(self, motion: Any, wake_up: bool) -> None:
        """While connecting: wake a resting Pepper (it silently ignores base commands) and fix
        the odometry-to-map transform once (the odometry frame survives reconnects)."""
        if wake_up and not self._remote(motion, "robotIsWakeUp"):
            self._remote(motion, "wakeUp", timeout=WAKE_UP_TIMEOUT)
        x, y, th = self._remote(motion, "getRobotPosition", True)
        odom = Pose2D(float(x), float(y), float(th))
        with self._lock:
            if self._odom_to_map is None:
                self._odom_to_map = compose(self._start_pose, inverse(odom))

    def _forget_move(self) -> None:
        self._move_future = None
        self._sent_move = None

    def _config_list(self) -> list[list[Any]]:
        c = self._config
        return [["MaxVelXY", float(c.max_vel_xy)], ["MaxVelTheta", float(c.max_vel_theta)],
                ["MaxAccXY", float(c.max_acc_xy)], ["MaxAccTheta", float(c.max_acc_theta)]]

    def move_toward(self, vx: float, vy: float, wz: float) -> None:
        args = [max(-1.0, min(1.0, finite(v, n))) for v, n in ((vx, "vx"), (vy, "vy"), (wz, "wz"))]
        if any(args):
            self._check_can_move()
        self._cancel_move_to("replaced by a velocity command")
        self._forget_sent_move()
        self._call("ALMotion", "moveToward", *args, self._config_list())

    def move(self, vx: float, vy: float, wz: float) -> None:
        """ALMotion.move, sent only when it differs from the velocity the robot runs (NAOqi holds
        a `move` until the next one): the navigator repeats its command every cycle, and over
        Wi-Fi each is a 20-30 ms round trip (issue 15). Re-sent every RESEND_AFTER_S all the same;
        any other motion call, a MoveFailed and a reconnect forget what the robot runs."""
        c = self._config
        args = [clip(finite(vx, "vx"), c.max_vel_xy), clip(finite(vy, "vy"), c.max_vel_xy),
                clip(finite(wz, "wz"), c.max_vel_theta)]
        if any(args):
            self._check_can_move(velocity_goal=True)
        now = self.time()
        with self._lock:
            sent = self._sent_move
        if sent is not None and now - sent[1] < RESEND_AFTER_S and _same_velocity(sent[0], args) \
                and self._move_future is None:
            return
        self._cancel_move_to("replaced by a velocity command")
        self._forget_sent_move()
        self._call("ALMotion", "move", *args, self._config_list())
        with self._lock:
            self._sent_move = (args, now)

    def _forget_sent_move(self) -> None:
        with self._lock:
            self._sent_move = None

    def move_to(self, x: float, y: float, theta: float) -> None:
        target = Pose2D(finite(x, "x"), finite(y, "y"), finite(theta, "theta"))
        self._check_can_move()
        self._forget_sent_move()
        future = self._future("ALMotion", "moveTo", target.x, target.y, target.theta, self._config_list())
        with self._lock:
            self._move_future, self._move_target, self._stop_reason = future, target, None
        future.add_callback(self._on_move_to_done)

    def _on_move_to_done(self, future: Waitable) -> None:
        reached, error = future.outcome()
        with self._lock:
            if future is not self._move_future:
                return
            if error:
                self._stop_reason = f"moveTo failed on the robot: {error}"
            elif reached is False and self._stop_reason is None:  # NAOqi versions without MoveFailed
                self._stop_reason = ("the robot stopped before reaching the moveTo target "
                                     "(NAOqi collision protection or a stop)")

    def _cancel_move_to(self, reason: str) -> None:
        with self._lock:
            future, self._move_future = self._move_future, None
            if future is not None and not future.done():
                self._stop_reason = reason

    def _set_stop_reason(self, reason: str) -> None:
        with self._lock:
            self._stop_reason = reason

    def move_is_active(self) -> bool:
        with self._lock:
            future = self._move_future
        if future is not None and not future.done():
            return True
        if future is not None and future.outcome()[0] is False:
            with self._lock:
                self._move_future = None   # read the robot's condition once: a moveTo that ended
            self._refresh_quietly()        # short because it docked / fell has that as its reason
        return bool(self._call("ALMotion", "moveIsActive"))

    def stop_move(self) -> None:
        """At once: answered within STOP_WAIT_S; unconfirmed, it says so and is sent again on reconnect."""
        self._cancel_move_to("stopped on request")
        self._forget_sent_move()
        try:
            self._call("ALMotion", "stopMove", timeout=min(STOP_WAIT_S, self._call_timeout))
        except BackendUnavailable as exc:
            raise self._stop_not_confirmed(exc) from None

    def kill_move(self) -> None:
        """Emergency stop (ALMotion.killMove): no deceleration."""
        self._cancel_move_to("killed on request")
        self._forget_sent_move()
        self._call("ALMotion", "killMove")

    def set_move_config(self, config: MoveConfig) -> None:
        for name in ("max_vel_xy", "max_vel_theta", "max_acc_xy", "max_acc_theta"):
            if finite(getattr(config, name), name) <= 0:
                raise ValueError(f"{name} must be positive")
        with self._lock:
            self._config = config
            self._sent_move = None   # sent with every command: the new limits go out with the next

    def get_move_config(self) -> MoveConfig:
        with self._lock:
            return self._config

    def get_robot_position(self, use_sensors: bool = True) -> Pose2D:
        odom = self._read_odometry_raw(bool(use_sensors))
        with self._lock:
            offset = self._odom_to_map or Pose2D()
        return compose(offset, odom)

    def _read_odometry_raw(self, use_sensors: bool = True) -> Pose2D:
        """ALMotion's odometry frame; every reading is kept a moment (the depth camera's frames
        are re-expressed at the present pose with it)."""
        before = self.time()
        x, y, th = self._call("ALMotion", "getRobotPosition", use_sensors)
        # the robot read it within the call: stamped at its midpoint, not at its end (at x4
        # under load the end was 5-20 robot ms late, a turn's degree at 1 rad/s); readings of
        # other threads stay in time order
        t, odom = 0.5 * (before + self.time()), Pose2D(float(x), float(y), float(th))
        with self._lock:
            if not self._odom_history or t >= self._odom_history[-1][0]:
                self._odom_history.append((t, odom))
        return odom

    def _odometry_at(self, t: float) -> Pose2D | None:
        """Raw odometry at local time t, interpolated between the readings around it."""
        hist = list(self._odom_history)
        if not hist:
            return None
        if t <= hist[0][0]:
            return hist[0][1]
        for (t0, p0), (t1, p1) in zip(hist, hist[1:]):
            if t0 <= t <= t1:
                f = (t - t0) / (t1 - t0) if t1 > t0 else 1.0
                dth = (p1.theta - p0.theta + math.pi) % (2 * math.pi) - math.pi
                return Pose2D(p0.x + f * (p1.x - p0.x), p0.y + f * (p1.y - p0.y), p0.theta + f * dth)
        return hist[-1][1]

    def get_robot_velocity(self) -> Velocity2D:
        vx, vy, wz = self._call("ALMotion", "getRobotVelocity")
        return Velocity2D(float(vx), float(vy), float(wz))

    def last_stop_reason(self) -> str | None:
        with self._lock:
            return self._stop_reason

    # --- head -----------------------------------------------------------------------
    def set_angles(self, names: list[str], angles: list[float], speed_fraction: float = 0.2) -> None:
        names, angles = [str(n) for n in names], [finite(a, "angle") for a in angles]
        if len(names) != len(angles):
            raise ValueError("set_angles needs one angle per joint name")
        angles = [clip_joint(n, a) for n, a in zip(names, angles)]
        speed = min(1.0, max(0.01, finite(speed_fraction, "speed_fraction")))
        self._call("ALMotion", "setAngles", names, angles, speed)

    def get_angles(self, names: list[str]) -> list[float]:
        return [float(a) for a in self._call("ALMotion", "getAngles", [str(n) for n in names], True)]


def _same_velocity(a: list[float], b: list[float]) -> bool:
    tol_xy, tol_w = SAME_VELOCITY
    return abs(a[0] - b[0]) < tol_xy and abs(a[1] - b[1]) < tol_xy and abs(a[2] - b[2]) < tol_w
