"""NAOqi services of the fake robot, each a plain class that `qi.Session.registerService` exposes.

They speak NAOqi's names and argument shapes (ALMotion.moveTo(x, y, theta[, config]),
ALLeds.fadeRGB(name, r, g, b, duration), ALMemory.getListData(keys)...) and drive the project's
pybullet Pepper (`robot_sim.PepperSim`), so a client's motions really happen. Every service is
`@qi.multiThreaded()`: qi would otherwise queue stopMove behind a blocking moveTo, which is
exactly the bug a real NAOqi does not have. `FakeRobotInspector` is the extra service tests use
to see what the robot received (`calls()`) and where it truly is (`truePosition()`).
"""
from __future__ import annotations

import math
import threading
import time
from typing import Any

import qi

# Pepper's laser frames in the base frame (x, y, yaw): hardware facts, also in the naoqi backend.
LASER_FRAMES = {"Front": (0.056, 0.0, 0.0), "Left": (-0.018, 0.090, 1.757), "Right": (-0.018, -0.090, -1.757)}
LASER_PREFIX = "Device/SubDeviceList/Platform/LaserSensor/"
SEGMENTS, SEGMENT_WIDTH = 15, math.radians(4.0)
NO_RETURN_M = 5.0  # where a segment that saw nothing puts its point (beyond every laser's range)
CONFIG_NAMES = {"MaxVelXY": "max_vel_xy", "MaxVelTheta": "max_vel_theta",
                "MaxAccXY": "max_acc_xy", "MaxAccTheta": "max_acc_theta"}


class _Subscriber:
    """What ALMemory.subscriber(key) returns on NAOqi: an object whose `signal` fires per event."""

    def __init__(self) -> None:
        self.signal = qi.Signal("(m)")


class MemoryEvents:
    """ALMemory events (e.g. ALMotion/MoveFailed) shared by the services that raise them."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._subscribers: dict[str, _Subscriber] = {}
        self.last: dict[str, Any] = {}

    def subscriber(self, key: str) -> _Subscriber:
        with self._lock:
            return self._subscribers.setdefault(str(key), _Subscriber())

    def raise_event(self, key: str, value: Any) -> None:
        with self._lock:
            self.last[str(key)] = value
            sub = self._subscribers.get(str(key))
        if sub is not None:
            sub.signal(value)


class CallLog:
    """Every call a client made, with the sim time it arrived at (thread-safe, bounded), and
    the robot's ALMemory events (one per robot, so every service holds it)."""

    def __init__(self, sim: Any, limit: int = 20000) -> None:
        self._sim, self._limit = sim, limit
        self._lock = threading.Lock()
        self._calls: list[list[Any]] = []
        self.events = MemoryEvents()

    def add(self, name: str, args: tuple) -> None:
        entry = [float(self._sim.time()), name, [_plain(a) for a in args]]
        with self._lock:
            self._calls.append(entry)
            del self._calls[:-self._limit]

    def snapshot(self) -> list[list[Any]]:
        with self._lock:
            return list(self._calls)

    def clear(self) -> None:
        with self._lock:
            self._calls.clear()


def _plain(value: Any) -> Any:
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, (int, float)):
        return float(value)
    return str(value)


def _args(args: tuple, name: str, required: int, optional: int = 0) -> tuple:
    if not required <= len(args) <= required + optional:
        raise TypeError(f"{name} takes {required}" + (f" to {required + optional}" if optional else "")
                        + f" arguments, got {len(args)}")
    return args


