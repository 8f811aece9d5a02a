"""Small helpers of the naoqi backend: plain-float conversion (qi cannot serialise numpy
scalars), `Waitable`, a qi.Future whose failures become `BackendUnavailable` with a sentence a
person understands, and `BackgroundLoop`, the backend's periodic daemon threads."""
from __future__ import annotations

import logging
import math
import threading
from typing import Any, Callable

from server.backends.base import BackendUnavailable, Pose2D

# NAOqi joint limits (Pepper), radians: NAOqi clips too, but we want the cached value true. From
# NAOqi 2.5's Pepper joints page (family/pepper_technical/joints_pep.html): HeadPitch -40.5..25.5 deg
# (Pepper's URDF, and so the sim, allows 0.6371 down); beyond |HeadYaw| 33 deg NAOqi lowers the
# pitch range further (to -35..13.5 deg at 119.5 deg), for the casing and the tablet.
JOINT_LIMITS = {"HeadYaw": (-2.0857, 2.0857), "HeadPitch": (-0.7068, 0.4451)}
JOIN_S = 2.0   # wall s a stopping loop is waited for (a call in flight is bounded by the call timeout)
log = logging.getLogger("server.backends.naoqi")


def finite(value: Any, what: str) -> float:
    """A finite plain float (qi cannot serialise numpy scalars; NaN would move a robot)."""
    f = float(value)
    if not math.isfinite(f):
        raise ValueError(f"{what} must be a finite number, got {value!r}")
    return f


class RobotLost(BackendUnavailable):
    """A call that failed because the robot is not answering (a timeout, or the link given up
    while it was on its way), not because the robot lacks the method: callers that fall back
    when a method is missing must not fall back on this."""


class Waitable:
    """A qi.Future with the backend's error translation and a Python-side callback.
    `generation`: the link's connection the call was sent on (link.py)."""

    def __init__(self, future: Any, what: str, url: str, generation: int = 0) -> None:
        self._future, self.what, self._url = future, what, url
        self.timed_out = False
        self.generation = generation

    def value(self, timeout_ms: int) -> Any:
        try:
            return self._future.value(timeout_ms)
        except RuntimeError as exc:
            where = f" at {self._url}" if self._url else ""
            if "timeout" in str(exc).lower():
                self.timed_out = True
                raise RobotLost(f"the robot{where} did not answer {self.what} within "
                                         f"{timeout_ms / 1000.0:.1f} s") from None
            raise BackendUnavailable(f"{self.what} failed on the robot{where}: {exc}") from None

    def done(self) -> bool:
        return bool(self._future.isFinished())

    def outcome(self) -> tuple[Any, str | None]:
        if self._future.hasError():
            return None, str(self._future.error())
        if self._future.isCanceled():
            return None, "canceled"
        return self._future.value(), None

    def add_callback(self, fn: Callable[["Waitable"], None]) -> None:
        self._future.addCallback(lambda _f: fn(self))


def explain(exc: BaseException, timeout_s: float) -> str:
    text = str(exc)
    if "timeout" in text.lower():
        return f"no answer within {timeout_s:.1f} s"
    return text


def close_quietly(session: Any) -> None:
    try:
        session.close()
    except RuntimeError:
        pass


def clip(v: float, limit: float) -> float:
    return max(-float(limit), min(float(limit), v))


def clip_joint(name: str, angle: float) -> float:
    lo, hi = JOINT_LIMITS.get(name, (-math.inf, math.inf))
    return min(hi, max(lo, angle))


class BackgroundLoop:
    """`body()` every `period()` wall s in a daemon thread until `stop()`: the condition
    watcher, the dead-man's feed, the robot clock's sampler. One shape for all (a stop Event
    woken at once, a bounded join); a body that raises is logged and the loop goes on, since
    these threads must outlive a bad answer from the robot. `first_wait`: sleep before the
    first body (a feed), or run it at once (a watcher). A body that returns False ends the loop
    (the reconnect thread, once the backend closes)."""

    def __init__(self, name: str, body: Callable[[], bool | None], period: Callable[[], float],
                 first_wait: bool = False) -> None:
        self.name, self._body, self._period, self._first_wait = name, body, period, first_wait
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def start(self) -> None:
        if self._thread is not None and self._thread.is_alive():
            return
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name=self.name, daemon=True)
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=JOIN_S)
        self._thread = None

    def _run(self) -> None:
        if self._first_wait and self._stop.wait(self._period()):
            return
        while not self._stop.is_set():
            try:
                if self._body() is False:
                    return
            except Exception:  # noqa: BLE001 - see the class docstring
                log.exception("%s: one round failed", self.name)
            self._stop.wait(self._period())
