"""The naoqi backend's scans: the base lasers from ALMemory and the depth camera's virtual laser
from ALVideoDevice (conversion in `laser.py` and `depth.py`, the remote calls here)."""
from __future__ import annotations

import logging
import math
import threading
from typing import Any

from server.backends.base import BackendUnavailable, LaserScan, Pose2D, compose, inverse
from server.backends.naoqi.depth import (CAMERA_CHAIN, FRAME_ROBOT, K_DEPTH_CAMERA, K_DEPTH_COLORSPACE, K_QVGA,
                                         SENSORS, ClockOffset, DepthScanConfig, image_to_scan, mean_pose6d,
                                         parse_alimage)
from server.backends.naoqi.clock import LASER_PROBE_KEY
from server.backends.naoqi.depth_link import DepthSession, DepthSessionRefused
from server.backends.naoqi.laser import LASER_KEYS, laser_values_to_scan
from server.backends.naoqi.util import RobotLost

log = logging.getLogger("server.backends.naoqi")
SUBSCRIBER_NAME = "polinav_depth"
DEPTH_STALE_PERIODS = 3.0   # a frame up to this many periods old is answered while the next is fetched
LASER_PERIOD_S = 0.16       # "Framerate 6.25Hz per laser" (NAOqi 2.5, family/pepper_technical/laser_pep.html)
SWEEP_NOT_DUE = 0.8         # a read sooner than this share of the period after a sweep's stamp: the same sweep
MAPPING_FRAME_AGE_S = 0.5   # robot s: while mapping, a depth frame further than this from the sweep is not merged


def move_camera(camera6d: list[float], delta: Pose2D) -> list[float]:
    """A camera pose in one robot frame -> in another, `delta` = that frame seen from the new one."""
    c, s = math.cos(delta.theta), math.sin(delta.theta)
    x, y = camera6d[0], camera6d[1]
    return [delta.x + c * x - s * y, delta.y + s * x + c * y, camera6d[2], camera6d[3], camera6d[4],
            camera6d[5] + delta.theta]