@qi.multiThreaded()
class ALMotion:
    """Base motion and head joints over PepperSim."""

    def __init__(self, sim: Any, log: CallLog) -> None:
        self._sim, self._log = sim, log
        self._lock = threading.Lock()
        self._move_seq = 0   # bumped by every command that supersedes a running moveTo
        self._awake = True

    def _supersede(self) -> None:
        with self._lock:
            self._move_seq += 1

    def _apply_config(self, config: Any) -> None:
        """NAOqi move config [["MaxVelXY", v], ...]; unknown names are refused like NAOqi does."""
        if not config:
            return
        current = self._sim.get_move_limits()
        values = {k: getattr(current, k) for k in CONFIG_NAMES.values()}
        for pair in config:
            name, value = pair[0], float(pair[1])
            if name not in CONFIG_NAMES:
                raise ValueError(f"ALMotion: unknown move config {name!r}")
            values[CONFIG_NAMES[name]] = value
        self._sim.set_move_limits(type(current)(**values))

    @qi.bind(qi.Void, qi.AnyArguments)
    def moveToward(self, *args: Any) -> None:
        x, y, theta, *config = _args(args, "moveToward", 3, 1)
        self._log.add("ALMotion.moveToward", args)
        if not self._awake:  # NAOqi ignores base motion while resting
            return
        self._apply_config(config[0] if config else None)
        self._supersede()
        self._sim.move_toward(float(x), float(y), float(theta))

    @qi.bind(qi.Void, qi.AnyArguments)
    def move(self, *args: Any) -> None:
        x, y, theta, *config = _args(args, "move", 3, 1)
        self._log.add("ALMotion.move", args)
        if not self._awake:
            return
        self._apply_config(config[0] if config else None)
        self._supersede()
        self._sim.move(float(x), float(y), float(theta))

    @qi.bind(qi.Bool, qi.AnyArguments)
    def moveTo(self, *args: Any) -> bool:
        """Blocks until the move ends, like NAOqi; True if the target was reached."""
        x, y, theta, *config = _args(args, "moveTo", 3, 1)
        self._log.add("ALMotion.moveTo", args)
        if not self._awake:
            return False
        self._apply_config(config[0] if config else None)
        with self._lock:
            self._move_seq += 1
            seq = self._move_seq
        stops = self._sim.collision_count()
        self._sim.move_to(float(x), float(y), float(theta))
        while self._sim.move_is_active():
            if self._move_seq != seq:
                return False
            time.sleep(0.01)
        if self._sim.collision_count() != stops:  # collision protection stopped it, as NAOqi says:
            pose = self._sim.get_robot_position()  # [cause, status (1: during the move), position]
            self._log.events.raise_event("ALMotion/MoveFailed", ["Safety", 1, [float(v) for v in pose]])
            return False
        return self._move_seq == seq

    def moveIsActive(self) -> bool:
        return bool(self._sim.move_is_active())

    def stopMove(self) -> None:
        self._log.add("ALMotion.stopMove", ())
        self._supersede()
        self._sim.stop_move()

    def killMove(self) -> None:
        self._log.add("ALMotion.killMove", ())
        self._supersede()
        self._sim.stop_move()

    def getRobotPosition(self, use_sensors: bool) -> list[float]:
        p = self._sim.get_robot_position()
        return [float(p[0]), float(p[1]), float(p[2])]

    def getRobotVelocity(self) -> list[float]:
        v = self._sim.get_robot_velocity()
        return [float(v[0]), float(v[1]), float(v[2])]

    def getMoveConfig(self, _which: str) -> list[list[Any]]:
        c = self._sim.get_move_limits()
        return [[name, float(getattr(c, attr))] for name, attr in CONFIG_NAMES.items()]

    def setAngles(self, names: Any, angles: Any, fraction_max_speed: float) -> None:
        self._log.add("ALMotion.setAngles", (names, angles, fraction_max_speed))
        names = [names] if isinstance(names, str) else list(names)
        angles = [angles] * len(names) if isinstance(angles, (int, float)) else list(angles)
        self._sim.set_angles(names, [float(a) for a in angles], float(fraction_max_speed))

    def getAngles(self, names: Any, use_sensors: bool) -> list[float]:
        names = [names] if isinstance(names, str) else list(names)
        return [float(a) for a in self._sim.get_angles(names)]

    def wakeUp(self) -> None:
        self._log.add("ALMotion.wakeUp", ())
        self._awake = True

    def rest(self) -> None:
        self._log.add("ALMotion.rest", ())
        self.stopMove()
        self._awake = False

    def robotIsWakeUp(self) -> bool:
        return self._awake


# On a real Pepper the shoulder LEDs are NAOqi's "ChestLeds" group; the sim names them apart.
SIM_LED_GROUPS = {"ChestLeds": ("ChestLeds", "ShoulderLeds")}


@qi.multiThreaded()
class ALLeds:
    def __init__(self, sim: Any, log: CallLog) -> None:
        self._sim, self._log = sim, log

    def fadeRGB(self, name: str, red: float, green: float, blue: float, duration: float) -> None:
        """Blocks for `duration` like NAOqi."""
        self._log.add("ALLeds.fadeRGB", (name, red, green, blue, duration))
        for group in SIM_LED_GROUPS.get(str(name), (str(name),)):
            self._sim.fade_rgb(group, (float(red), float(green), float(blue)), float(duration))
        if duration > 0:
            self._sim.sleep(float(duration))

    def getRGB(self, name: str) -> list[float]:
        """Not a NAOqi method (ALLeds reads intensities per LED); for tests and the inspector."""
        group = SIM_LED_GROUPS.get(str(name), (str(name),))[-1]
        return [float(c) for c in self._sim.get_rgb(group)]


@qi.multiThreaded()
class ALTextToSpeech:
    def __init__(self, sim: Any, log: CallLog) -> None:
        self._sim, self._log = sim, log
        self._params = {"pitchShift": 1.0, "speed": 100.0, "volume": 80.0}

    def say(self, text: str) -> None:
        """Blocks for the speech's duration like NAOqi."""
        self._log.add("ALTextToSpeech.say", (text,))
        duration = self._sim.say(str(text), float(self._params["pitchShift"]))
        self._sim.sleep(float(duration))

    def setParameter(self, name: str, value: float) -> None:
        self._log.add("ALTextToSpeech.setParameter", (name, value))
        if name not in self._params:
            raise ValueError(f"ALTextToSpeech: unknown parameter {name!r}")
        if name == "pitchShift" and value != 0 and not 1.0 <= value <= 4.0:
            raise ValueError("ALTextToSpeech: pitchShift must be 0 or within [1.0, 4.0]")
        self._params[name] = float(value)

    def getParameter(self, name: str) -> float:
        return float(self._params[name])


