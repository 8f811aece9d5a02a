"""The navigator: one goal at a time with Nav2 NavigateToPose's life cycle.

One control thread (robot time, ~15 Hz) does, each cycle: read odometry and the latest scan,
update the localizer and the costmap's obstacle layer, then — if a goal is active — one step of
the path follower. The step runs under the navigator's lock and `cancel_task` takes the same
lock, so after a cancel returns no velocity command can slip out. The robot is driven only
through `RobotBackend` (move / stop_move / get_robot_position / get_scan / get_move_config /
time / sleep), so the same code drives the sim and a real Pepper."""
from __future__ import annotations

import logging
import math
import threading
from collections import deque

from server.backends.base import LaserScan, Pose2D, RobotBackend
from server.goals import Goal
from server.navigation.config import NavConfig
from server.navigation.controller import PathFollower
from server.navigation.costmap import Costmap
from server.navigation.localizer import Localizer
from server.navigation.map_io import OccupancyGrid
from server.navigation.planner import GlobalPlanner, NoPath, Plan
from server.navigation.recovery import Recovery, RecoveryConfig

__all__ = ["Navigator", "NoPath", "Plan"]
log = logging.getLogger(__name__)
BRACKET_SLACK_S = 1e-3   # robot s: an odometry read this much wider than the tightest is still taken