class SensorsPart:
    _lock: threading.RLock
    _laser_range: tuple[float, float]

    def _init_sensors(self, depth_sensor: str, depth_fps: float, depth: DepthScanConfig,
                      own_session: bool = True) -> None:
        if depth_sensor not in SENSORS:
            raise ValueError(f"depth_sensor must be one of {', '.join(SENSORS)}, got {depth_sensor!r}")
        if not 0 < float(depth_fps) <= 30:
            raise ValueError(f"depth_fps must be within (0, 30], got {depth_fps!r}")
        self._depth_sensor = SENSORS[depth_sensor]
        self._depth_fps = self._depth_fps_configured = float(depth_fps)
        self._depth_cfg = depth
        self._depth_handle: str | None = None
        self._depth_cache: LaserScan | None = None
        self._depth_fetched = -1e9    # local time the last frame arrived
        self._depth_fetch_lock = threading.Lock()   # one fetch at a time (held by the fetching thread)
        self._depth_gen = 0                          # bumped when the link drops: a late fetch is dropped
        self._depth_error: BackendUnavailable | None = None   # a background fetch's failure, for the next caller
        self._clock = ClockOffset()
        self._laser_clock = ClockOffset()
        self._laser_timestamps = True
        self.last_depth_image: Any = None  # the last DepthImage (check_robot, benchmarks)
        self._depth_raw: tuple[Any, list[float], float] | None = None   # (image, camera 6D, local time)
        self._depth_for_scans = False   # mapping: each depth scan re-expressed at the last laser sweep
        # the frames on a qi session of their own (depth_link.py); False: on the main connection
        self._depth_link = DepthSession(self._address, self._connect_timeout, self._call_timeout,
                                        self.call_counts) if own_session else None
        self._depth_own = own_session
        self._laser_last: tuple[list | None, float | None, LaserScan | None] = (None, None, None)

    def _forget_depth(self) -> None:
        """The connection dropped: the subscription died with it."""
        self._depth_handle, self._depth_cache, self._depth_error = None, None, None
        self._depth_raw = None
        self._depth_gen += 1
        if self._depth_link is not None:   # its session belonged to the connection that ended
            self._depth_link.close()
            self._depth_own = True         # a robot that refused a second session may take one now
        self._laser_last = (None, None, None)
        self._clock.reset()
        self._laser_clock.reset()
        self._robot_clock.reset()   # a robot that came back may be a restarted one

    def get_scan(self) -> LaserScan | None:
        """The lasers' latest scan. ALMemory holds the last sweep the lasers delivered (6.25 Hz):
        values equal to the last read are the same scan (same stamp, so the localizer does not
        weigh it twice with newer odometry); a new sweep is stamped by `_laser_stamp`. Before the
        next sweep is due the last scan is answered without asking, and the sweep's time stamp is
        asked for in the same round trip as its values (issue 15: each round trip over Wi-Fi is
        20-30 ms, and the navigator reads the scan every cycle)."""
        if not self._has("ALMemory"):
            self._call("ALMotion", "moveIsActive")  # raises the right BackendUnavailable when disconnected
            return None
        with self._lock:
            last_values, last_read, last_scan = self._laser_last
        if last_scan is not None and self.time() - last_scan.stamp < SWEEP_NOT_DUE * LASER_PERIOD_S:
            return last_scan
        requested = self.time()
        values_f = self._future("ALMemory", "getListData", LASER_KEYS)
        stamp_f = self._future("ALMemory", "getTimestamp", LASER_KEYS[0]) if self._laser_timestamps else None
        probe = self._probe_send(LASER_PROBE_KEY) if self._laser_timestamps and self._clock_probes else None
        values = self._wait(values_f)
        now = self.time()
        if not values or len(values) != len(LASER_KEYS) or any(v is None for v in values):
            return None  # this robot does not publish the laser keys (e.g. a NAO)
        if last_scan is not None and list(values) == last_values:
            with self._lock:
                self._laser_last = (last_values, now, last_scan)
            return last_scan
        if probe is not None:   # the robot clock's sample for this stamp, its insert sent with the values
            self._probe_finish(*probe)
        stamp = self._laser_stamp(now, last_read, stamp_f, values[0], requested)
        scan = laser_values_to_scan(values, *self._laser_range, stamp=stamp)
        with self._lock:
            self._laser_last = (list(values), now, scan)
        return scan

    def _laser_stamp(self, now: float, last_read: float | None, stamp_f: Any = None, first: Any = None,
                     requested: float | None = None) -> float:
        """When the sweep was measured: ALMemory.getTimestamp of a laser key ([value, s, us] on
        the robot's clock, mapped by the sampled robot clock, clock.py), else the midpoint since
        the last read. `stamp_f`: that call made with the values' own; when the sweep changed
        between the two (its value is another), it is asked again."""
        if self._laser_timestamps:
            try:
                value, sec, usec = self._wait(stamp_f) if stamp_f is not None else (first, 0, 0)
                if stamp_f is None or value != first:
                    value, sec, usec = self._call("ALMemory", "getTimestamp", LASER_KEYS[0])
                if float(sec) > 0:
                    return self._robot_to_local(float(sec) + float(usec) * 1e-6, now, self._laser_clock, "laser",
                                                requested)
            except BackendUnavailable as exc:
                if isinstance(exc, RobotLost) or not self._has("ALMemory"):
                    raise                          # a lost robot, not a missing method
                self._laser_timestamps = False     # this NAOqi has no getTimestamp: estimate
                log.info("no ALMemory.getTimestamp (%s): laser sweeps stamped by polling", exc)
            except (TypeError, ValueError):
                self._laser_timestamps = False
        return now if last_read is None else (last_read + now) / 2

    # --- the depth camera -----------------------------------------------------------
    def _depth_subscribe(self) -> str:
        with self._lock:
            if self._depth_handle is not None:
                return self._depth_handle
        handle = str(self._depth_call("subscribeCamera", SUBSCRIBER_NAME, K_DEPTH_CAMERA, K_QVGA,
                                K_DEPTH_COLORSPACE, int(round(self._depth_fps))))
        with self._lock:
            self._depth_handle = handle
        log.info("subscribed to the depth camera as %s (QVGA, %g fps)", handle, self._depth_fps)
        return handle

    def _depth_unsubscribe(self) -> None:
        with self._lock:
            handle, self._depth_handle = self._depth_handle, None
        if handle is not None:
            self._depth_call("unsubscribe", handle, timeout=1.0)

    def set_depth_rate(self, hz: float | None) -> None:
        """Map building (server/mapping/session.py) asks for a depth frame per laser sweep: the
        camera's rate goes to `hz` (ALVideoDevice.setFrameRate, at most 30) and each depth scan is
        the newest frame re-expressed by odometry in the robot frame of the last laser sweep and
        stamped with the sweep's time, so the map builder merges it with that sweep (it merges a
        depth scan only at its scan's stamp, as the sim renders one). None: the configured rate,
        and scans at their own time again (the navigator pairs them with odometry itself)."""
        if hz is not None and (isinstance(hz, bool) or not isinstance(hz, (int, float)) or not math.isfinite(hz) or hz <= 0):
            raise ValueError(f"hz must be a positive number of frames per robot second or None, got {hz!r}")
        fps = self._depth_fps_configured if hz is None else min(float(hz), 30.0)
        with self._lock:
            self._depth_fps, self._depth_for_scans = fps, hz is not None
            handle = self._depth_handle
        if handle is not None:
            try:
                self._depth_call("setFrameRate", handle, max(1, int(round(fps))))
            except BackendUnavailable as exc:   # the frames keep the old rate; the scans still pair
                log.warning("could not set the depth camera's rate to %g fps: %s", fps, exc)

    def get_depth_scan(self) -> LaserScan | None:
        """The newest frame as a scan (`_fetch_depth_scan`); while mapping, at the last laser sweep
        (`set_depth_rate`)."""
        scan = self._depth_scan_at_own_time()
        if scan is None or not self._depth_for_scans:
            return scan
        return self._depth_at_last_sweep()

    def _depth_at_last_sweep(self) -> LaserScan | None:
        """The newest frame in the robot frame of the last laser sweep, stamped with its time;
        None when the frame is more than MAPPING_FRAME_AGE_S from the sweep (no depth for it)."""
        raw, sweep = self._depth_raw, self._laser_last[2]
        if raw is None or sweep is None:
            return None
        img, camera, frame_t = raw
        if abs(sweep.stamp - frame_t) > MAPPING_FRAME_AGE_S:
            return None
        then, at_sweep = self._odometry_at(frame_t), self._odometry_at(sweep.stamp)
        if then is None or at_sweep is None:
            return None
        return image_to_scan(img, move_camera(camera, compose(inverse(at_sweep), then)), self._depth_cfg,
                             sweep.stamp)

    def _depth_scan_at_own_time(self) -> LaserScan | None:
        """The depth camera's latest frame as a scan; callers within 1/depth_fps of its time stamp get
        the same scan (the camera delivers depth_fps frames a second). When that frame is older, the
        next one is fetched in a thread of its own and the caller gets the last one (up to
        DEPTH_STALE_PERIODS frame periods old, stamped, so it is paired with the odometry of its
        time): a fetch waits for the camera (a fake's render, 40 ms at x4 under load; a 154 kB
        frame over Wi-Fi, 0.2 s), and the navigator's control loop waited with it, every cycle
        (issue 15: 4 of its 15 cycles per robot second were left at load 12, and goals dithered
        near the end). The first frame, and one older than that, are fetched by the caller."""
        if not self._has("ALVideoDevice"):
            if self._status != "ok":   # lost: say so, as every sensor method does (not a silent None)
                raise self._not_connected()
            return None
        error, self._depth_error = self._depth_error, None
        if error is not None:
            raise error                      # the background fetch's: the robot is lost (link.py counts it)
        now, cached = self.time(), self._depth_cache
        if cached is not None and self._depth_fresh(cached, now):
            return cached
        if cached is not None and now - self._depth_fetched < DEPTH_STALE_PERIODS / self._depth_fps:
            if self._depth_fetch_lock.acquire(blocking=False):   # else a fetch is already on its way
                threading.Thread(target=self._fetch_depth_in_background, name="naoqi-depth", daemon=True).start()
            return cached
        with self._depth_fetch_lock:
            now, cached = self.time(), self._depth_cache
            if cached is not None and self._depth_fresh(cached, now):   # fetched while we waited
                return cached
            return self._fetch_and_keep(now, self._depth_gen)

    def _depth_fresh(self, cached: LaserScan, now: float) -> bool:
        # by the image's own time: a frame fetched late is not kept for another period
        return now - cached.stamp < 1.0 / self._depth_fps or now - self._depth_fetched < 0.25 / self._depth_fps

    def _fetch_and_keep(self, now: float, gen: int) -> LaserScan | None:
        scan = self._fetch_depth_scan()
        if gen == self._depth_gen:           # not a frame of a connection that dropped meanwhile
            self._depth_cache, self._depth_fetched = scan, self.time()   # when it arrived
        return scan

    def _fetch_depth_in_background(self) -> None:
        """One fetch, the fetch lock taken by the caller that started it (released here)."""
        gen = self._depth_gen
        try:
            self._fetch_and_keep(self.time(), gen)
        except BackendUnavailable as exc:
            if gen == self._depth_gen:
                self._depth_error = exc
        except Exception:  # a bad frame must not end the thread silently
            log.exception("fetching a depth frame failed")
        finally:
            self._depth_fetch_lock.release()

    def _fetch_depth_scan(self) -> LaserScan | None:
        """One frame as a scan, re-expressed in the robot frame of the fetch's end by the odometry
        between the frame's time and then, and stamped then. (Re-expressing it later, at the
        control cycle's reading, saved the navigator a read per frame, but the four start-hall
        moves then drifted along the heading: 7 of 44 runs over 2 cm against 0 of 20; 2026-12-25.)"""
        handle = self._depth_subscribe()
        before = self._call("ALMotion", "getPosition", CAMERA_CHAIN, FRAME_ROBOT, True)
        # an odometry reading right at the request: the frame's time lies between the readings
        # around it (without this one the newest reading was up to a control period older than
        # the frame, and the motion since it was taken out of the frame twice: 0.05-0.1 rad when
        # turning, which marked the corridor's walls as obstacles inside it)
        self._read_odometry_raw()
        asked = self.time()   # a frame cannot be newer than the request for it: the clock offset
        try:
            image = self._depth_call("getImageRemote", handle)   # is min(asked - stamp)
        except BackendUnavailable as exc:
            if not isinstance(exc, RobotLost):   # e.g. the subscription is gone: subscribe again next time
                with self._lock:
                    self._depth_handle = None
            raise
        after = self._call("ALMotion", "getPosition", CAMERA_CHAIN, FRAME_ROBOT, True)
        if image is None:   # no frame yet (NAOqi answers None right after subscribing)
            return self._depth_cache
        try:
            img = parse_alimage(image, self._depth_sensor)
        except ValueError as exc:
            raise BackendUnavailable(f"the robot's depth camera sent an unusable image: {exc}") from None
        self.last_depth_image = img
        self._depth_call("releaseImage", handle, answer=False)
        stamp = self._robot_to_local(img.stamp, asked, self._clock, "depth")
        camera = mean_pose6d(list(before), list(after))
        self._depth_raw = (img, camera, stamp)   # for the mapping sweeps (`_depth_at_last_sweep`)
        then = self._odometry_at(stamp)
        now_odom = self._read_odometry_raw()
        now = self.time()
        if then is not None:   # the frame re-expressed in the robot frame of now (the robot moved since)
            camera, stamp = move_camera(camera, compose(inverse(now_odom), then)), now
        return image_to_scan(img, camera, self._depth_cfg, stamp)

    def _depth_call(self, method: str, *args: Any, timeout: float | None = None, answer: bool = True) -> Any:
        """An ALVideoDevice call on the depth camera's own session (depth_link.py), else on the main
        connection. `answer=False`: sent, not waited for, and its failure does not matter
        (releaseImage after getImageRemote is a no-op)."""
        try:
            if self._depth_link is None or not self._depth_own or self._status != "ok":
                return self._call("ALVideoDevice", method, *args, timeout=timeout) if answer else \
                    self._future("ALVideoDevice", method, *args)
            try:
                return self._depth_link.call(method, *args, timeout=timeout) if answer else \
                    self._depth_link.send(method, *args)
            except DepthSessionRefused as exc:
                if self._status != "ok":
                    raise
                log.warning("%s: the depth frames go on the main connection", exc)
                self._depth_own = False
                return self._depth_call(method, *args, timeout=timeout, answer=answer)
            except BackendUnavailable as exc:
                with self._lock:   # the main link was given up meanwhile: its words, not qi's
                    if self._status != "ok" and not isinstance(exc, RobotLost):
                        raise RobotLost(self._lost_in_flight(f"ALVideoDevice.{method}")) from None
                raise
        except BackendUnavailable:
            if answer:
                raise
            return None
