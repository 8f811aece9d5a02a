"""`NaoqiBackend`: the `RobotBackend` interface over a real Pepper (or any NAOqi-protocol peer)
with LibQi's `qi` bindings, one module per NAOqi service group:

- `link.py`      the qi session: login (auth.py), bounded calls, loss detection, reconnection;
- `motion.py`    ALMotion: base, moveTo, stop, odometry in the map frame, head joints;
- `voice.py`     ALLeds and ALTextToSpeech;
- `sensors.py`   ALMemory's laser keys (laser.py) and ALVideoDevice's depth virtual laser (depth.py);
- `safety.py`    MoveFailed, collision protection, fallen/resting, hatch, docked, battery;
- `life.py`      Autonomous Life / Basic Awareness on connect, restored on exit;
- `tablet.py`    ALTabletService webview;
- `deadman.py`   a Wi-Fi drop never leaves the robot driving on (deadman_robot.py runs on the robot).
"""
from __future__ import annotations

import logging
import os
import time as _time
from typing import Any

from server.backends.base import Pose2D, RobotBackend
from server.backends.naoqi.auth import parse_address
from server.backends.naoqi.clock import RobotClockPart
from server.backends.naoqi.deadman import DeadmanPart
from server.backends.naoqi.depth import DepthScanConfig
from server.backends.naoqi.life import LifePart
from server.backends.naoqi.link import NaoqiLink
from server.backends.naoqi.motion import MotionPart
from server.backends.naoqi.safety import SafetyPart
from server.backends.naoqi.sensors import SensorsPart
from server.backends.naoqi.tablet import TabletPart
from server.backends.naoqi.voice import LedsAndSpeechPart

log = logging.getLogger("server.backends.naoqi")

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


class NaoqiBackend(MotionPart, LedsAndSpeechPart, SensorsPart, SafetyPart, LifePart, TabletPart, RobotClockPart,
                   DeadmanPart, NaoqiLink, RobotBackend):
    """A Pepper over NAOqi: `NaoqiBackend("tcp://192.168.1.10:9559", start=Pose2D(...))`, or
    `"tcps://nao@192.168.1.10:9503"` (NAOqi 2.9) with the password in POLINAV_ROBOT_PASSWORD."""

    name = "naoqi"

    def __init__(self, robot_url: str | None = None, start: Pose2D | None = None,
                 connect_timeout: float = 5.0, call_timeout: float = 2.0,
                 reconnect_backoff: tuple[float, float] = (0.5, 5.0), time_scale: float = 1.0,
                 laser_range: tuple[float, float] = (0.1, 3.0), words_per_second: float = 2.5,
                 wake_up: bool = True, autonomous_life: str | None = None, collision_protection: bool = True,
                 low_battery_percent: float = 20.0, condition_period: float = 0.5,
                 depth_sensor: str = "xtion", depth_fps: float = 5.0, depth: DepthScanConfig | None = None,
                 password_file: str | None = None, deadman_timeout: float = 1.0, depth_own_session: bool = True,
                 **ignored: Any) -> None:
        if not robot_url:
            raise ValueError("the naoqi backend needs the robot's address: --robot-url tcp://PEPPER_IP:9559")
        _check_options(ignored)
        super().__init__(parse_address(str(robot_url), password_file=password_file), connect_timeout,
                         call_timeout, reconnect_backoff)
        # any pose with x, y, theta (e.g. FakeRobotProcess.start_pose) is taken as a Pose2D
        self._start_pose = Pose2D(float(start.x), float(start.y), float(start.theta)) if start else Pose2D()
        self._time_scale = float(time_scale)  # only != 1 against the fake robot run faster
        self._laser_range = (float(laser_range[0]), float(laser_range[1]))
        self._words_per_second = float(words_per_second)
        self._wake_up = bool(wake_up)  # a resting Pepper silently ignores every motion command
        self._init_motion()
        self._init_leds()
        self._init_sensors(depth_sensor, depth_fps, depth or DepthScanConfig(), bool(depth_own_session))
        self._init_clock()
        self._init_deadman(deadman_timeout)
        self._init_safety(collision_protection, low_battery_percent, condition_period)
        # the command line has no option for it: POLINAV_AUTONOMOUS_LIFE=disabled|solitary|keep
        self._init_life(autonomous_life or os.environ.get("POLINAV_AUTONOMOUS_LIFE", "solitary"))

    # --- life cycle hooks (NaoqiLink) -----------------------------------------------
    def start(self) -> None:
        super().start()
        self._refresh_quietly()   # /robot and the first motion command see the condition at once
        self._start_watcher()
        self._start_deadman()
        self._clock_sampler.start()

    def shutdown(self) -> None:
        self._clock_sampler.stop()
        self._stop_watcher()
        self._stop_deadman()
        super().shutdown()
        if self._depth_link is not None:
            self._depth_link.close(wait=True)

    def _after_connect(self, services: dict[str, Any]) -> list[Any]:
        self._connect_deadman(services)   # first: after a Wi-Fi drop the base is stopped before anything
        self._connect_life(services)   # then: disabling Life puts Pepper to rest
        self._connect_motion(services["ALMotion"], self._wake_up)
        keep = self._connect_safety(services)
        with self._lock:
            self._forget_depth()
        self._arm_deadman(services)
        return keep

    def _on_lost(self) -> None:
        self._forget_move()
        self._forget_depth()

    def _before_close(self) -> None:
        try:
            self._depth_unsubscribe()
        except Exception as exc:  # noqa: BLE001 - closing must go on
            log.warning("could not unsubscribe from the depth camera: %s", exc)
        self._restore_life()

    def _health_details(self) -> dict[str, Any]:
        c = self.robot_condition()
        details = self.life_details()
        details.update(self.timing_details())
        details.update(self.deadman_details())
        if details["deadman_note"]:   # robot_notes shows the timing notes: what a drop means without it
            details["timing_notes"] = [*details.get("timing_notes", []), details["deadman_note"]]
        if c is not None:
            details["collision_protection"] = c.collision_protection
            details["blocked"] = c.blocked
        return details

    # --- robot time -----------------------------------------------------------------
    def time(self) -> float:
        return _time.monotonic() * self._time_scale

    def sleep(self, seconds: float) -> None:
        _time.sleep(max(0.0, float(seconds)) / self._time_scale)
