"""`RobotBackend` over a real Pepper (or any NAOqi-protocol peer) with LibQi's `qi` bindings.

Why it looks the way it does:
- every remote call goes through `_call()`: made with `_async=True` and waited for with a
  bounded timeout, so a hung or vanished robot never blocks a Flask thread, and moveTo is
  left running as a `qi.Future` so stop and teleop are never queued behind it;
- every argument is converted to plain Python floats/lists/strings first (numpy scalars
  break qi's serialisation);
- the session's `disconnected` signal marks the backend unavailable (motion methods raise
  `BackendUnavailable`, the API answers 503) and wakes a reconnect thread with bounded
  exponential backoff;
- ALMotion's odometry frame starts wherever NAOqi booted, so the backend composes it with
  the map-frame `start` pose captured at the first connection (map = start * odom0^-1 * odom).
"""
from __future__ import annotations

import logging
import threading
import time as _time
from typing import Any, Callable

from server.backends.base import (BackendHealth, BackendUnavailable, LaserScan, MoveConfig,
                                  Pose2D, RobotBackend, Velocity2D, compose, inverse)
from server.backends.naoqi_laser import LASER_KEYS, laser_values_to_scan
from server.backends.naoqi_util import (Waitable, clip, clip_joint, close_quietly, explain,
                                        finite)

log = logging.getLogger(__name__)

# pepper's shoulder LEDs are NAOqi's "ChestLeds" group; accept the friendlier names too.
LED_ALIASES = {"ShoulderLeds": "ChestLeds", "ShoulderLEDs": "ChestLeds"}
PITCH_SHIFT_RANGE = (1.0, 4.0)  # ALTextToSpeech pitchShift (0 = off, otherwise 1..4)
MAX_TIMEOUTS = 3               # calls in a row without an answer = the connection is lost
WAKE_UP_TIMEOUT = 30.0          # s: ALMotion.wakeUp stiffens the joints and stands Pepper up


# SimBackend's options: a config built for the sim may carry them; a real robot has no use for them
SIM_OPTIONS = frozenset({"map_yaml", "grid", "odom_noise", "scan_source", "voice", "seed", "dt", "config",
                         "speech_hook"})


def _check_options(extra: dict[str, Any]) -> None:
    """Sim-only options are dropped with a warning naming them; anything else is a typo -> ValueError."""
    unknown = sorted(set(extra) - SIM_OPTIONS)
    if unknown:
        raise ValueError(f"unknown naoqi backend option(s): {', '.join(unknown)}")
    if extra:
        log.warning("the naoqi backend ignores sim-only option(s): %s", ", ".join(sorted(extra)))