class Navigator:
    def __init__(self, backend: RobotBackend, grid: OccupancyGrid, config: NavConfig | None = None) -> None:
        self.backend = backend
        self.grid = grid
        self.config = config or NavConfig.load()
        self._costmap = Costmap(grid, self.config.costmap)
        self.planner = GlobalPlanner(self.config.planner)
        self.localizer = Localizer(grid, self.config.localizer)
        self.follower = PathFollower(self.config.controller, self.config.planner.path_spacing)
        self._lock = threading.RLock()
        self._plan_lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._goal: Goal | None = None
        self._target: Pose2D | None = None
        self._t0 = 0.0
        self._blocked_tries = 0
        self._next_replan_t = 0.0
        self._best_remaining = math.inf
        self._best_t = 0.0
        self._last_scan_stamp: float | None = None
        self._last_depth_stamp: float | None = None
        self._last_obstacle_t = -math.inf
        # readings of the last ~4 robot s at 15 Hz: a depth frame over Wi-Fi is 1.2-1.6 s old on arrival
        self._odom_history: deque[tuple[float, Pose2D]] = deque(maxlen=64)
        self._bracket = math.inf   # robot s: the tightest recent clock bracket of an odometry read
        self.last_scan = None      # the obstacle-layer scan last used (for /map.png)
        self.cycles = 0
        self._lateness = 0.0   # robot s a sleep typically overshoots (see _pace)
        self._recovery: Recovery | None = None
        self._recovery_log: str | None = None   # what the goal's recovery did

    # --- life cycle ---------------------------------------------------------------------
    def start(self) -> None:
        """Start the control thread; the localizer starts at the odometry pose. Idempotent."""
        if self._thread is not None and self._thread.is_alive():
            return
        if not self.localizer.initialized:
            odom = self.backend.get_robot_position()
            self.localizer.set_initial_pose(odom, odom)
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name="navigator", daemon=True)
        self._thread.start()

    def shutdown(self) -> None:
        self.cancel_task("the navigator shut down")
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
            self._thread = None

    def set_initial_pose(self, pose: Pose2D, std_xy: float | None = None, std_theta: float | None = None) -> None:
        """Tell the localizer where the robot is (Nav2's setInitialPose / RViz's 2D pose estimate)."""
        self.localizer.set_initial_pose(pose, self.backend.get_robot_position(), std_xy, std_theta)

    # --- queries ----------------------------------------------------------------------
    def get_pose(self) -> Pose2D:
        return self.localizer.pose(self.backend.get_robot_position())

    def costmap(self) -> Costmap:
        return self._costmap

    def current_goal(self) -> Goal | None:
        return self._goal

    def is_task_complete(self) -> bool:
        goal = self._goal
        return goal is None or not goal.is_active

    def get_feedback(self) -> dict | None:
        goal = self._goal
        return goal.as_dict() if goal is not None else None

    def plan(self, goal: Pose2D, start: Pose2D | None = None) -> Plan:
        """A route from `start` (default: the localized pose) to `goal`; NoPath at once."""
        start = start if start is not None else self.get_pose()
        with self._plan_lock:
            return self.planner.plan(self._costmap, (start.x, start.y), (goal.x, goal.y))

    # --- goals --------------------------------------------------------------------------
    def go_to_pose(self, pose: Pose2D, goal: Goal) -> Goal:
        """Plan (NoPath propagates; nothing starts), preempt the active goal, run async."""
        if not math.isfinite(pose.theta):
            raise NoPath("the goal orientation is not a finite number")
        plan = self.plan(pose)
        with self._lock:
            previous = self._goal
            if previous is not None and previous is not goal and previous.is_active:
                previous.finish("canceled", f"preempted by {goal.id}")
            now = self.backend.time()
            self._goal, self._target, self._t0 = goal, pose, now
            self._blocked_tries, self._next_replan_t = 0, now
            self._best_remaining, self._best_t = plan.length_m, now
            self.follower.set_path(plan.path, pose.theta)
            self._recovery, self._recovery_log = None, None
            goal.update(status="active", path=[list(p) for p in plan.path], distance_remaining=plan.length_m,
                        elapsed_s=0.0, eta_s=self._eta(plan.length_m))
        return goal

    def cancel_task(self, reason: str = "canceled by request") -> Goal | None:
        with self._lock:
            goal = self._goal
            self._goal = None
            if goal is not None and goal.is_active:
                goal.finish("canceled", reason)
                self.backend.stop_move()
                return goal
            return None

    # --- the loop ---------------------------------------------------------------------
    def _run(self) -> None:
        period = 1.0 / self.config.controller.frequency_hz
        next_t = self.backend.time()
        try:
            while not self._stop.is_set():
                try:
                    # the scan first: a sweep is then (almost) never newer than the odometry it is
                    # paired with, so no second odometry read is needed for it (over Wi-Fi each
                    # read is a 20-30 ms round trip; issue 15: 9 reads a cycle starved the loop)
                    scan = self._read_scan()
                    now, odom = self._read_odometry()
                    self._sense(now, odom, scan)
                    with self._lock:
                        if self._goal is not None and self._goal.is_active:
                            self._control(self._goal, now, odom)
                    self.cycles += 1
                except Exception as exc:  # never let the thread die with the robot moving
                    log.exception("navigation cycle failed")
                    self._abort(f"navigation failed: {exc}")
                    self._stop.wait(0.05)
                next_t = self._pace(next_t + period, period)
        finally:
            self._hold(None)

    def _hold(self, until: float | None) -> None:
        """Lockstep (`controller.lockstep`): a sim may not run past `until` before this thread
        calls again, so a starved loop slows the sim instead of letting the robot run on with a
        stale command (at x15 on a loaded machine: 0.5-2 robot s stalls). A real robot ignores it."""
        if self.config.controller.lockstep:
            try:
                self.backend.pace(until)
            except Exception:   # a failed backend must not kill the loop (it lapses by its lease)
                log.exception("backend.pace failed")

    def _read_odometry(self) -> tuple[float, Pose2D]:
        """Odometry and the robot time it belongs to. The robot moves between two calls (a sim
        at 15x steps ~20 times while this thread waits for the GIL), and an odometry reading
        paired with an earlier time makes the localizer lag the robot by that much motion
        (7 cm at 0.35 m/s); so the read is bracketed by two clock reads and its midpoint is the
        stamp. A bracket much wider than the tightest recent one (the sim stepped, the thread
        waited for the CPU) is tried again, up to 3 times, the tightest winning; one as tight as
        usual is taken at once, so a robot whose every call is a network round trip is asked
        once a cycle (issue 15: three tries each time were 3-9 reads a cycle over Wi-Fi)."""
        best: tuple[float, float, Pose2D] | None = None
        for _ in range(3):
            t0 = self.backend.time()
            odom = self.backend.get_robot_position()
            t1 = self.backend.time()
            width = t1 - t0
            if best is None or width < best[0]:
                best = (width, 0.5 * (t0 + t1), odom)
            # the tightest bracket follows a slower link up slowly, a faster one at once
            self._bracket = width if width < self._bracket else self._bracket + 0.05 * (width - self._bracket)
            if width <= 1.5 * self._bracket + BRACKET_SLACK_S:
                break
        return best[1], best[2]

    def _pace(self, next_t: float, period: float) -> float:
        """Sleep until robot time `next_t`, minus the typical wake-up lateness (a sim running
        many times faster than the wall clock wakes sleepers late: thread switches, a busy CPU),
        so the loop keeps its rate; a cycle that is already late runs at once. Returns the
        schedule's next_t (reset when far behind, so there is no burst of catch-up cycles)."""
        now = self.backend.time()
        if next_t < now - period:
            next_t = now
        # hold past the wake-up time, so this thread's own sleep below is always satisfiable
        self._hold(next_t + self.config.controller.lockstep_slack_periods * period)
        wait = next_t - now - self._lateness
        if wait > 0.2 * period:
            self.backend.sleep(wait)
            late = self.backend.time() - now - wait
            self._lateness = min(max(0.8 * self._lateness + 0.2 * late, 0.0), 0.6 * period)
        return next_t

    def _read_scan(self) -> LaserScan | None:
        """The localizer's scan (lasers or the depth virtual laser)."""
        if self.config.localizer.scan_source == "laser":
            return self.backend.get_scan()
        return self.backend.get_depth_scan()

    def _sense(self, now: float, odom: Pose2D, scan: LaserScan | None) -> None:
        lc, oc = self.config.localizer, self.config.costmap.obstacle_layer
        fresh = scan is not None and scan.stamp != self._last_scan_stamp
        self._odom_history.append((now, odom))
        if lc.mode == "amcl" and fresh:
            # the scan was taken at its stamp: pair it with the odometry of that moment, or a
            # turning robot smears every wall by (lag × turn rate) and the filter follows it
            self.localizer.update(self._odom_at(scan.stamp, odom), scan, now)
        if fresh:
            self._last_scan_stamp = scan.stamp
        if lc.mode == "amcl" and lc.depth_assist and lc.scan_source == "laser":
            self._depth_assist(now, odom)
        if oc.enabled and now - self._last_obstacle_t >= oc.update_period_s:
            obs = scan if oc.source == lc.scan_source else (
                self.backend.get_scan() if oc.source == "laser" else self.backend.get_depth_scan())
            if obs is not None:   # marked from where the robot was when the scan was taken (issue 15)
                self._costmap.update_scan(self.localizer.pose(self._odom_at(obs.stamp, odom)), obs, now)
                self.last_scan = obs
                self._last_obstacle_t = now

    def _depth_assist(self, now: float, odom: Pose2D) -> None:
        """The paper's virtual laser as a second localizer input: the head camera looks 3.5 m
        ahead with 160 columns, where the base lasers' front sector has 15 beams out to 3 m,
        so door edges and corridor ends ahead pin the position along a corridor sooner. A frame
        rendered just now (the sim renders on the call) is newer than the cycle's odometry:
        `_odom_at` reads odometry once more for it and interpolates between the two readings."""
        depth = self.backend.get_depth_scan()
        if depth is None or depth.stamp == self._last_depth_stamp:
            return
        self._last_depth_stamp = depth.stamp
        self.localizer.update(self._odom_at(depth.stamp, odom), depth, now, min_d=self.config.localizer.depth_min_d)

    def _odom_at(self, stamp: float, latest: Pose2D) -> Pose2D:
        """Odometry at robot time `stamp`, interpolated between the recent readings that bracket
        it. A scan newer than the last reading (taken while this thread waited for the CPU, or
        the depth camera rendered just now) gets a fresh reading first: pairing it with the older
        one put every wall off by the motion in between (up to 14-22 cm under load)."""
        hist = self._odom_history
        if not hist:
            return latest
        if stamp > hist[-1][0] + BRACKET_SLACK_S:   # (a scan of this reading's time, e.g. a re-expressed frame: none)
            t, odom = self._read_odometry()
            if t > hist[-1][0]:
                hist.append((t, odom))
            if stamp >= hist[-1][0]:
                return hist[-1][1]
        for (t0, p0), (t1, p1) in zip(reversed(list(hist)[:-1]), reversed(list(hist)[1:])):
            if t0 <= stamp:
                f = (stamp - t0) / (t1 - t0) if t1 > t0 else 1.0
                dth = (p1.theta - p0.theta + math.pi) % (2 * math.pi) - math.pi
                return Pose2D(p0.x + f * (p1.x - p0.x), p0.y + f * (p1.y - p0.y), p0.theta + f * dth)
        return hist[0][1]

    def _control(self, goal: Goal, now: float, odom: Pose2D) -> None:
        c = self.config.controller
        pose = self.localizer.pose(odom)
        mc = self.backend.get_move_config()
        elapsed = now - self._t0
        if self._recovery is not None:
            vx, vy, wz = self._recovery.step(pose, now)
            if not self._recovery.done:
                self.backend.move(vx, vy, max(-mc.max_vel_theta, min(mc.max_vel_theta, wz)))
                goal.update(elapsed_s=elapsed)
                return
            self.backend.stop_move()
            self._recovery_log = "; ".join(self._recovery.log)
            self._recovery = None
            self._replan(goal, pose, now, blocked=True)
            return
        cmd = self.follower.step(pose, self._costmap, mc.max_vel_xy, mc.max_vel_theta, mc.max_acc_xy,
                                 max_acc_theta=mc.max_acc_theta, now=now)
        if cmd.done:
            self.backend.stop_move()
            goal.update(distance_remaining=0.0, elapsed_s=elapsed, eta_s=0.0)
            goal.finish("succeeded")
            self._goal = None
            return
        if cmd.blocked or cmd.off_path:
            if cmd.blocked:
                self.backend.stop_move()
            if now >= self._next_replan_t:
                self._replan(goal, pose, now, blocked=cmd.blocked)
            return
        if cmd.remaining_m < self._best_remaining - 0.1:
            self._best_remaining, self._best_t = cmd.remaining_m, now
            self._blocked_tries = 0
        elif now - self._best_t > c.progress_timeout_s and cmd.remaining_m > c.approach_distance:
            self._abort(f"the robot made no progress towards the goal for {c.progress_timeout_s:.0f} s")
            return
        self.backend.move(cmd.vx, cmd.vy, cmd.wz)
        goal.update(distance_remaining=cmd.remaining_m, elapsed_s=elapsed, eta_s=self._eta(cmd.remaining_m, mc.max_vel_xy))

    def _replan(self, goal: Goal, pose: Pose2D, now: float, blocked: bool) -> None:
        """A new route from here; after `blocked_retries` failures the goal is aborted."""
        c = self.config.controller
        assert self._target is not None
        try:
            with self._plan_lock:
                plan = self.planner.plan(self._costmap, (pose.x, pose.y), (self._target.x, self._target.y))
        except NoPath as exc:
            self._blocked_tries += 1
            self._next_replan_t = now + c.blocked_wait_s
            if not self._recover(pose, now) and self._blocked_tries > c.blocked_retries:
                self._abort(self._with_recovery(f"the way is blocked and no other route is free: {exc.reason}"
                                                if blocked else exc.reason))
            return
        self.follower.set_path(plan.path, self._target.theta)
        if blocked:  # counted until the robot makes progress on the new route
            self._blocked_tries += 1
            self._next_replan_t = now + 0.5 * c.blocked_wait_s
            if self._recover(pose, now):
                return
            if self._blocked_tries > c.blocked_retries:
                self._abort(self._with_recovery(
                    "the way is blocked by an obstacle and the routes around it are blocked too"))
                return
        self._best_remaining, self._best_t = plan.length_m, now
        goal.update(path=[list(p) for p in plan.path], distance_remaining=plan.length_m,
                    elapsed_s=now - self._t0, eta_s=self._eta(plan.length_m))

    def _recover(self, pose: Pose2D, now: float) -> bool:
        """Start the recovery behaviour (once per goal) when the blocked replans have reached
        `recovery_after_retries`; True if it started."""
        c = self.config.controller
        if not c.recovery_enabled or self._recovery_log is not None or self._blocked_tries < c.recovery_after_retries:
            return False
        self.backend.stop_move()
        self._recovery = Recovery(RecoveryConfig(c.recovery_backup_m, c.recovery_backup_speed, c.recovery_spin_rad,
                                                 c.recovery_spin_speed), self._costmap, pose, now)
        self._recovery_log = ""
        return True

    def _with_recovery(self, reason: str) -> str:
        return f"{reason} (after recovery: {self._recovery_log})" if self._recovery_log else reason

    def _abort(self, reason: str) -> None:
        with self._lock:
            goal = self._goal
            self._goal = None
            self.backend.stop_move()
            if goal is not None:
                goal.finish("aborted", reason)

    def _eta(self, remaining: float, max_vel_xy: float | None = None) -> float:
        """Seconds left at ~80 % of the current speed limit (curves and the final turn)."""
        if max_vel_xy is None:
            max_vel_xy = self.backend.get_move_config().max_vel_xy
        v = max(max_vel_xy * 0.8, 0.05)
        return remaining / v
