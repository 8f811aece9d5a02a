"""`WifiRelay`: the Wi-Fi between the laptop and the robot, as a TCP relay in front of the fake.

Why a relay and not a flag in the fake: a real drop is on the network, not in NAOqi. The robot
keeps doing what it was told (a moveTo runs on, a `move` velocity holds), its services never
hear of it, and the laptop's TCP socket stays open with nothing coming back (a black hole: TCP
notices after minutes). The relay acts that out between the two qi ends: each direction's bytes
are held for the profile's one-way latency (+ jitter) and paced to its throughput (a 153.6 kB
depth frame at 3 Mbit/s takes 0.41 s: the ~2 Hz of naoqi_driver #115); `drop(seconds)` stops
forwarding both ways for that long while every socket stays open; what was sent meanwhile is
delivered when the link is back (TCP retransmits it), unless an end has given up and closed.

    relay = WifiRelay(robot_url, WifiField(latency_s=0.008, bandwidth_mbps=3.0)).start()
    backend = NaoqiBackend(relay.url, ...)
    relay.drop(2.0)     # the robot's Wi-Fi goes silent for 2 s (wall, whatever the time scale)
"""
from __future__ import annotations

import heapq
import random
import socket
import threading
import time
from typing import Any

from robot_sim.fake_naoqi.field import WifiField

CHUNK = 16384


class WifiRelay:
    """Listens on a free loopback port (`url`) and relays every connection to `target_url`."""

    def __init__(self, target_url: str, wifi: WifiField, seed: int = 0, time_scale: float = 1.0,
                 max_connections: int | None = None) -> None:
        """`time_scale`: the fake robot's (its robot second is 1/time_scale wall s, so the link's
        latency shrinks and its throughput grows by it, as the robot's own rates do).
        `max_connections`: only the first N connections pass, each later one is closed on accept
        (a robot or network refusing a second qi session: check_robot --verify's test)."""
        host, port = target_url.removeprefix("tcp://").rsplit(":", 1)
        self._target = (host, int(port))
        self.wifi = wifi
        self._scale = float(time_scale)
        self._rng = random.Random(seed)
        self._server = socket.create_server(("127.0.0.1", 0))
        self.url = f"tcp://127.0.0.1:{self._server.getsockname()[1]}"
        self._down_until = 0.0            # monotonic s: nothing passes before this
        self._closed = threading.Event()
        self._sockets: list[socket.socket] = []
        self._lock = threading.Lock()
        # one radio: every connection's bytes share the link's throughput, per direction (two qi
        # sessions must not get twice a Wi-Fi's rate), interleaved chunk by chunk as packets are
        self._air_free_at = {"up": 0.0, "down": 0.0}
        self._max_connections, self._accepted = max_connections, 0

    def start(self) -> "WifiRelay":
        threading.Thread(target=self._accept, name="wifi-relay", daemon=True).start()
        return self

    def set_link(self, wifi: WifiField) -> None:
        """Another link from now on (e.g. the laptop plugged into the robot's cable)."""
        self.wifi = wifi

    def drop(self, seconds: float) -> None:
        """The link goes silent for `seconds` wall s from now (sockets stay open)."""
        with self._lock:
            self._down_until = max(self._down_until, time.monotonic() + float(seconds))

    def is_down(self) -> bool:
        with self._lock:
            return time.monotonic() < self._down_until

    def close(self) -> None:
        self._closed.set()
        with self._lock:
            socks, self._sockets = self._sockets, []
        for s in [self._server, *socks]:
            try:
                s.close()
            except OSError:
                pass

    def __enter__(self) -> "WifiRelay":
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- relaying -------------------------------------------------------------------
    def _accept(self) -> None:
        while not self._closed.is_set():
            try:
                client, _ = self._server.accept()
                if self._max_connections is not None and self._accepted >= self._max_connections:
                    client.close()
                    continue
                self._accepted += 1
                robot = socket.create_connection(self._target, timeout=5.0)
            except OSError:
                if self._closed.is_set():
                    return
                continue
            for s in (client, robot):
                s.settimeout(None)
                s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            with self._lock:
                self._sockets += [client, robot]
            for src, dst, air in ((client, robot, "up"), (robot, client, "down")):
                _Direction(self, src, dst, air).start()

    def _delay(self) -> float:
        """One way, wall s."""
        jitter = self._rng.uniform(0.0, self.wifi.jitter_s) if self.wifi.jitter_s else 0.0
        return (self.wifi.latency_s + jitter) / self._scale

    def bytes_per_wall_s(self) -> float:
        return self.wifi.bytes_per_s * self._scale

    def book_air(self, air: str, due: float, size: int) -> float:
        """Book the radio for `size` bytes from `due` on (after what is already booked); when
        they are through."""
        with self._lock:
            start = max(due, self._air_free_at[air])
            self._air_free_at[air] = start + size / self.bytes_per_wall_s()
            return self._air_free_at[air]


class _Direction:
    """One direction of one connection: a reader that stamps each chunk with its due time and a
    sender that sends it then, no faster than the throughput the connections share (order kept)."""

    def __init__(self, relay: WifiRelay, src: socket.socket, dst: socket.socket, air: str) -> None:
        self._relay, self._src, self._dst, self._air = relay, src, dst, air
        self._queue: list[tuple[float, int, bytes]] = []
        self._cv = threading.Condition()
        self._seq = 0
        self._eof = False

    def start(self) -> None:
        threading.Thread(target=self._read, name="wifi-read", daemon=True).start()
        threading.Thread(target=self._send, name="wifi-send", daemon=True).start()

    def _read(self) -> None:
        last_due = 0.0
        while True:
            try:
                data = self._src.recv(CHUNK)
            except OSError:
                data = b""
            if not data:
                break
            due = max(time.monotonic() + self._relay._delay(), last_due)   # jitter never reorders
            last_due = due
            with self._cv:
                heapq.heappush(self._queue, (due, self._seq, data))
                self._seq += 1
                self._cv.notify()
        with self._cv:
            self._eof = True
            self._cv.notify()

    def _send(self) -> None:
        while True:
            with self._cv:
                while not self._queue and not self._eof:
                    self._cv.wait()
                if not self._queue:
                    break
                due, _, data = heapq.heappop(self._queue)
            _sleep_until(self._relay.book_air(self._air, due, len(data)))
            while self._relay.is_down():   # the link is silent: held until it is back (TCP retransmits)
                time.sleep(0.01)
            try:
                self._dst.sendall(data)
            except OSError:
                break
        _close(self._dst)


def _sleep_until(t: float) -> None:
    left = t - time.monotonic()
    if left > 0:
        time.sleep(left)


def _close(s: Any) -> None:
    try:
        s.shutdown(socket.SHUT_WR)
    except OSError:
        pass
