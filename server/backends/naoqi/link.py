"""The qi connection of the naoqi backend: connect (with NAOqi 2.9's login where the URL asks
for it), bounded remote calls, loss detection and reconnection. The per-service parts
(motion, LEDs, speech, sensors, life, power, tablet) build on `_call` / `_future`.

Why it looks the way it does:
- every remote call is made with `_async=True` and waited for with a bounded timeout, so a hung
  or vanished robot never blocks a Flask thread;
- the session's `disconnected` signal, or `MAX_TIMEOUTS` timeouts in a row (a frozen NAOqi, a
  Wi-Fi black hole), marks the backend unavailable and wakes a reconnect thread with bounded
  exponential backoff;
- services a robot may lack (ALBattery on an old image, ALTabletService on a NAO) are optional:
  looked up once per connection, and their methods say plainly that the robot has none.
"""
from __future__ import annotations

import logging
import threading
from collections import Counter
from typing import Any

from server.backends.base import BackendHealth, BackendUnavailable
from server.backends.naoqi.auth import RobotAddress, explain_login_failure, install_login
from server.backends.naoqi.util import BackgroundLoop, RobotLost, Waitable, close_quietly, explain

log = logging.getLogger("server.backends.naoqi")

MAX_TIMEOUTS = 3  # calls in a row without an answer = the connection is lost
REQUIRED_SERVICES = ("ALMotion", "ALLeds", "ALTextToSpeech")
OPTIONAL_SERVICES = ("ALMemory", "ALVideoDevice", "ALAutonomousLife", "ALBasicAwareness",
                     "ALBackgroundMovement", "ALBattery", "ALRecharge", "ALTabletService", "ALSystem")


