"""Safety and power of a real Pepper: what stops it, and what it refuses to do.

Read every `condition_period` robot seconds by a watcher thread (and on demand), from:
- ALMotion: `robotIsWakeUp()` (resting / stiffness lost), `getExternalCollisionProtectionEnabled("Move")`;
- ALBattery `getBatteryCharge()` (percent), else ALMemory `Device/SubDeviceList/Battery/Charge/Sensor/Value`;
- ALMemory keys that NAOqi's events leave behind: `BatteryChargingFlagChanged`,
  `ALBattery/ConnectedToChargingStation` (docked), and the charging hatch
  `Device/SubDeviceList/Platform/ILS/Sensor/Value`; unknown keys (NAOqi raises) count as "not reported";
- events, for speed: `ALMotion/MoveFailed` `[cause, status, [x, y, z] in FRAME_WORLD]` and `robotHasFallen`.

When the robot becomes unable to move (fallen, hatch open, docked, resting) the watcher sends
`stopMove` and the running goal ends with that sentence; every later motion command raises
`RobotNotReady` with it until it clears (docked: `leave_station()` = ALRecharge.leaveStation).
External collision protection is switched on at connect unless the operator asked otherwise,
and /health says so whenever it is off.
"""
from __future__ import annotations

import dataclasses
import logging
import threading
from typing import Any

from server.backends.base import BackendUnavailable, Pose2D, RobotCondition, RobotNotReady, compose, inverse
from server.backends.naoqi.util import BackgroundLoop

log = logging.getLogger("server.backends.naoqi")

BATTERY_KEY = "Device/SubDeviceList/Battery/Charge/Sensor/Value"   # 0..1
CHARGING_KEY = "BatteryChargingFlagChanged"
DOCKED_KEY = "ALBattery/ConnectedToChargingStation"
FALLEN_KEY = "robotHasFallen"
HATCH_KEY = "Device/SubDeviceList/Platform/ILS/Sensor/Value"         # 1: the charging hatch is open
MOVE_FAILED = "ALMotion/MoveFailed"


def move_failed_sentence(value: Any, odom: Pose2D | None = None) -> str:
    """ALMotion/MoveFailed = [cause, status, obstacle position] -> why NAOqi refused/stopped a move.
    NAOqi 2.5 documents status 0 = move not started, 1 = started but stopped, and the obstacle's
    Position3D in FRAME_WORLD (the odometry frame): with the odometry `odom` of the moment it is
    told in the robot's frame, which is what an operator can picture."""
    if isinstance(value, (list, tuple)) and value:
        cause = str(value[0])
        status = value[1] if len(value) > 1 else None
        where = value[2] if len(value) > 2 else None
    else:
        cause, status, where = str(value), None, None
    started = "refused the move" if status == 0 else "stopped the move"
    text = f"NAOqi {started} ({cause}"
    if cause == "Safety":
        text += ": collision protection or an obstacle"
    if isinstance(where, (list, tuple)) and len(where) >= 2:
        point = Pose2D(float(where[0]), float(where[1]), 0.0)
        if odom is not None:
            point = compose(inverse(odom), point)
            text += f", obstacle at x={point.x:.2f}, y={point.y:.2f} in the robot's frame"
        else:
            text += f", obstacle at x={point.x:.2f}, y={point.y:.2f} in NAOqi's world frame"
    return text + ")"


