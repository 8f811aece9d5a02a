"""`python -m server.check_robot --robot-url tcp://PEPPER_IP:9559` (or tcps://IP:9503 with the
password in POLINAV_ROBOT_PASSWORD): a read-only report on a robot before a study.

It connects with its own qi session (not the backend: the backend wakes the robot, switches
Autonomous Life and turns collision protection on, and this must change nothing), lists the
NAOqi version, the robot model, the services polinav uses (found / missing), whether the laser
keys and the depth camera answer, the depth stream's rate on this computer's link, the battery
and the Autonomous Life state, whether polinav's dead-man runs on the robot (deadman_robot.py: a
Wi-Fi drop then stops the base), and ends with what to fix. It moves nothing. `--verify` also
checks the NAOqi facts no documentation states (server/backends/naoqi/verify.py): getTimestamp's
units, the camera's clock, the CameraDepth name, processRemote's argument order and channel 3,
and what the depth camera's own session relies on (a second qi session, subscriptions across sessions).
Exit status 0: ready; 1: something to fix; 2: cannot connect.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass, field
from typing import Any

from server.backends.naoqi import verify
from server.backends.naoqi.auth import explain_login_failure, install_login, parse_address
from server.backends.naoqi.deadman import STATUS_KEY as DEADMAN_STATUS_KEY
from server.backends.naoqi.depth import (K_DEPTH_CAMERA, K_DEPTH_COLORSPACE, K_QVGA, SENSORS, image_to_scan,
                                         DepthScanConfig, parse_alimage)
from server.backends.naoqi.laser import LASER_KEYS, laser_values_to_scan
from server.backends.naoqi.link import OPTIONAL_SERVICES, REQUIRED_SERVICES
from server.backends.naoqi.safety import BATTERY_KEY, DOCKED_KEY, HATCH_KEY

DEPTH_RATE_MIN = 3.5   # frames/s below which the depth obstacle layer sees people step in late
WHY = {"ALMemory": "no laser scan, no safety events", "ALVideoDevice": "no depth virtual laser",
       "ALAutonomousLife": "Autonomous Life cannot be switched off for the study",
       "ALBasicAwareness": "the head may turn towards people during navigation",
       "ALBackgroundMovement": "background movements stay on", "ALBattery": "battery read from ALMemory only",
       "ALRecharge": "no leave_station when docked", "ALTabletService": "no pages on the tablet",
       "ALSystem": "no NAOqi version in this report"}


@dataclass
class Report:
    lines: list[str] = field(default_factory=list)
    fixes: list[str] = field(default_factory=list)

    def add(self, label: str, value: Any) -> None:
        self.lines.append(f"{label:<26} {value}")

    def fix(self, text: str) -> None:
        self.fixes.append(text)

    def text(self) -> str:
        out = list(self.lines) + [""]
        if self.fixes:
            out.append("To fix before a study:")
            out += [f"  - {f}" for f in self.fixes]
        else:
            out.append("Ready: nothing to fix.")
        return "\n".join(out)


def _call(proxy: Any, method: str, *args: Any, timeout: float = 3.0) -> Any:
    return getattr(proxy, method)(*args, _async=True).value(int(timeout * 1000))


def _try(proxy: Any, method: str, *args: Any, timeout: float = 3.0) -> tuple[Any, str | None]:
    try:
        return _call(proxy, method, *args, timeout=timeout), None
    except (RuntimeError, AttributeError) as exc:
        return None, str(exc)


def check(robot_url: str, timeout: float = 5.0, min_depth_fps: float = DEPTH_RATE_MIN,
          depth_seconds: float = 2.0, facts: bool = False) -> tuple[int, str]:
    """(exit status, report text)."""
    import qi

    qi.logging.setFilters("-qi.path.sdklayout")
    try:
        address = parse_address(robot_url)
    except ValueError as exc:
        return 2, f"cannot check the robot: {exc}"
    session = qi.Session()
    try:
        install_login(session, address.login)
        session.connect(address.url, _async=True).value(int(timeout * 1000))
    except (RuntimeError, ValueError) as exc:
        text = str(exc)
        return 2, explain_login_failure(text, address) or f"cannot reach the robot at {address.url}: {text}"
    r = Report()
    try:
        _check_services(session, address, r, min_depth_fps, depth_seconds, facts, timeout)
    finally:
        try:
            session.close()
        except RuntimeError:
            pass
    return (1 if r.fixes else 0), r.text()


def _check_services(session: Any, address: Any, r: Report, min_depth_fps: float, depth_seconds: float,
                    facts: bool = False, timeout: float = 5.0) -> None:
    r.add("robot", f"{address.url}" + (f" (login {address.login.user})" if address.login else ""))
    found: dict[str, Any] = {}
    for name in REQUIRED_SERVICES + OPTIONAL_SERVICES:
        try:
            found[name] = session.service(name, _async=True).value(3000)
        except RuntimeError:
            pass
    missing_req = [n for n in REQUIRED_SERVICES if n not in found]
    missing_opt = [n for n in OPTIONAL_SERVICES if n not in found]
    version = _try(found["ALSystem"], "systemVersion")[0] if "ALSystem" in found else None
    r.add("NAOqi version", version or "unknown (no ALSystem)")
    memory = found.get("ALMemory")
    body = _try(memory, "getData", "RobotConfig/Body/Type")[0] if memory else None
    base = _try(memory, "getData", "RobotConfig/Body/BaseVersion")[0] if memory else None
    r.add("robot model", f"{body or 'unknown'}" + (f" (body {base})" if base else "")
          + (" = Pepper" if str(body).lower() == "juliette" else ""))
    r.add("services found", ", ".join(n for n in REQUIRED_SERVICES + OPTIONAL_SERVICES if n in found))
    r.add("services missing", ", ".join(missing_req + missing_opt) or "none")
    for n in missing_req:
        r.fix(f"{n} is missing: polinav cannot drive this robot (is it a Pepper running NAOqi?)")
    for n in missing_opt:
        r.fix(f"{n} is missing: {WHY.get(n, 'a feature is off')}")
    _check_lasers(memory, r)
    insert_stamp = verify.check_timestamp_units(memory, _call, r) if facts and memory else None
    frame_stamp = _check_depth(found.get("ALVideoDevice"), found.get("ALMotion"), r, min_depth_fps, depth_seconds)
    _check_power(found, r)
    _check_deadman(memory, r)
    if facts:
        from server.backends.naoqi.audio import callback_listen_url

        verify.check_camera_clock(insert_stamp, frame_stamp, r)
        verify.check_camera_name(found["ALMotion"], _call, r)
        verify.check_second_session(address, found.get("ALVideoDevice"), _call, r, timeout=timeout)
        audio = _try(session, "service", "ALAudioDevice")[0]
        verify.check_process_remote(session, audio, _call, callback_listen_url(address.url), r)


def _check_deadman(memory: Any, r: Report) -> None:
    """polinav's dead-man on the robot writes a heartbeat every 0.25 s (server/backends/naoqi/deadman.py)."""
    first = _try(memory, "getData", DEADMAN_STATUS_KEY)[0] if memory else None
    time.sleep(0.6)
    second = _try(memory, "getData", DEADMAN_STATUS_KEY)[0] if memory else None
    if first is not None and second is not None and list(second)[0] != list(first)[0]:
        status = list(second)
        python = f" on the robot's Python {status[3]}" if len(status) > 3 else ""   # older copies: 3 values
        r.add("dead-man on the robot", f"running{python} (stopped the base {status[1]} times since it started)")
        return
    r.add("dead-man on the robot", "not running")
    r.fix("polinav's dead-man does not run on the robot: a Wi-Fi drop mid-move leaves the base driving on; "
          "copy server/backends/naoqi/deadman_robot.py there, check it on the robot's Python with "
          "`python deadman_robot.py --self-test` (NAOqi 2.5: Python 2.7), then start it (docs/naoqi.md)")


