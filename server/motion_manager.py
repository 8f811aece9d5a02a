"""Motion manager: teleop (move_toward with a dead-man), relative move_to goals, stop, and
navigation goals through the Navigator — one owner of "what is the base doing", so a stop
or a teleop command always wins over whatever ran before (and says so in the goal's reason).

Every duration is robot time (`backend.time()` / `backend.sleep()`), so the sim's
--time-scale speeds everything up consistently."""
from __future__ import annotations

import logging
import math
import threading
from collections import OrderedDict
from typing import Any

from server.backends.base import Pose2D, RobotBackend, compose, wrap_angle as wrap
from server.goals import Goal

log = logging.getLogger("polinav.motion")
MOVE_TO_POLL_S = 0.1          # robot seconds between move_to progress updates
ARRIVED_M, ARRIVED_RAD = 0.02, math.radians(1.0)  # move_to reached: the contract's <= 2 cm, <= 1 deg
KEEP_GOALS = 500              # finished goals kept for GET /navigation/goals/{id}


class MotionManager:
    """Arbitrates teleop, move_to and navigation over one RobotBackend (thread-safe)."""

    def __init__(self, backend: RobotBackend, navigator: Any | None = None, deadman_s: float = 0.5) -> None:
        self.backend, self.navigator, self.deadman_s = backend, navigator, deadman_s
        self._lock = threading.RLock()
        self._goals: OrderedDict[str, Goal] = OrderedDict()
        self._active: Goal | None = None            # the move_to or navigate goal running now
        self._teleop_deadline: float | None = None  # robot time at which teleop stops by itself
        self._wake = threading.Event()
        self._closed = threading.Event()
        self._watchdog = threading.Thread(target=self._deadman_loop, name="deadman", daemon=True)
        self._watchdog.start()

    # --- queries ------------------------------------------------------------------------
    @property
    def mode(self) -> str:
        with self._lock:
            goal = self._active
            if goal is not None and goal.is_active:
                return "navigating" if goal.kind == "navigate" else "move_to"
            return "teleop" if self._teleop_deadline is not None else "idle"

    def active_goal(self) -> Goal | None:
        with self._lock:
            goal = self._active
            return goal if goal is not None and goal.is_active else None

    def get_goal(self, goal_id: str) -> Goal | None:
        with self._lock:
            return self._goals.get(goal_id)

    # --- commands -----------------------------------------------------------------------
    def move_toward(self, vx: float, vy: float, wz: float) -> None:
        """Teleop velocity (fractions); preempts any goal; stops by itself after deadman_s."""
        with self._lock:
            self._cancel_active("canceled by a teleoperation command")
            self.backend.move_toward(vx, vy, wz)
            stopping = vx == 0.0 and vy == 0.0 and wz == 0.0
            self._teleop_deadline = None if stopping else self.backend.time() + self.deadman_s
        self._wake.set()

    def move_to(self, x: float, y: float, theta: float) -> Goal:
        """A straight relative move (ALMotion.moveTo), run as a goal of kind move_to."""
        with self._lock:
            self._cancel_active("preempted by a new move_to goal")
            self._teleop_deadline = None
            start = self.backend.get_robot_position()
            end = compose(start, Pose2D(x, y, theta))
            goal = Goal(kind="move_to", target={"x": x, "y": y, "theta": theta, "frame": "robot",
                                                "map_x": end.x, "map_y": end.y, "map_theta": end.theta},
                        path=[[start.x, start.y], [end.x, end.y]])
            goal.update(distance_remaining=math.hypot(x, y), eta_s=self._eta(math.hypot(x, y), theta))
            self._remember(goal)
            try:
                self.backend.move_to(x, y, theta)
            except Exception as exc:      # e.g. BackendUnavailable: the goal must not stay pending
                goal.finish("aborted", f"the robot did not accept the move: {exc}")
                raise
            goal.update(status="active")
            self._active = goal
        threading.Thread(target=self._run_move_to, args=(goal, start, end), name=f"move_to-{goal.id}",
                         daemon=True).start()
        return goal

    def navigate(self, pose: Pose2D, target: dict[str, Any]) -> Goal:
        """A map-frame goal through the Navigator. NoPath propagates at once and then nothing
        has changed (a running teleop or move_to goes on); else it preempts whatever ran."""
        if self.navigator is None:
            raise RuntimeError("no navigator")
        with self._lock:   # the dead-man takes this lock too: it cannot stop the new goal
            previous = self._active if self._active is not None and self._active.is_active else None
            goal = self.navigator.go_to_pose(pose, Goal(kind="navigate", target=target))
            if previous is not None and previous is not goal:
                previous.finish("canceled", f"preempted by navigation goal {goal.id}")
            if self._teleop_deadline is not None or (previous is not None and previous.kind == "move_to"):
                self.backend.stop_move()   # end the moveTo / teleop velocity; the navigator drives next cycle
            self._teleop_deadline = None
            self._remember(goal)
            self._active = goal
        return goal

    def cancel(self, goal_id: str, reason: str = "canceled by the client") -> Goal | None:
        """Cancel one goal (if it is the active one the robot stops)."""
        with self._lock:
            goal = self._goals.get(goal_id)
            if goal is None:
                return None
            if goal is self._active and goal.is_active:
                self._cancel_active(reason)
            else:
                goal.finish("canceled", reason)
            return goal

    def stop(self, reason: str = "stopped by /motion/stop") -> None:
        """Everything stops now: teleop, move_to, navigation."""
        with self._lock:
            self._cancel_active(reason)
            self._teleop_deadline = None
            self.backend.stop_move()

    def shutdown(self) -> None:
        self._closed.set()
        self._wake.set()
        try:
            self.stop("the server is shutting down")
        except Exception:  # the backend may already be gone
            log.debug("stop at shutdown failed", exc_info=True)

    # --- internals ----------------------------------------------------------------------
    def _remember(self, goal: Goal) -> None:
        self._goals[goal.id] = goal
        while len(self._goals) > KEEP_GOALS:
            self._goals.popitem(last=False)

    def _cancel_active(self, reason: str) -> None:
        goal, self._active = self._active, None
        if goal is None or not goal.is_active:
            return
        goal.finish("canceled", reason)
        if goal.kind == "navigate" and self.navigator is not None:
            self.navigator.cancel_task(reason)
        self.backend.stop_move()

    def _eta(self, dist: float, dth: float) -> float:
        cfg = self.backend.get_move_config()
        return dist / max(cfg.max_vel_xy, 1e-3) + abs(dth) / max(cfg.max_vel_theta, 1e-3)

    def _run_move_to(self, goal: Goal, start: Pose2D, end: Pose2D) -> None:
        try:
            self._follow_move_to(goal, end)
        except Exception as exc:  # the robot was lost mid-move: the goal must not stay active
            log.warning("move_to %s failed: %s", goal.id, exc)
            goal.finish("aborted", f"the robot became unavailable: {exc}")
        with self._lock:
            if self._active is goal:
                self._active = None

    def _follow_move_to(self, goal: Goal, end: Pose2D) -> None:
        t0 = self.backend.time()
        while goal.is_active and not self._closed.is_set():
            self.backend.sleep(MOVE_TO_POLL_S)
            pose = self.backend.get_robot_position()
            dist = math.hypot(end.x - pose.x, end.y - pose.y)
            dth = wrap(end.theta - pose.theta)
            goal.update(distance_remaining=dist, elapsed_s=self.backend.time() - t0, eta_s=self._eta(dist, dth))
            if not self.backend.move_is_active():
                break
        if not goal.is_active:
            return
        pose = self.backend.get_robot_position()
        dist, dth = math.hypot(end.x - pose.x, end.y - pose.y), abs(wrap(end.theta - pose.theta))
        goal.update(distance_remaining=dist, elapsed_s=self.backend.time() - t0)
        if dist <= ARRIVED_M and dth <= ARRIVED_RAD:
            goal.finish("succeeded")
        else:
            why = self.backend.last_stop_reason() or "the base stopped before the target"
            goal.finish("aborted", f"{why} ({dist:.2f} m and {math.degrees(dth):.0f} deg short of the target)")

    def _deadman_loop(self) -> None:
        """Stop teleop when no command came within deadman_s robot seconds. Sleeps until the
        deadline (no polling while idle)."""
        while not self._closed.is_set():
            with self._lock:
                deadline = self._teleop_deadline
            if deadline is None:
                self._wake.wait()
                self._wake.clear()
                continue
            try:
                remaining = deadline - self.backend.time()
                if remaining > 0:
                    self.backend.sleep(min(remaining, self.deadman_s))
                    continue
                with self._lock:
                    if self._teleop_deadline is not None and self.backend.time() >= self._teleop_deadline:
                        self._teleop_deadline = None
                        self.backend.stop_move()
                        log.info("dead-man: no teleop command within %.2f s, stopped", self.deadman_s)
            except Exception:  # a lost robot must not kill the watchdog
                log.warning("dead-man watchdog error", exc_info=True)
                self._closed.wait(0.2)
