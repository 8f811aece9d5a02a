"""Background threads of a session: the goal follower and the reconnect watcher.

They poll over their own HTTP client (a `requests.Session` is not meant to be shared between
threads) and report through callbacks, so the chat prompt never blocks on the robot and the
visitor can say "stop" while it moves.
"""
from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from typing import Any, Callable

from dialogue.robot_client import FINAL_STATUSES, ApiError, RobotClient, RobotUnavailable


@dataclass
class RobotTiming:
    follow_poll_wall_s: float = 0.1
    progress_every_wall_s: float = 1.5
    reconnect_initial_wall_s: float = 0.5
    reconnect_max_wall_s: float = 8.0
    log_pose_every_wall_s: float = 0.5
    http_timeout_s: float = 3.0
    replay_politeness_on_reconnect: bool = True
    reset_state_on_start: bool = True


class GoalFollower(threading.Thread):
    """Follows one goal until it is final; `cancel()` makes it exit silently (superseded)."""

    def __init__(self, client: RobotClient, goal_id: str, timing: RobotTiming,
                 on_progress: Callable[[dict[str, Any]], None],
                 on_final: Callable[[dict[str, Any]], None],
                 on_lost: Callable[[str], None],
                 on_pose: Callable[[dict[str, Any]], None] | None = None) -> None:
        super().__init__(name=f"follow-{goal_id}", daemon=True)
        self.client, self.goal_id, self.timing = client, goal_id, timing
        self.on_progress, self.on_final, self.on_lost, self.on_pose = on_progress, on_final, on_lost, on_pose
        self._cancel = threading.Event()

    def cancel(self) -> None:
        self._cancel.set()

    @property
    def canceled(self) -> bool:
        return self._cancel.is_set()

    def run(self) -> None:
        last_progress = last_pose = 0.0
        while not self._cancel.is_set():
            try:
                goal = self.client.goal(self.goal_id)
                now = time.monotonic()
                if self.on_pose and now - last_pose >= self.timing.log_pose_every_wall_s:
                    last_pose = now
                    self.on_pose(self.client.robot())
            except RobotUnavailable as exc:
                if not self._cancel.is_set():
                    self.on_lost(exc.message)
                return
            except ApiError as exc:   # e.g. the goal vanished: report it as aborted
                goal = {"id": self.goal_id, "status": "aborted", "reason": exc.message}
            if self._cancel.is_set():
                return
            if goal["status"] in FINAL_STATUSES:
                self.on_final(goal)
                return
            if now - last_progress >= self.timing.progress_every_wall_s:
                last_progress = now
                self.on_progress(goal)
            self._cancel.wait(self.timing.follow_poll_wall_s)


class ReconnectWatcher(threading.Thread):
    """While the server is away, checks /health with exponential backoff; calls back once up."""

    def __init__(self, client: RobotClient, timing: RobotTiming,
                 on_up: Callable[[], bool]) -> None:
        super().__init__(name="reconnect", daemon=True)
        self.client, self.timing, self.on_up = client, timing, on_up
        self._stop = threading.Event()

    def stop(self) -> None:
        self._stop.set()

    def run(self) -> None:
        delay = self.timing.reconnect_initial_wall_s
        while not self._stop.wait(delay):
            if self.client.is_connected() and self.on_up():
                return
            delay = min(delay * 2, self.timing.reconnect_max_wall_s)