def _check_lasers(memory: Any, r: Report) -> None:
    if memory is None:
        r.add("laser keys", "no ALMemory")
        return
    values, err = _try(memory, "getListData", LASER_KEYS)
    if err or not values or any(v is None for v in values):
        r.add("laser keys", f"not answering ({err or 'no values'})")
        r.fix("the base lasers' ALMemory keys do not answer: the localizer has no laser scan")
        return
    scan = laser_values_to_scan(values, 0.1, 3.0)
    hits = sum(1 for x in scan.ranges if math.isfinite(x))
    r.add("laser keys", f"{len(LASER_KEYS)} keys answer; {hits} of 45 segments see something within 3 m")


def _check_depth(video: Any, motion: Any, r: Report, min_depth_fps: float, depth_seconds: float) -> float | None:
    """-> the first frame's robot stamp (s), or None."""
    if video is None:
        r.add("depth camera", "no ALVideoDevice")
        return None
    handle, err = _try(video, "subscribeCamera", "polinav_check", K_DEPTH_CAMERA, K_QVGA, K_DEPTH_COLORSPACE, 5)
    if err:
        r.add("depth camera", f"cannot subscribe ({err})")
        r.fix("the depth camera refused the subscription: no virtual laser (is another program holding it?)")
        return None
    try:
        image = None
        for _ in range(10):   # the first frame may take a moment after subscribing
            image, err = _try(video, "getImageRemote", handle)
            if image is not None:
                break
            time.sleep(0.1)
        if image is None:
            r.add("depth camera", f"subscribed, but no frame ({err or 'None'})")
            r.fix("the depth camera sends no frames")
            return None
        img = parse_alimage(image, SENSORS["xtion"])
        gen = "1.8 stereo" if img.hfov > math.radians(65) else "Xtion"
        valid = float((img.depth_mm > 0).mean())
        cam, _ = _try(motion, "getPosition", "CameraDepth", 2, True)
        extra = ""
        if cam is not None:
            scan = image_to_scan(img, list(cam), DepthScanConfig(), 0.0)
            extra = f"; virtual laser: {sum(1 for x in scan.ranges if math.isfinite(x))} of {len(scan.ranges)} bins hit"
        r.add("depth camera", f"{img.depth_mm.shape[1]} x {img.depth_mm.shape[0]}, "
              f"{math.degrees(img.hfov):.0f} x {math.degrees(img.vfov):.0f} deg ({gen}), "
              f"{100 * valid:.0f} % pixels measured{extra}")
        if cam is None:
            r.fix("ALMotion.getPosition('CameraDepth') does not answer: the virtual laser needs the camera pose")
        _check_depth_rate(video, handle, r, min_depth_fps, depth_seconds)
        return img.stamp
    except ValueError as exc:
        r.add("depth camera", f"unusable frame: {exc}")
        r.fix("the depth camera's frames are not kDepthColorSpace QVGA")
        return None
    finally:
        _try(video, "unsubscribe", handle)


