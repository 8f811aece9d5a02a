"""The robot's clock seen from the server, and how late its stamped data arrives.

NAOqi stamps laser sweeps (`ALMemory.getTimestamp`) and depth frames (ALImage [4], [5]) on the
robot's clock. Mapping a stamp onto the server's clock by the smallest (request time - stamp)
seen (`depth.ClockOffset`) takes the data's age for clock offset: a camera's pipeline latency,
a frame late over Wi-Fi, or a fake robot whose sim fell behind real time all make data look
newer than it is, and the odometry paired with it is then the wrong one (a turning robot
smears every wall by lag x turn rate; at start-up, 0.2 robot s made the localiser 6-97 cm off).

So the clock is sampled on its own: insert a value into ALMemory (`insertData`) and read the
time stamp NAOqi gave it (`getTimestamp`); the insert happened between the local times before
and after its call. The offset of the tightest recent bracket wins, as NTP does; a sample that
does not overlap the newest one means the robot's clock jumped (a sim that fell behind and
re-anchored, an NTP step on the robot) and older samples are not used. The server's own clock
(monotonic, x time scale) stays the control clock: the robot's wall clock may step."""
from __future__ import annotations

import itertools
import logging
import statistics
import threading
from collections import deque
from dataclasses import dataclass
from typing import Any

from server.backends.base import BackendUnavailable
from server.backends.naoqi.util import BackgroundLoop, RobotLost

log = logging.getLogger("server.backends.naoqi")

PROBE_KEY = "polinav/ClockProbe"
LASER_PROBE_KEY = "polinav/ClockProbeLaser"   # the sample sent with each laser read (sensors.py)
SAMPLE_PERIOD_S = 0.5    # robot s between two samples of the sampler thread: it only keeps the clock's
                         # rate (every stamp gets a sample of its own); each costs 2 round trips
RESAMPLE_AFTER_S = 0.0   # robot s: a stamp waits for a sample newer than its data's request (see _robot_to_local)


@dataclass(frozen=True)
class ClockSample:
    local: float     # midpoint of the bracket (server time)
    rtt: float       # width of the bracket (server time)
    offset: float    # robot time - server time

    def agrees(self, other: "ClockSample", slack: float) -> bool:
        return abs(self.offset - other.offset) <= 0.5 * (self.rtt + other.rtt) + slack


class RobotClock:
    """robot time <-> server time from bracketed samples (`add`), and the robot clock's rate."""

    def __init__(self, window_s: float = 1.0, slack_s: float = 0.002, history_s: float = 10.0) -> None:
        self.window_s, self.slack_s, self.history_s = window_s, slack_s, history_s
        self._samples: deque[ClockSample] = deque(maxlen=64)
        self._history: deque[ClockSample] = deque(maxlen=256)   # for the rate
        self._ages: dict[str, deque[float]] = {}
        self._lock = threading.Lock()

    def reset(self) -> None:
        with self._lock:
            self._samples.clear()
            self._history.clear()
            self._ages.clear()

    def add(self, before: float, after: float, robot_t: float) -> None:
        """One sample: the robot's clock read `robot_t` between server times before and after."""
        s = ClockSample(0.5 * (before + after), max(after - before, 0.0), robot_t - 0.5 * (before + after))
        with self._lock:
            self._samples.append(s)
            while self._samples and self._samples[0].local < s.local - self.window_s:
                self._samples.popleft()
            self._history.append(s)
            while self._history and self._history[0].local < s.local - self.history_s:
                self._history.popleft()

    def offset(self) -> float | None:
        """robot - server, from the tightest sample of the recent ones that agree with the newest."""
        with self._lock:
            if not self._samples:
                return None
            newest = self._samples[-1]
            ok = [o for o in self._samples if o.agrees(newest, self.slack_s)]
            return min(ok, key=lambda o: o.rtt).offset

    def newest(self) -> float | None:
        """Server time of the newest sample."""
        with self._lock:
            return self._samples[-1].local if self._samples else None

    def local(self, robot_stamp: float) -> float | None:
        off = self.offset()
        return None if off is None else robot_stamp - off

    def rate(self) -> float | None:
        """How fast the robot's clock ran against the server's time model over the last
        `history_s` (1.0 on a robot; below 1 a fake robot whose sim falls behind real time x N)."""
        with self._lock:
            h = list(self._history)
        if len(h) < 4 or h[-1].local - h[0].local < 0.5 * self.history_s:
            return None
        return 1.0 + (h[-1].offset - h[0].offset) / (h[-1].local - h[0].local)

    def note_age(self, what: str, age: float) -> None:
        """How old a piece of stamped data was when it reached the server (robot s)."""
        with self._lock:
            self._ages.setdefault(what, deque(maxlen=32)).append(age)

    def ages(self) -> dict[str, float]:
        with self._lock:
            return {k: round(statistics.median(v), 3) for k, v in self._ages.items() if v}


