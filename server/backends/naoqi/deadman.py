"""A Wi-Fi drop must not leave the robot driving on (issue 15).

NAOqi has no watchdog of its own: when the link goes silent, a moveTo runs on to its target and a
`move` velocity (the navigator's) holds until the next command, and the laptop cannot reach the
robot to stop it. So:
- where `deadman_robot.py` runs on the robot, the backend feeds it through ALMemory (the key
  `polinav/DeadmanFeed`, from a thread of its own every `deadman_timeout / 4`); when the feeds stop
  (the link is gone, or this server hangs), the robot stops its own base after `deadman_timeout`
  robot s. Its heartbeat (`polinav/DeadmanStatus`) tells the backend it runs;
- on every reconnect, `stopMove` is the first call, before the robot is used again (the goal that
  ran has been aborted with the loss; its command must not carry on), so a stop the robot did
  not confirm is sent again then;
- without the dead-man on the robot, `/health` `robot_notes` says plainly what a drop means.
"""
from __future__ import annotations

import logging
from typing import Any

from server.backends.base import BackendUnavailable
from server.backends.naoqi.util import BackgroundLoop

log = logging.getLogger("server.backends.naoqi")
FEED_KEY, STATUS_KEY = "polinav/DeadmanFeed", "polinav/DeadmanStatus"   # as deadman_robot.py
NO_DEADMAN_NOTE = ("No dead-man runs on the robot (server/backends/naoqi/deadman_robot.py, docs/naoqi.md): if the "
                   "Wi-Fi drops mid-move, the robot carries on with its last command until the link is back.")


class DeadmanPart:
    """Mixed into NaoqiBackend; uses NaoqiLink's `_call`, `_remote`, `_has`."""

    _time_scale: float
    time: Any

    def _init_deadman(self, timeout: float) -> None:
        if not 0.1 <= float(timeout) <= 10.0:
            raise ValueError(f"deadman_timeout must be within [0.1, 10] robot s, got {timeout!r}")
        self._deadman_timeout = float(timeout)
        self._feeder = BackgroundLoop("naoqi-deadman", self._feed_once,
                                      lambda: self._deadman_timeout / 4.0 / self._time_scale, first_wait=True)
        self._was_connected = False
        self._feed_n = 0
        self._beat: tuple = (None, -1e9, False)   # (heartbeat, local time read, it moved since the look before)
        self._deadman_alive_t = -1e9              # local time it was last seen running
        self.link_drops = 0

    def _connect_deadman(self, services: dict[str, Any]) -> None:
        """First thing on a connection: after a drop, stop the base."""
        if self._was_connected:
            self._remote(services["ALMotion"], "stopMove")
            self.link_drops += 1
            log.warning("reconnected to %s: stopped the base first (a command from before the drop must not "
                        "run on)", getattr(self, "robot_url", "the robot"))
        self._was_connected = True

    def _arm_deadman(self, services: dict[str, Any]) -> None:
        """Last thing on a connection (connecting takes longer than the timeout over Wi-Fi): the
        first feed, and whether the robot's dead-man answers (its heartbeat moves, read again by
        `deadman_details`)."""
        memory = services.get("ALMemory")
        if memory is None:
            return
        self._feed_n = 0
        self._remote(memory, "insertData", FEED_KEY, [self._feed_n, self._deadman_timeout])
        try:   # "alive" is only known at the next look, a robot second on
            self._beat = (self._remote(memory, "getData", STATUS_KEY)[0], self.time() - 1.0, False)
        except (RuntimeError, BackendUnavailable, TypeError, IndexError):
            self._beat = (None, self.time() - 1.0, False)   # never ran on this robot since NAOqi started

    def _start_deadman(self) -> None:
        self._feeder.start()

    def _stop_deadman(self) -> None:
        """The server's clean exit: release the robot's dead-man (it would only stop a still robot)."""
        self._feeder.stop()
        try:
            self._call("ALMemory", "insertData", FEED_KEY, [-1, self._deadman_timeout], timeout=1.0)
        except BackendUnavailable:
            pass

    def _feed_once(self) -> None:
        if not self._has("ALMemory"):
            return
        self._feed_n += 1
        try:   # bounded: a silent link blocks this feed, and the robot stops itself meanwhile
            self._call("ALMemory", "insertData", FEED_KEY, [self._feed_n, self._deadman_timeout])
        except BackendUnavailable:
            pass

    def _stop_not_confirmed(self, exc: BackendUnavailable) -> BackendUnavailable:
        """stopMove got no answer in time (or the link is down): said plainly; a reconnect stops first."""
        seen = self.time() - self._deadman_alive_t < 30.0   # as last seen (no call: the link may be silent)
        guard = (f"the robot's dead-man stops the base within {self._deadman_timeout:g} s" if seen
                 else "no dead-man was seen running on the robot: use its emergency button")
        return BackendUnavailable(f"the robot did not confirm the stop ({exc}); {guard}; the stop is sent "
                                  f"again first thing when the link is back")

    def _deadman_runs(self) -> bool:
        """The robot's dead-man wrote a heartbeat since the last look (it writes one every 0.25 s;
        looked at most once a robot second; it may be started after the server)."""
        if not self._has("ALMemory"):
            return False
        value, read_t, alive = self._beat
        if self.time() - read_t < 1.0:
            return alive
        try:   # a key never written (it never ran since NAOqi started) fails like a lost robot: both "no"
            now = self._call("ALMemory", "getData", STATUS_KEY, timeout=1.0)[0]
        except (BackendUnavailable, TypeError, IndexError):
            now = None
        alive = now is not None and value is not None and now != value
        self._beat = (now, self.time(), alive)
        if alive:
            self._deadman_alive_t = self.time()
        return alive

    def deadman_details(self) -> dict[str, Any]:
        on = self._deadman_runs()
        return {"deadman": f"on the robot, stops the base after {self._deadman_timeout:g} s of silence" if on else None,
                "link_drops": self.link_drops, "deadman_note": None if on else NO_DEADMAN_NOTE}