def _check_depth_rate(video: Any, handle: str, r: Report, min_fps: float, seconds: float = 2.0) -> None:
    """Distinct frames a second the laptop gets (the stream polinav asks 5 of). Over Wi-Fi users
    report ~2 Hz: the network, not the camera, is then the limit."""
    stamps, t0 = set(), time.monotonic()
    while time.monotonic() - t0 < seconds:
        image, _ = _try(video, "getImageRemote", handle)
        if image is not None:
            stamps.add((image[4], image[5]))
        time.sleep(0.02)
    rate = len(stamps) / seconds
    r.add("depth stream", f"{rate:.1f} frames/s reached this computer (5 asked, {seconds:g} s)")
    if rate < min_fps:
        r.fix(f"the depth stream gives {rate:.1f} frames/s of the 5 asked: over Wi-Fi it drops to ~2; connect "
              "this computer to the robot by Ethernet for navigation (docs/naoqi.md)")


def _check_power(found: dict[str, Any], r: Report) -> None:
    memory, motion = found.get("ALMemory"), found["ALMotion"]
    battery = _try(found["ALBattery"], "getBatteryCharge")[0] if "ALBattery" in found else None
    if battery is None and memory is not None:
        raw = _try(memory, "getData", BATTERY_KEY)[0]
        battery = None if raw is None else 100.0 * float(raw)
    docked = bool(_try(memory, "getData", DOCKED_KEY)[0]) if memory else False
    hatch = bool(_try(memory, "getData", HATCH_KEY)[0]) if memory else False
    r.add("battery", "unknown" if battery is None else f"{float(battery):.0f} %" + (" (docked)" if docked else ""))
    if battery is not None and float(battery) < 30:
        r.fix(f"battery at {float(battery):.0f} %: charge it before a study (a tour ends at 20 %)")
    if docked:
        r.fix("the robot is on its charging station: POST /robot/leave_station (or take it off) before moving")
    if hatch:
        r.fix("the charging hatch is open: close it, NAOqi refuses to move the base")
    awake = _try(motion, "robotIsWakeUp")[0]
    r.add("motors", "awake (stiff)" if awake else "resting: the server wakes it up when it connects")
    protection = _try(motion, "getExternalCollisionProtectionEnabled", "Move")[0]
    r.add("collision protection", {True: "on", False: "OFF", None: "unknown"}[protection])
    if protection is False:
        r.fix("external collision protection of the base is OFF (the server turns it on when it connects)")
    life = found.get("ALAutonomousLife")
    state = _try(life, "getState")[0] if life else None
    r.add("Autonomous Life", state or "unknown")
    if state in ("interactive",):
        r.fix("Autonomous Life is interactive: the robot engages people; the server sets 'solitary' with "
              "awareness off when it connects")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m server.check_robot", description=__doc__.split("\n\n")[0])
    ap.add_argument("--robot-url", required=True, help="tcp://IP:9559 (NAOqi 2.5) or tcps://[USER@]IP:9503 (2.9)")
    ap.add_argument("--timeout", type=float, default=5.0, help="connect timeout, seconds")
    ap.add_argument("--min-depth-fps", type=float, default=DEPTH_RATE_MIN,
                    help="depth frames/s below which the report says to use Ethernet (default %(default)s of 5)")
    ap.add_argument("--depth-seconds", type=float, default=2.0,
                    help="how long the depth stream's rate is counted (default %(default)s s)")
    ap.add_argument("--verify", action="store_true",
                    help="also check the NAOqi facts no documentation states (timestamp units, camera clock, "
                         "CameraDepth, processRemote order, channel 3, a second qi session): the checklist "
                         "in docs/naoqi.md")
    args = ap.parse_args(argv)
    if not args.depth_seconds > 0:
        ap.error("--depth-seconds must be > 0")
    status, text = check(args.robot_url, args.timeout, args.min_depth_fps, args.depth_seconds, args.verify)
    print(text, file=sys.stdout if status != 2 else sys.stderr)
    return status


if __name__ == "__main__":
    sys.exit(main())