class NaoqiBackend(RobotBackend):
    """A Pepper over NAOqi: `NaoqiBackend("tcp://192.168.1.10:9559", start=Pose2D(...))`."""

    name = "naoqi"

    def __init__(self, robot_url: str | None = None, start: Pose2D | None = None,
                 connect_timeout: float = 5.0, call_timeout: float = 2.0,
                 reconnect_backoff: tuple[float, float] = (0.5, 5.0), time_scale: float = 1.0,
                 laser_range: tuple[float, float] = (0.1, 3.0), words_per_second: float = 2.5,
                 wake_up: bool = True, **ignored: Any) -> None:
        if not robot_url:
            raise ValueError("the naoqi backend needs the robot's address: --robot-url tcp://PEPPER_IP:9559")
        _check_options(ignored)
        self.robot_url = robot_url if "://" in robot_url else f"tcp://{robot_url}"
        # any pose with x, y, theta (e.g. FakeRobotProcess.start_pose) is taken as a Pose2D
        self._start_pose = Pose2D(float(start.x), float(start.y), float(start.theta)) if start else Pose2D()
        self._connect_timeout, self._call_timeout = float(connect_timeout), float(call_timeout)
        self._backoff = (float(reconnect_backoff[0]), float(reconnect_backoff[1]))
        self._time_scale = float(time_scale)  # only != 1 against the fake robot run faster
        self._laser_range = (float(laser_range[0]), float(laser_range[1]))
        self._words_per_second = float(words_per_second)
        self._wake_up = bool(wake_up)  # a resting Pepper silently ignores every motion command
        self._lock = threading.RLock()
        self._wake = threading.Condition(self._lock)
        self._session: Any = None
        self._services: dict[str, Any] = {}
        self._status, self._reason = "disconnected", "not started"
        self._odom_to_map: Pose2D | None = None
        self._config = MoveConfig()
        self._move_future: Any = None
        self._move_target: Pose2D | None = None
        self._stop_reason: str | None = None
        self._rgb: dict[str, tuple[float, float, float]] = {}
        self._reconnects, self._generation, self._timeouts = 0, 0, 0
        self._subscribers: list[Any] = []
        self._started = self._closing = False
        self._thread: threading.Thread | None = None

    # --- life cycle -----------------------------------------------------------------
    def start(self) -> None:
        """Connect once (bounded by connect_timeout); raise BackendUnavailable with the reason
        if the robot cannot be reached. After that, losses are healed in the background."""
        with self._lock:
            if self._started:
                return
            self._closing = False
        self._connect()
        with self._lock:
            self._started = True
            self._thread = threading.Thread(target=self._reconnect_loop, name="naoqi-reconnect", daemon=True)
            self._thread.start()

    def shutdown(self) -> None:
        with self._lock:
            if self._closing:
                return
            self._closing = True
            self._wake.notify_all()
            connected = self._status == "ok"
        if connected:
            try:
                self._call("ALMotion", "stopMove", timeout=1.0)
            except BackendUnavailable:
                pass
        self._drop_session("shut down")
        if self._thread is not None:
            self._thread.join(timeout=2.0)
        with self._lock:
            self._started = False

    def health(self) -> BackendHealth:
        with self._lock:
            return BackendHealth(self._status, self._reason if self._status != "ok" else None,
                                 {"robot_url": self.robot_url, "reconnects": self._reconnects})

    # --- connection -----------------------------------------------------------------
    def _connect(self) -> None:
        import qi  # the backend is importable (and make_backend lazy) without qi installed

        qi.logging.setFilters("-qi.path.sdklayout")  # "No Application was created": harmless noise
        session = qi.Session()
        try:
            session.connect(self.robot_url, _async=True).value(int(self._connect_timeout * 1000))
            services = {name: session.service(name, _async=True).value(int(self._call_timeout * 1000))
                        for name in ("ALMotion", "ALLeds", "ALTextToSpeech")}
            try:
                services["ALMemory"] = session.service("ALMemory", _async=True).value(
                    int(self._call_timeout * 1000))
            except RuntimeError:
                log.warning("robot at %s has no ALMemory: no laser scan", self.robot_url)
            motion = services["ALMotion"]
            if self._wake_up and not self._remote(motion, "robotIsWakeUp", timeout=self._call_timeout):
                log.info("waking the robot up (ALMotion.wakeUp)")
                self._remote(motion, "wakeUp", timeout=WAKE_UP_TIMEOUT)
            odom = self._raw_position(motion)
            move_failed = self._subscribe(services.get("ALMemory"), "ALMotion/MoveFailed", self._on_move_failed)
        except (RuntimeError, BackendUnavailable) as exc:
            close_quietly(session)
            reason = f"cannot reach the robot at {self.robot_url}: {explain(exc, self._connect_timeout)}"
            with self._lock:
                self._status, self._reason = "disconnected", reason
            raise BackendUnavailable(reason) from None
        with self._lock:
            self._session, self._services = session, services
            self._subscribers = [move_failed]  # a dropped subscriber object unsubscribes
            self._generation += 1
            generation = self._generation
            if self._odom_to_map is None:  # kept across reconnects: the odometry frame persists
                self._odom_to_map = compose(self._start_pose, inverse(odom))
            self._status, self._reason = "ok", None
        session.disconnected.connect(lambda why: self._on_disconnected(generation, str(why)))
        if not session.isConnected():  # lost between connecting and subscribing
            self._on_disconnected(generation, "disconnected while connecting")
        log.info("connected to NAOqi at %s", self.robot_url)

    def _subscribe(self, memory: Any, key: str, callback: Callable[[Any], None]) -> Any:
        """An ALMemory event subscription, or None where the robot has no such event."""
        if memory is None:
            return None
        try:
            sub = self._remote(memory, "subscriber", key, timeout=self._call_timeout)
            sub.signal.connect(callback)
            return sub
        except (RuntimeError, AttributeError, BackendUnavailable) as exc:
            log.info("no %s events from the robot: %s", key, exc)
            return None

    def _on_move_failed(self, value: Any) -> None:
        """ALMotion/MoveFailed = [cause, status, obstacle position]: why NAOqi refused/stopped a move."""
        cause = value[0] if isinstance(value, (list, tuple)) and value else value
        with self._lock:
            self._stop_reason = f"NAOqi stopped the move ({cause}: collision protection or an obstacle)" \
                if cause == "Safety" else f"NAOqi stopped the move ({cause})"

    def _on_disconnected(self, generation: int, why: str) -> None:
        with self._lock:
            if generation != self._generation or self._closing:
                return
            self._status = "disconnected"
            self._reason = f"lost the connection to the robot at {self.robot_url} ({why}); reconnecting"
            self._services, self._move_future = {}, None
            self._wake.notify_all()
        log.warning("%s", self._reason)

    def _drop_session(self, reason: str) -> None:
        with self._lock:
            session, self._session, self._services, self._subscribers = self._session, None, {}, []
            self._generation += 1
            self._status, self._reason = "disconnected", reason
        if session is not None:
            close_quietly(session)

    def _reconnect_loop(self) -> None:
        delay = self._backoff[0]
        while True:
            with self._lock:
                while self._status == "ok" and not self._closing:
                    self._wake.wait()
                if self._closing:
                    return
            self._drop_session(self._reason or "disconnected")
            try:
                self._connect()
                with self._lock:
                    self._reconnects += 1
                delay = self._backoff[0]
                continue
            except BackendUnavailable as exc:
                with self._lock:
                    self._reason = f"{exc}; retrying in {delay:.1f} s"
                    if self._wake.wait_for(lambda: self._closing, timeout=delay):
                        return
                delay = min(delay * 2.0, self._backoff[1])

    def _call(self, service: str, method: str, *args: Any, timeout: float | None = None) -> Any:
        """A remote call with a bounded wait; any failure is BackendUnavailable with a reason.
        A robot that stops answering while TCP stays up (frozen, Wi-Fi black hole) never fires
        `disconnected`: `MAX_TIMEOUTS` timeouts in a row count as a lost connection."""
        future = self._future(service, method, *args)
        try:
            result = future.value(int((timeout or self._call_timeout) * 1000))
        except BackendUnavailable:
            if future.timed_out:
                with self._lock:
                    self._timeouts += 1
                    if self._timeouts >= MAX_TIMEOUTS:
                        self._timeouts = 0
                        self._on_disconnected(self._generation, f"it stopped answering: {MAX_TIMEOUTS} calls "
                                                                f"in a row timed out")
            raise
        self._timeouts = 0
        return result

    def _future(self, service: str, method: str, *args: Any) -> Any:
        with self._lock:
            proxy = self._services.get(service)
            if proxy is None:
                if self._status == "ok":
                    raise BackendUnavailable(f"the robot at {self.robot_url} has no {service} service")
                raise BackendUnavailable(self._reason or f"the robot at {self.robot_url} is not connected")
        try:
            return Waitable(getattr(proxy, method)(*args, _async=True), f"{service}.{method}", self.robot_url)
        except (RuntimeError, AttributeError) as exc:
            raise BackendUnavailable(f"{service}.{method} failed on the robot: {exc}") from None

    # --- robot time -----------------------------------------------------------------
    def time(self) -> float:
        return _time.monotonic() * self._time_scale

    def sleep(self, seconds: float) -> None:
        _time.sleep(max(0.0, float(seconds)) / self._time_scale)

    # --- ALMotion -------------------------------------------------------------------
    def _config_list(self) -> list[list[Any]]:
        c = self._config
        return [["MaxVelXY", float(c.max_vel_xy)], ["MaxVelTheta", float(c.max_vel_theta)],
                ["MaxAccXY", float(c.max_acc_xy)], ["MaxAccTheta", float(c.max_acc_theta)]]

    def move_toward(self, vx: float, vy: float, wz: float) -> None:
        args = [max(-1.0, min(1.0, finite(v, n))) for v, n in ((vx, "vx"), (vy, "vy"), (wz, "wz"))]
        self._cancel_move_to("replaced by a velocity command")
        self._call("ALMotion", "moveToward", *args, self._config_list())

    def move(self, vx: float, vy: float, wz: float) -> None:
        c = self._config
        args = [clip(finite(vx, "vx"), c.max_vel_xy), clip(finite(vy, "vy"), c.max_vel_xy),
                clip(finite(wz, "wz"), c.max_vel_theta)]
        self._cancel_move_to("replaced by a velocity command")
        self._call("ALMotion", "move", *args, self._config_list())

    def move_to(self, x: float, y: float, theta: float) -> None:
        target = Pose2D(finite(x, "x"), finite(y, "y"), finite(theta, "theta"))
        future = self._future("ALMotion", "moveTo", target.x, target.y, target.theta, self._config_list())
        with self._lock:
            self._move_future, self._move_target, self._stop_reason = future, target, None
        future.add_callback(self._on_move_to_done)

    def _on_move_to_done(self, future: "Waitable") -> None:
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

    def move_is_active(self) -> bool:
        with self._lock:
            future = self._move_future
        if future is not None and not future.done():
            return True
        return bool(self._call("ALMotion", "moveIsActive"))

    def stop_move(self) -> None:
        self._cancel_move_to("stopped on request")
        self._call("ALMotion", "stopMove")

    def kill_move(self) -> None:
        """Emergency stop (ALMotion.killMove): no deceleration."""
        self._cancel_move_to("killed on request")
        self._call("ALMotion", "killMove")

    def set_move_config(self, config: MoveConfig) -> None:
        for name in ("max_vel_xy", "max_vel_theta", "max_acc_xy", "max_acc_theta"):
            if finite(getattr(config, name), name) <= 0:
                raise ValueError(f"{name} must be positive")
        with self._lock:
            self._config = config

    def get_move_config(self) -> MoveConfig:
        with self._lock:
            return self._config

    @staticmethod
    def _remote(proxy: Any, method: str, *args: Any, timeout: float) -> Any:
        """A call on a proxy not yet published in `_services` (while connecting)."""
        return Waitable(getattr(proxy, method)(*args, _async=True), method, "").value(int(timeout * 1000))

    def _raw_position(self, motion: Any) -> Pose2D:
        x, y, th = self._remote(motion, "getRobotPosition", True, timeout=self._call_timeout)
        return Pose2D(float(x), float(y), float(th))

    def get_robot_position(self, use_sensors: bool = True) -> Pose2D:
        x, y, th = self._call("ALMotion", "getRobotPosition", bool(use_sensors))
        with self._lock:
            offset = self._odom_to_map or Pose2D()
        return compose(offset, Pose2D(float(x), float(y), float(th)))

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

    # --- ALLeds ---------------------------------------------------------------------
    def fade_rgb(self, group: str, rgb: tuple[float, float, float], duration: float = 0.0) -> None:
        r, g, b = (min(1.0, max(0.0, finite(c, "rgb"))) for c in rgb)
        name = LED_ALIASES.get(str(group), str(group))
        self._future("ALLeds", "fadeRGB", name, r, g, b, max(0.0, finite(duration, "duration")))
        with self._lock:  # ALLeds has no colour read-back for groups: remember what we set
            self._rgb[str(group)] = self._rgb[name] = (r, g, b)
            if name == "AllLeds":
                self._rgb = {k: (r, g, b) for k in self._rgb}

    def get_rgb(self, group: str = "FaceLeds") -> tuple[float, float, float]:
        with self._lock:
            return self._rgb.get(str(group), self._rgb.get(LED_ALIASES.get(group, group), (1.0, 1.0, 1.0)))

    # --- ALTextToSpeech -------------------------------------------------------------
    def say(self, text: str, pitch_shift: float = 1.0) -> float:
        text = str(text)
        lo, hi = PITCH_SHIFT_RANGE
        pitch = min(hi, max(lo, finite(pitch_shift, "pitch_shift")))
        self._call("ALTextToSpeech", "setParameter", "pitchShift", pitch)
        self._future("ALTextToSpeech", "say", text)  # finishes when Pepper has said it
        return max(0.3, len(text.split()) / self._words_per_second)

    # --- sensors --------------------------------------------------------------------
    def get_scan(self) -> LaserScan | None:
        with self._lock:
            if "ALMemory" not in self._services and self._status == "ok":
                return None
        values = self._call("ALMemory", "getListData", LASER_KEYS)
        if not values or len(values) != len(LASER_KEYS) or any(v is None for v in values):
            return None  # this robot does not publish the laser keys (e.g. a NAO)
        return laser_values_to_scan(values, *self._laser_range, stamp=self.time())