class NaoqiLink:
    """Session life cycle. Subclasses add `_after_connect(services)` (subscriptions, wake-up,
    Autonomous Life; returns objects to keep alive) and `_before_close()` (restore, unsubscribe)."""

    def __init__(self, address: RobotAddress, connect_timeout: float, call_timeout: float,
                 reconnect_backoff: tuple[float, float]) -> None:
        self._address = address
        self.robot_url = address.url
        self._connect_timeout, self._call_timeout = float(connect_timeout), float(call_timeout)
        self._backoff = (float(reconnect_backoff[0]), float(reconnect_backoff[1]))
        self._lock = threading.RLock()
        self._wake = threading.Condition(self._lock)
        self._session: Any = None
        self._services: dict[str, Any] = {}
        self._status, self._reason = "disconnected", "not started"
        self._reconnects, self._generation, self._timeouts = 0, 0, 0
        self._keep: list[Any] = []   # ALMemory subscribers: a dropped one unsubscribes
        self._started = self._closing = False
        self._reconnector = BackgroundLoop("naoqi-reconnect", self._reconnect_once, lambda: 0.0)
        self._delay = self._backoff[0]
        # remote calls made, by (thread name, "Service.method"): what a control cycle costs in
        # round trips (over Wi-Fi each is 20-30 ms; benchmarks/bench_naoqi_wifi.py)
        self.call_counts: Counter[tuple[str, str]] = Counter()

    # --- hooks ----------------------------------------------------------------------
    def _after_connect(self, services: dict[str, Any]) -> list[Any]:
        return []

    def _before_close(self) -> None:
        return None

    def _health_details(self) -> dict[str, Any]:
        return {}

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
        self._reconnector.start()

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
            try:
                self._before_close()
            except BackendUnavailable as exc:
                log.warning("could not restore the robot on exit: %s", exc)
        self._drop_session("shut down")
        self._reconnector.stop()
        with self._lock:
            self._started = False

    def health(self) -> BackendHealth:
        details = {"robot_url": self.robot_url, "reconnects": self._reconnects,
                   "login": self._address.login.user if self._address.login else None}
        with self._lock:
            status, reason = self._status, self._reason
        if status == "ok":
            details |= self._health_details()
        return BackendHealth(status, reason if status != "ok" else None, details)

    def services_found(self) -> list[str]:
        with self._lock:
            return sorted(self._services)

    # --- connection -----------------------------------------------------------------
    def _connect(self) -> None:
        import qi  # the backend is importable (and make_backend lazy) without qi installed

        qi.logging.setFilters("-qi.path.sdklayout")  # "No Application was created": harmless noise
        session = qi.Session()
        ms = int(self._call_timeout * 1000)
        try:
            install_login(session, self._address.login)
            session.connect(self.robot_url, _async=True).value(int(self._connect_timeout * 1000))
            services = {name: session.service(name, _async=True).value(ms) for name in REQUIRED_SERVICES}
            for name in OPTIONAL_SERVICES:
                try:
                    services[name] = session.service(name, _async=True).value(ms)
                except RuntimeError:
                    log.info("the robot at %s has no %s", self.robot_url, name)
            keep = self._after_connect(services)
        except (RuntimeError, BackendUnavailable) as exc:
            close_quietly(session)
            text = explain(exc, self._connect_timeout)
            reason = explain_login_failure(text, self._address) or \
                f"cannot reach the robot at {self.robot_url}: {text}"
            with self._lock:
                self._status, self._reason = "disconnected", reason
            raise BackendUnavailable(reason) from None
        with self._lock:
            self._session, self._services, self._keep = session, services, keep
            self._generation += 1
            generation = self._generation
            self._status, self._reason = "ok", None
        session.disconnected.connect(lambda why: self._on_disconnected(generation, str(why)))
        if not session.isConnected():  # lost between connecting and subscribing
            self._on_disconnected(generation, "disconnected while connecting")
        log.info("connected to NAOqi at %s", self.robot_url)

    def _on_disconnected(self, generation: int, why: str) -> None:
        with self._lock:
            if generation != self._generation or self._closing:
                return
            self._status = "disconnected"
            self._reason = f"lost the connection to the robot at {self.robot_url} ({why}); reconnecting"
            self._services = {}
            self._on_lost()
            self._wake.notify_all()
        log.warning("%s", self._reason)

    def _on_lost(self) -> None:
        """Called (under the lock) when the connection drops: forget per-connection state."""
        return None

    def _drop_session(self, reason: str) -> None:
        with self._lock:
            session, self._session, self._services, self._keep = self._session, None, {}, []
            self._generation += 1
            self._status, self._reason = "disconnected", reason
        if session is not None:
            close_quietly(session)

    def _reconnect_once(self) -> bool:
        """One round of the reconnect thread: wait until the link is lost, then one try, and
        after a failure a wait of the bounded exponential backoff (woken by a shutdown). False:
        the backend closes."""
        with self._lock:
            while self._status == "ok" and not self._closing:
                self._wake.wait()
            if self._closing:
                return False
        self._drop_session(self._reason or "disconnected")
        try:
            self._connect()
            with self._lock:
                self._reconnects += 1
            self._delay = self._backoff[0]
        except BackendUnavailable as exc:
            with self._lock:
                self._reason = f"{exc}; retrying in {self._delay:.1f} s"
                if self._wake.wait_for(lambda: self._closing, timeout=self._delay):
                    return False
            self._delay = min(self._delay * 2.0, self._backoff[1])
        return True

    # --- calls ----------------------------------------------------------------------
    def _call(self, service: str, method: str, *args: Any, timeout: float | None = None) -> Any:
        """A remote call with a bounded wait; any failure is BackendUnavailable with a reason."""
        return self._wait(self._future(service, method, *args), timeout)

    def _wait(self, future: Waitable, timeout: float | None = None) -> Any:
        """The answer of a call sent with `_future` (several can be on their way at once: one
        round trip for all), bounded; timeouts count towards a lost link as `_call`'s do."""
        try:
            result = future.value(int((timeout or self._call_timeout) * 1000))
        except BackendUnavailable:
            with self._lock:
                if future.timed_out:
                    self._timeouts += 1
                    if self._timeouts >= MAX_TIMEOUTS:
                        self._timeouts = 0
                        self._on_disconnected(self._generation, f"it stopped answering: {MAX_TIMEOUTS} calls "
                                                                f"in a row timed out")
                elif self._status != "ok" or self._generation != future.generation:
                    # the link was given up while this call was on its way: closing the session
                    # fails it with qi's words ("Session closed", "Socket is not connected", ...)
                    raise RobotLost(self._lost_in_flight(future.what)) from None
            raise
        self._timeouts = 0
        return result

    def _lost_in_flight(self, what: str) -> str:
        """One sentence of ours for a call the given-up link failed (under the lock)."""
        if self._closing:
            return f"the backend was shut down while {what} was on its way to the robot at {self.robot_url}"
        return f"the robot at {self.robot_url} stopped answering while {what} was on its way; reconnecting"

    def _not_connected(self) -> RobotLost:
        """The error of a call made while the link is down: why it went down, if known."""
        return RobotLost(self._reason or f"the robot at {self.robot_url} is not connected")

    def _has(self, service: str) -> bool:
        with self._lock:
            return service in self._services

    def _future(self, service: str, method: str, *args: Any) -> Waitable:
        with self._lock:
            proxy = self._services.get(service)
            if proxy is None:
                if self._status == "ok":
                    raise BackendUnavailable(f"the robot at {self.robot_url} has no {service} service")
                raise self._not_connected()
            self.call_counts[(threading.current_thread().name, f"{service}.{method}")] += 1
            generation = self._generation
        try:
            return Waitable(getattr(proxy, method)(*args, _async=True), f"{service}.{method}", self.robot_url,
                            generation)
        except (RuntimeError, AttributeError) as exc:
            raise BackendUnavailable(f"{service}.{method} failed on the robot: {exc}") from None

    def _remote(self, proxy: Any, method: str, *args: Any, timeout: float | None = None) -> Any:
        """A call on a proxy not yet published in `_services` (while connecting)."""
        return Waitable(getattr(proxy, method)(*args, _async=True), method, "").value(
            int((timeout or self._call_timeout) * 1000))

    def _subscribe(self, memory: Any, key: str, callback: Any) -> Any:
        """An ALMemory event subscription, or None where the robot has no such event."""
        if memory is None:
            return None
        try:
            sub = self._remote(memory, "subscriber", key)
            sub.signal.connect(callback)
            return sub
        except (RuntimeError, AttributeError, BackendUnavailable) as exc:
            log.info("no %s events from the robot: %s", key, exc)
            return None