@qi.multiThreaded()
class ALMemory:
    """The laser keys of a real Pepper, computed from the sim's scan on each read."""

    def __init__(self, sim: Any, log: CallLog) -> None:
        self._sim, self._log = sim, log
        self._data: dict[str, Any] = {}

    def getListData(self, keys: list[str]) -> list[Any]:
        values = self._laser_values() if any(k.startswith(LASER_PREFIX) for k in keys) else {}
        return [values.get(k, self._data.get(k)) for k in keys]

    def getData(self, key: str) -> Any:
        return self.getListData([key])[0]

    def insertData(self, key: str, value: Any) -> None:
        self._data[str(key)] = value

    def subscriber(self, key: str) -> Any:
        return self._log.events.subscriber(key)

    def raiseEvent(self, key: str, value: Any) -> None:
        self._log.add("ALMemory.raiseEvent", (key, value))
        self._data[str(key)] = value
        self._log.events.raise_event(key, value)

    def _laser_values(self) -> dict[str, float]:
        scan = self._sim.get_scan()
        return laser_segments(scan.angle_min, scan.angle_increment, scan.ranges) if scan else {}


def laser_segments(angle_min: float, increment: float, ranges: list[float]) -> dict[str, float]:
    """A robot-frame scan (ranges from the base centre) -> Pepper's 3 x 15 segment points (X, Y in
    each laser's own frame, Seg01 the most counter-clockwise): per segment the nearest scan point
    whose bearing from that laser lies in the segment's 4-degree window, else a no-return point."""
    pts = [(r * math.cos(angle_min + i * increment), r * math.sin(angle_min + i * increment))
           for i, r in enumerate(ranges) if r is not None and math.isfinite(r)]
    out: dict[str, float] = {}
    for side, (ox, oy, yaw) in LASER_FRAMES.items():
        c, s = math.cos(yaw), math.sin(yaw)
        best = [NO_RETURN_M] * SEGMENTS
        for px, py in pts:  # into the laser's frame
            lx, ly = c * (px - ox) + s * (py - oy), -s * (px - ox) + c * (py - oy)
            a = math.atan2(ly, lx)
            k = int((SEGMENTS * SEGMENT_WIDTH / 2 - a) // SEGMENT_WIDTH)
            if 0 <= k < SEGMENTS:
                best[k] = min(best[k], math.hypot(lx, ly))
        for k, dist in enumerate(best):
            a = SEGMENTS * SEGMENT_WIDTH / 2 - (k + 0.5) * SEGMENT_WIDTH
            base = f"{LASER_PREFIX}{side}/Horizontal/Seg{k + 1:02d}/"
            out[base + "X/Sensor/Value"] = dist * math.cos(a)
            out[base + "Y/Sensor/Value"] = dist * math.sin(a)
    return out


@qi.multiThreaded()
class FakeRobotInspector:
    """Not part of NAOqi: what tests ask the fake robot about itself."""

    def __init__(self, sim: Any, log: CallLog) -> None:
        self._sim, self._log = sim, log

    def calls(self) -> list[list[Any]]:
        return self._log.snapshot()

    def clearCalls(self) -> None:
        self._log.clear()

    def truePosition(self) -> list[float]:
        p = self._sim.get_true_position()
        return [float(p[0]), float(p[1]), float(p[2])]

    def simTime(self) -> float:
        return float(self._sim.time())

    def speechLog(self) -> list[list[Any]]:
        return [[e.text, float(e.pitch_shift), float(e.duration)] for e in self._sim.speech_log()]

    def ledColor(self, group: str) -> list[float]:
        """The colour of a sim LED group as pybullet renders it (FaceLeds, ShoulderLeds, ...)."""
        return [float(c) for c in self._sim.get_rgb(str(group))]

    def addBox(self, x: float, y: float, size_x: float, size_y: float) -> int:
        """A person-sized obstacle in the map frame (lasers and collision protection see it)."""
        return int(self._sim.add_box(float(x), float(y), float(size_x), float(size_y)))

    def removeBox(self, box_id: int) -> None:
        self._sim.remove_box(int(box_id))

    def rawScan(self) -> list[Any]:
        """The sim's own laser scan [angle_min, angle_increment, ranges] (robot frame, centre)."""
        scan = self._sim.get_scan()
        return [float(scan.angle_min), float(scan.angle_increment), [float(r) for r in scan.ranges]]

    def headAngles(self) -> list[float]:
        return [float(a) for a in self._sim.get_angles(["HeadYaw", "HeadPitch"])]


SERVICES = (ALMotion, ALLeds, ALTextToSpeech, ALMemory, FakeRobotInspector)
