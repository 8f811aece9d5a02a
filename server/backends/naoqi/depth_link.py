"""The depth camera's own qi session (issue 15). A QVGA depth frame is 153.6 kB, and on the
backend's one connection every answer queued behind one waited for it: `getRobotPosition` over
the building's Wi-Fi took 23 ms at most without the stream and 229 ms with it. On a session of
its own the frames travel on their own TCP connection, and the network interleaves their packets
with the control loop's small answers.

The session follows the main link's connection (link.py): it is opened by the first depth call
after the main link (re)connected, and closed when the main link drops or shuts down, or when one
of its own calls fails (the next call opens it again). It never decides that the robot is lost:
the main link does, with its watcher and its timeouts, and a call the main link cannot make
(disconnected) is not tried here. If the robot refuses a second session while the main link is
up, `DepthSessionRefused` says so and the backend sends the depth calls on the main connection."""
from __future__ import annotations

import logging
import threading
from collections import Counter
from typing import Any

from server.backends.base import BackendUnavailable
from server.backends.naoqi.auth import RobotAddress, explain_login_failure, install_login
from server.backends.naoqi.util import Waitable, close_quietly, explain

log = logging.getLogger("server.backends.naoqi")
SERVICE = "ALVideoDevice"


class DepthSessionRefused(BackendUnavailable):
    """The depth camera's session could not be opened."""


class DepthSession:
    """ALVideoDevice on a qi session of its own: `call(method, *args)`, `send` (not waited for)."""

    def __init__(self, address: RobotAddress, connect_timeout: float, call_timeout: float,
                 call_counts: Counter[tuple[str, str]]) -> None:
        self._address, self.robot_url = address, address.url
        self._connect_timeout, self._call_timeout = connect_timeout, call_timeout
        self._counts = call_counts
        self._lock = threading.Lock()        # the fields below; never held while waiting on the robot
        self._opening = threading.Lock()     # one connect at a time
        self._session: Any = None
        self._video: Any = None
        self._epoch = 0                      # bumped by close(): an open that overlapped it is dropped

    def call(self, method: str, *args: Any, timeout: float | None = None) -> Any:
        """A bounded call; a failure closes the session (the next call opens a new one)."""
        waitable, epoch = self._send(method, *args)
        try:
            return waitable.value(int((timeout or self._call_timeout) * 1000))
        except BackendUnavailable:
            self.close(epoch)
            raise

    def send(self, method: str, *args: Any) -> None:
        """A call whose answer does not matter (releaseImage)."""
        self._send(method, *args)

    def close(self, epoch: int | None = None, wait: bool = False) -> None:
        """Drop the session (of `epoch` only, if given). Not waiting by default: the main link
        calls this under its lock, and a stop must never wait behind it."""
        with self._lock:
            if epoch is not None and epoch != self._epoch:
                return
            session, self._session, self._video = self._session, None, None
            self._epoch += 1
        if session is None:
            return
        if wait:
            close_quietly(session)
        else:
            threading.Thread(target=close_quietly, args=(session,), name="naoqi-depth-close", daemon=True).start()

    def _send(self, method: str, *args: Any) -> tuple[Waitable, int]:
        video, epoch = self._open()
        what = f"{SERVICE}.{method}"
        self._counts[(threading.current_thread().name, what + " (depth session)")] += 1
        try:
            return Waitable(getattr(video, method)(*args, _async=True), what, self.robot_url), epoch
        except (RuntimeError, AttributeError) as exc:
            self.close(epoch)
            raise BackendUnavailable(f"{what} failed on the robot at {self.robot_url}: {exc}") from None

    def _open(self) -> tuple[Any, int]:
        with self._lock:
            if self._video is not None:
                return self._video, self._epoch
        with self._opening:
            with self._lock:
                if self._video is not None:   # opened by another thread meanwhile
                    return self._video, self._epoch
                epoch = self._epoch
            session, video = self._connect()
            with self._lock:
                if epoch != self._epoch:      # the main link dropped while this one connected
                    close_quietly(session)
                    raise BackendUnavailable(f"the connection to the robot at {self.robot_url} was "
                                             "dropped while the depth camera's session opened")
                self._session, self._video = session, video
            session.disconnected.connect(lambda _why: self.close(epoch))
            log.info("the depth camera has a qi session of its own to %s", self.robot_url)
            return video, epoch

    def _connect(self) -> tuple[Any, Any]:
        import qi

        session = qi.Session()
        try:
            install_login(session, self._address.login)
            session.connect(self.robot_url, _async=True).value(int(self._connect_timeout * 1000))
            video = session.service(SERVICE, _async=True).value(int(self._call_timeout * 1000))
        except (RuntimeError, ValueError) as exc:
            close_quietly(session)
            text = explain(exc, self._connect_timeout)
            reason = explain_login_failure(text, self._address) or text
            raise DepthSessionRefused(f"could not open a second qi session to the robot at {self.robot_url} "
                                      f"for the depth camera: {reason}") from None
        return session, video