class SafetyPart:
    _lock: threading.RLock
    _odom_history: Any   # MotionPart's recent odometry readings: (local time, Pose2D)

    def _init_safety(self, collision_protection: bool, low_battery_percent: float,
                     condition_period: float) -> None:
        if not 0 <= float(low_battery_percent) <= 100:
            raise ValueError(f"low_battery_percent must be within 0..100, got {low_battery_percent!r}")
        self._want_protection = bool(collision_protection)
        self._low_battery = float(low_battery_percent)
        self._condition_period = float(condition_period)
        self._condition = RobotCondition()
        self._safety_event: tuple[str, float] | None = None   # (sentence, robot time)
        self._pending_stop: str | None = None                 # a MoveFailed with no moveTo running
        self._fallen = self._rested_since_fall = False        # a robotHasFallen event, see _on_fallen
        self._watcher = BackgroundLoop("naoqi-condition", self._watch_once,
                                       lambda: self._condition_period / self._time_scale)

    # --- connect / events -------------------------------------------------------------
    def _connect_safety(self, services: dict[str, Any]) -> list[Any]:
        motion = services["ALMotion"]
        try:
            on = bool(self._remote(motion, "getExternalCollisionProtectionEnabled", "Move"))
            if on != self._want_protection:
                self._remote(motion, "setExternalCollisionProtectionEnabled", "Move", self._want_protection)
            if not self._want_protection:
                log.warning("external collision protection of the base is OFF on the robot at %s (asked for "
                            "with collision_protection=False): it will drive into people", self.robot_url)
        except (BackendUnavailable, RuntimeError, AttributeError) as exc:
            log.warning("cannot read or set the robot's collision protection: %s", exc)
        memory = services.get("ALMemory")
        return [s for s in (self._subscribe(memory, MOVE_FAILED, self._on_move_failed),
                            self._subscribe(memory, FALLEN_KEY, self._on_fallen)) if s is not None]

    def _on_move_failed(self, value: Any) -> None:
        recent = self._odom_history[-1] if self._odom_history else None   # no remote call in a qi callback
        fresh = recent is not None and self.time() - recent[0] < 0.5
        sentence = move_failed_sentence(value, recent[1] if fresh else None)
        with self._lock:
            self._record_event(sentence)
            moving_to = self._move_future is not None and not self._move_future.done()
            self._stop_reason = sentence
            self._sent_move = None   # NAOqi stopped the base: the next `move` is sent whatever it is
            if not moving_to:   # a velocity move (the navigator's): its next command ends the goal
                self._pending_stop = sentence
        log.warning("%s", sentence)

    def _on_fallen(self, value: Any) -> None:
        """NAOqi raises robotHasFallen "always True" when the fall manager has finished (2.5's
        reflexes-fall-manager-api) and never resets the key, so the key says "fell once since
        boot": the fall is taken from the event, and ends when the robot, at rest since, is
        awake again (stood up and woken by hand), or with a new backend (a server restart)."""
        with self._lock:
            self._fallen, self._rested_since_fall = bool(value), False
            if value:
                self._record_event("the robot has fallen")
        self._start_refresh()

    def _record_event(self, sentence: str) -> None:
        """Into the reported condition at once: a goal the event ends must not be seen ended
        while /robot still shows the previous poll's condition (caller holds the lock)."""
        self._safety_event = (sentence, self.time())
        self._condition = dataclasses.replace(self._condition, safety_event=sentence,
                                              safety_event_t=self._safety_event[1])

    def _start_refresh(self) -> None:
        threading.Thread(target=self._refresh_quietly, daemon=True, name="naoqi-condition-now").start()

    # --- the watcher -----------------------------------------------------------------
    def _start_watcher(self) -> None:
        self._watcher.start()

    def _stop_watcher(self) -> None:
        self._watcher.stop()

    def _watch_once(self) -> None:
        self._refresh_quietly()

    def _refresh_quietly(self) -> None:
        try:
            if self.health().status == "ok":
                self.refresh_condition()
        except BackendUnavailable:
            pass   # the link's own loss detection reports it
        except Exception:  # the watcher must outlive a bad answer from the robot
            log.exception("reading the robot's condition failed")

    def _read_keys(self, keys: list[str]) -> dict[str, Any]:
        """ALMemory values, one call each in parallel: NAOqi raises for a key never set."""
        futures = {k: self._future("ALMemory", "getData", k) for k in keys} if self._has("ALMemory") else {}
        out: dict[str, Any] = {}
        for k, f in futures.items():
            try:
                out[k] = f.value(int(self._call_timeout * 1000))
            except BackendUnavailable:
                out[k] = None
        return out

    def refresh_condition(self) -> RobotCondition:
        keys = self._read_keys([BATTERY_KEY, CHARGING_KEY, DOCKED_KEY, HATCH_KEY])
        battery = None
        if self._has("ALBattery"):
            battery = float(self._call("ALBattery", "getBatteryCharge"))
        elif keys.get(BATTERY_KEY) is not None:
            battery = 100.0 * float(keys[BATTERY_KEY])
        awake = bool(self._call("ALMotion", "robotIsWakeUp"))
        try:
            protection = bool(self._call("ALMotion", "getExternalCollisionProtectionEnabled", "Move"))
        except BackendUnavailable:
            protection = None
        life = self.autonomous_life_state()
        hatch, docked = bool(keys.get(HATCH_KEY)), bool(keys.get(DOCKED_KEY))
        with self._lock:   # see _on_fallen: the key stays True for good after a fall
            if self._fallen and not awake:
                self._rested_since_fall = True
            elif self._fallen and self._rested_since_fall:
                self._fallen = False
            fallen = self._fallen
        blocked = None
        if fallen:
            blocked = "the robot has fallen: stand it up by hand, then restart the server"
        elif hatch:
            blocked = "the charging hatch is open: close it (NAOqi refuses to move the base while it is open)"
        elif docked:
            blocked = "the robot is docked on its charging station: leave it first (POST /robot/leave_station)"
        elif not awake:
            blocked = "the robot is resting (its motors are not stiff): wake it up (ALMotion.wakeUp)"
        with self._lock:
            event = self._safety_event
            previous = self._condition.blocked
            self._condition = RobotCondition(
                battery_percent=battery, charging=None if keys.get(CHARGING_KEY) is None else bool(keys[CHARGING_KEY]),
                low_battery=battery is not None and battery < self._low_battery, docked=docked, hatch_open=hatch,
                fallen=fallen, awake=awake, collision_protection=protection, autonomous_life=life,
                safety_event=event[0] if event else None, safety_event_t=event[1] if event else None,
                blocked=blocked)
            condition = self._condition
        if blocked and blocked != previous:
            log.warning("the robot cannot move: %s", blocked)
            self._cancel_move_to(blocked)
            self._set_stop_reason(blocked)
            self._forget_sent_move()
            self._call("ALMotion", "stopMove")
        return condition

    def robot_condition(self) -> RobotCondition | None:
        with self._lock:
            return self._condition

    def _check_can_move(self, velocity_goal: bool = False) -> None:
        """Before a motion command: refuse with the reason instead of a silent no-op on the robot.
        A MoveFailed that stopped a velocity move ends the goal that drove it (`move`, the
        navigator's command) once; a new moveTo or teleop command starts afresh."""
        with self._lock:
            blocked, pending, self._pending_stop = self._condition.blocked, self._pending_stop, None
        if blocked:
            raise RobotNotReady(blocked)
        if pending and velocity_goal:
            raise RobotNotReady(pending)

    def leave_station(self) -> None:
        """ALRecharge.leaveStation: drives off the charging station (the robot moves!)."""
        self._call("ALRecharge", "leaveStation", timeout=60.0)
        self.refresh_condition()