class RobotClockPart:
    """The backend's clock samples (one insertData + getTimestamp each): every SAMPLE_PERIOD_S by a
    thread of their own, and before a stamp is mapped when the newest is older than RESAMPLE_AFTER_S."""
    _time_scale: float
    _status: str

    def _init_clock(self) -> None:
        self._robot_clock = RobotClock()
        self._clock_probes = True        # False: this robot has no usable ALMemory time stamps
        self._clock_counter = itertools.count(1)
        self._clock_sampling = threading.Lock()
        self._clock_sampler = BackgroundLoop("naoqi-clock", self._sample_clock_quietly,
                                             lambda: SAMPLE_PERIOD_S / self._time_scale)

    def _sample_clock_quietly(self) -> None:
        """The sampler thread's sample (the stamps' offset and the clock's rate)."""
        if not self._clock_probes or self._status != "ok":
            return
        try:
            self.sample_robot_clock()
        except BackendUnavailable:
            pass   # the link's own loss detection reports it
        except Exception:  # the watcher must outlive a bad answer
            log.exception("sampling the robot's clock failed")

    def sample_robot_clock(self) -> bool:
        """One bracketed sample of the robot's clock; False if the robot gives none."""
        if not self._has("ALMemory"):
            return False
        with self._clock_sampling:   # one at a time: each insert must be read back as its own
            return self._probe_finish(*self._probe_send(PROBE_KEY))

    def _probe_send(self, key: str) -> tuple[str, float, int, Any]:
        """Send the insert of a clock sample, not waiting for it: it can share a round trip with
        other calls (the laser sweep's, sensors.py); `_probe_finish` waits for it and reads its stamp."""
        n = next(self._clock_counter)
        return key, self.time(), n, self._future("ALMemory", "insertData", key, n)

    def _probe_finish(self, key: str, before: float, n: int, insert: Any) -> bool:
        self._wait(insert)
        after = self.time()
        try:
            value, sec, usec = self._call("ALMemory", "getTimestamp", key)
        except BackendUnavailable as exc:
            if isinstance(exc, RobotLost):
                raise
            self._clock_probes = False
            log.info("no ALMemory.getTimestamp (%s): robot stamps mapped by their smallest age", exc)
            return False
        robot_t = float(sec) + float(usec) * 1e-6
        if robot_t <= 0:
            self._clock_probes = False
            log.info("ALMemory does not stamp inserted data: robot stamps mapped by their smallest age")
            return False
        if value != n:   # someone else wrote the key in between
            return False
        self._robot_clock.add(before, after, robot_t)
        return True

    def _robot_to_local(self, robot_stamp: float, asked: float, fallback: Any, what: str,
                        requested: float | None = None) -> float:
        """A robot stamp on the server's clock, `asked` the local time the data was asked for.
        The clock is sampled again first unless a sample is newer than the request (another
        thread's): a robot clock that jumped since the last sample (a sim that fell behind) would
        put the data up to the jump too early, paired with the odometry of before it, and the
        tightest bracket comes from a sample taken right there. Sampling less was tried
        (test_naoqi_nav's four short moves, localised - odometry at most): 0.4-1.8 cm with a sample
        per stamp (3 runs), 1.3-1.5 cm with samples up to 0.25 robot s old (2), 2.7 cm with the
        watcher's alone (1, a failure). A sample per stamp cost the control loop 2 round trips a
        laser sweep (issue 15: over Wi-Fi 40-60 robot ms a cycle); a sampler thread every 0.15 robot s
        instead, with stamps waiting for a sample only past 0.5 s, was tried (2026-12-25): 3 of 20
        runs of the four moves failed (2.1-2.7 cm along the heading) where per-stamp sampling
        passed 8 of 8 (at most 1.5 cm): the fake's clock drifts under load. So a stamp still waits
        for a sample newer than its data's request, and the laser read sends its sample's insert
        with the values (`requested`: the time they were asked for), so it costs
        one round trip more, not two. The sampler thread keeps the clock's rate. Data cannot be
        newer than its request
        (clamped: the clock jumped between the stamp and the sample). Without a usable robot
        clock (or on another time base, > 30 s off): `fallback`, the smallest age seen (a
        ClockOffset)."""
        newest = self._robot_clock.newest()
        since = asked if requested is None else requested   # a sample sent with the data's request counts
        if self._clock_probes and (newest is None or since - newest > RESAMPLE_AFTER_S):
            self._sample_for_stamp()
        t = self._robot_clock.local(robot_stamp)
        if t is not None and abs(t - asked) <= 30.0:
            fallback.local(robot_stamp, asked)     # kept warm, should the clock samples stop
            t = min(t, asked)
        else:
            t = fallback.local(robot_stamp, asked)
        self._robot_clock.note_age(what, asked - t)
        return t

    def _sample_for_stamp(self) -> None:
        try:
            self.sample_robot_clock()
        except BackendUnavailable:
            if not self._has("ALMemory"):
                raise

    def timing_details(self) -> dict[str, Any]:
        """For /health: the robot clock's rate and how old the stamped data is on arrival."""
        rate = self._robot_clock.rate()
        out: dict[str, Any] = {"robot_clock_rate": None if rate is None else round(rate, 3),
                               "data_age_s": self._robot_clock.ages()}
        notes = []
        if rate is not None and rate < 0.9:
            notes.append(f"The robot's clock ran at {rate:.2f} x the server's time model over the last "
                         f"{self._robot_clock.history_s:g} s: the robot (a fake robot's sim) is behind "
                         "real time, so the server works from its time stamps.")
        late = {k: v for k, v in out["data_age_s"].items() if v > 0.3}
        if late:
            notes.append("Sensor data reaches the server late (" + ", ".join(f"{k} {v:.2f} s" for k, v in late.items())
                         + " old on arrival; Wi-Fi?): obstacles are seen late; use Ethernet for navigation.")
        out["timing_notes"] = notes
        return out
