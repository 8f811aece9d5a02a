"""Navigator goal life cycle, obstacle handling and localization over a kinematic robot.

`KinematicRobot` is an honest RobotBackend (not a stand-in for the navigator): a point-mass
omni base integrated in robot time (each `sleep` advances the clock), with NAOqi's speed and
acceleration limits, odometry that can drift, scans ray-cast on the world grid (which may hold
boxes the map does not), and a collision counter. It lets the whole stack run in a fraction of
a second without pybullet; tests/test_navigation_sim.py runs the same scenarios on the sim."""
from __future__ import annotations

import math
import threading

import numpy as np
import pytest

from server.backends.base import BackendHealth, LaserScan, MoveConfig, Pose2D, RobotBackend, Velocity2D
from server.goals import Goal
from server.navigation.config import NavConfig
from server.navigation.map_io import FREE, OCCUPIED, OccupancyGrid
from server.navigation.navigator import Navigator, NoPath
from server.navigation.raycast import simulated_scan

BASE_RADIUS = 0.24


class KinematicRobot(RobotBackend):
    name = "kinematic"

    def __init__(self, world: OccupancyGrid, pose: Pose2D, odom_noise: float = 0.0, seed: int = 0) -> None:
        self.world = OccupancyGrid(world.data.copy(), world.resolution, world.origin)
        self.true = pose
        self.odom = pose
        self.vel = Velocity2D()
        self.cmd = Velocity2D()
        self.config = MoveConfig()
        self.t = 0.0
        self.noise = odom_noise
        self.rng = np.random.default_rng(seed)
        self.collisions = 0
        self._lock = threading.Lock()
        self._scan: LaserScan | None = None
        self._scan_t = -1.0

    # life cycle / time
    def start(self) -> None: ...
    def shutdown(self) -> None: self.stop_move()
    def health(self) -> BackendHealth: return BackendHealth()
    def time(self) -> float: return self.t

    def sleep(self, seconds: float) -> None:
        """Advance robot time in 10 ms steps: accelerate toward the command, integrate."""
        with self._lock:
            steps = max(1, round(seconds / 0.01))
            for _ in range(steps):
                self._step(seconds / steps)
        threading.Event().wait(0.0005)  # let other threads in

    def _step(self, dt: float) -> None:
        c = self.config
        def toward(v: float, target: float, acc: float) -> float:
            return v + max(-acc * dt, min(acc * dt, target - v))
        self.vel = Velocity2D(toward(self.vel.vx, self.cmd.vx, c.max_acc_xy),
                              toward(self.vel.vy, self.cmd.vy, c.max_acc_xy),
                              toward(self.vel.wz, self.cmd.wz, c.max_acc_theta))
        def advance(p: Pose2D, scale: float, drot: float) -> Pose2D:
            ct, st = math.cos(p.theta), math.sin(p.theta)
            dx, dy = self.vel.vx * dt * scale, self.vel.vy * dt * scale
            return Pose2D(p.x + ct * dx - st * dy, p.y + st * dx + ct * dy, p.theta + self.vel.wz * dt * drot)
        new = advance(self.true, 1.0, 1.0)
        if self._collides(new):
            self.collisions += 1
            self.vel = Velocity2D()
        else:
            self.true = new
            if self.noise:
                self.odom = advance(self.odom, 1.0 + self.noise, 1.0 + 0.5 * self.noise)
            else:
                self.odom = new
        self.t += dt

    def _collides(self, p: Pose2D) -> bool:
        n = int(math.ceil(BASE_RADIUS / self.world.resolution)) + 1
        r, c = self.world.world_to_cell(p.x, p.y)
        rr, cc = np.mgrid[r - n:r + n + 1, c - n:c + n + 1]
        xs, ys = self.world.cells_to_world(rr, cc)
        near = np.hypot(xs - p.x, ys - p.y) < BASE_RADIUS + 0.5 * self.world.resolution
        ok = (rr >= 0) & (rr < self.world.height) & (cc >= 0) & (cc < self.world.width)
        return bool((self.world.occupied[rr[ok & near], cc[ok & near]]).any())

    # motion
    def move_toward(self, vx, vy, wz) -> None:
        self.move(vx * self.config.max_vel_xy, vy * self.config.max_vel_xy, wz * self.config.max_vel_theta)

    def move(self, vx, vy, wz) -> None:
        s = math.hypot(vx, vy)
        k = min(1.0, self.config.max_vel_xy / s) if s > 0 else 1.0
        w = max(-self.config.max_vel_theta, min(self.config.max_vel_theta, wz))
        self.cmd = Velocity2D(vx * k, vy * k, w)

    def move_to(self, x, y, theta) -> None: raise NotImplementedError
    def move_is_active(self) -> bool: return False

    def stop_move(self) -> None:
        self.cmd = self.vel = Velocity2D()

    def set_move_config(self, config: MoveConfig) -> None: self.config = config
    def get_move_config(self) -> MoveConfig: return self.config
    def get_robot_position(self, use_sensors: bool = True) -> Pose2D: return self.odom
    def get_true_position(self) -> Pose2D: return self.true
    def get_robot_velocity(self) -> Velocity2D: return self.vel
    def set_angles(self, names, angles, speed_fraction=0.2) -> None: ...
    def get_angles(self, names): return [0.0 for _ in names]
    def fade_rgb(self, group, rgb, duration=0.0) -> None: ...
    def get_rgb(self, group="FaceLeds"): return (1.0, 1.0, 1.0)
    def say(self, text, pitch_shift=1.0) -> float: return 0.0

    def get_scan(self) -> LaserScan:
        if self.t - self._scan_t >= 0.1 or self._scan is None:  # 10 Hz like Pepper's lasers
            self._scan = simulated_scan(self.world, self.true, n=61, fov=4.2, range_max=3.0, stamp=self.t)
            self._scan_t = self.t
        return self._scan

    def add_box(self, x: float, y: float, size: float) -> None:
        r0, c0 = self.world.world_to_cell(x - size / 2, y - size / 2)
        r1, c1 = self.world.world_to_cell(x + size / 2, y + size / 2)
        self.world.data[r0:r1 + 1, c0:c1 + 1] = OCCUPIED


def two_rooms() -> OccupancyGrid:
    """8 × 5 m, a wall at x = 4 m with two doors (south and north), origin not at zero."""
    res = 0.05
    data = np.full((100, 160), FREE, dtype=np.int8)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = OCCUPIED
    data[:, 80] = OCCUPIED
    data[10:30, 80] = FREE      # south door: y 0.5..1.5
    data[70:90, 80] = FREE      # north door: y 3.5..4.5
    return OccupancyGrid(data, res, (-2.0, -1.0, 0.0), "two_rooms")


def world_xy(grid: OccupancyGrid, x: float, y: float) -> tuple[float, float]:
    """Room-relative metres -> map frame (origin offset)."""
    return grid.origin[0] + x, grid.origin[1] + y


@pytest.fixture
def setup():
    grid = two_rooms()
    sx, sy = world_xy(grid, 1.5, 2.5)
    robot = KinematicRobot(grid, Pose2D(sx, sy, 0.0))
    nav = Navigator(robot, grid, NavConfig.load())
    nav.start()
    yield grid, robot, nav
    nav.shutdown()


def run(nav: Navigator, pose: Pose2D, timeout: float = 60.0) -> Goal:
    goal = nav.go_to_pose(pose, Goal(kind="navigate", target={"x": pose.x, "y": pose.y, "theta": pose.theta}))
    assert goal.wait(timeout), goal.as_dict()
    return goal


def test_reaches_goal_through_door_precisely(setup):
    grid, robot, nav = setup
    gx, gy = world_xy(grid, 6.5, 2.5)
    goal = run(nav, Pose2D(gx, gy, math.pi / 2))
    assert goal.status == "succeeded", goal.reason
    t = robot.get_true_position()
    assert math.hypot(t.x - gx, t.y - gy) < 0.05
    assert abs((t.theta - math.pi / 2 + math.pi) % (2 * math.pi) - math.pi) < math.radians(5)
    assert robot.collisions == 0
    assert goal.distance_remaining == 0.0 and goal.elapsed_s > 0 and goal.path


def test_speed_limit_from_move_config_is_respected(setup):
    grid, robot, nav = setup
    robot.set_move_config(MoveConfig(max_vel_xy=0.15))
    speeds = []
    gx, gy = world_xy(grid, 3.0, 2.5)
    goal = nav.go_to_pose(Pose2D(gx, gy, 0.0), Goal(kind="navigate", target={}))
    while not goal.wait(0.01):
        v = robot.get_robot_velocity()
        speeds.append(math.hypot(v.vx, v.vy))
    assert goal.status == "succeeded", goal.reason
    assert max(speeds) <= 0.15 + 1e-6 and max(speeds) > 0.1


def test_box_in_door_replans_through_other_door(setup):
    grid, robot, nav = setup
    robot.add_box(*world_xy(grid, 4.0, 2.0), 0.5)          # nothing on the map here...
    robot.add_box(*world_xy(grid, 4.0, 1.0), 0.9)          # ...and the south door is shut
    gx, gy = world_xy(grid, 6.0, 1.0)
    start = nav.plan(Pose2D(gx, gy, 0.0))
    goal = run(nav, Pose2D(gx, gy, 0.0))
    assert goal.status == "succeeded", goal.reason
    assert robot.collisions == 0
    assert max(p[1] for p in goal.path) > world_xy(grid, 0, 3.4)[1]   # went by the north door
    assert max(p[1] for p in start.path) < world_xy(grid, 0, 3.0)[1]  # the map alone said south


def test_no_route_left_aborts_with_reason(setup):
    grid, robot, nav = setup
    robot.add_box(*world_xy(grid, 4.0, 1.0), 1.1)
    robot.add_box(*world_xy(grid, 4.0, 4.0), 1.1)
    gx, gy = world_xy(grid, 6.0, 2.5)
    turned = []
    goal = nav.go_to_pose(Pose2D(gx, gy, 0.0), Goal(kind="navigate", target={}))
    while not goal.wait(0.01):
        turned.append(robot.get_true_position().theta)
    assert goal.wait(120), goal.as_dict()
    assert goal.status == "aborted" and "blocked" in goal.reason
    # the recovery ran first: marks cleared, backed up (free behind), turned around to look
    assert "after recovery: cleared the obstacle marks; backed up" in goal.reason, goal.reason
    assert "turned" in goal.reason and max(turned) - min(turned) > 2.5
    assert robot.collisions == 0


def test_recovery_does_not_back_into_a_wall():
    from server.navigation.costmap import Costmap
    from server.navigation.recovery import Recovery, RecoveryConfig
    grid = two_rooms()
    cm = Costmap(grid, NavConfig.load().costmap)
    cfg = RecoveryConfig(backup_m=0.15, backup_speed=0.1, spin_rad=math.pi, spin_speed=0.5)
    x, y = world_xy(grid, 0.45, 2.5)   # 0.45 m in front of the west wall, facing east
    near_wall = Recovery(cfg, cm, Pose2D(x, y, 0.0), 0.0)
    assert near_wall.step(Pose2D(x, y, 0.0), 0.1) == (0.0, 0.0, 0.5)       # straight to the spin
    assert "could not back up" in near_wall.log[-1]
    x, y = world_xy(grid, 2.0, 2.5)
    free = Recovery(cfg, cm, Pose2D(x, y, 0.0), 0.0)
    assert free.step(Pose2D(x, y, 0.0), 0.1) == (-0.1, 0.0, 0.0)            # backs up first
    assert free.step(Pose2D(x - 0.16, y, 0.0), 2.0) == (0.0, 0.0, 0.5)      # then turns
    assert free.step(Pose2D(x - 0.16, y, 1.6), 5.0) == (0.0, 0.0, 0.5) and not free.done
    assert free.step(Pose2D(x - 0.16, y, -3.08), 8.0) == (0.0, 0.0, 0.0) and free.done   # 3.2 rad turned


def test_cancel_stops_robot(setup):
    grid, robot, nav = setup
    gx, gy = world_xy(grid, 6.5, 2.5)
    goal = nav.go_to_pose(Pose2D(gx, gy, 0.0), Goal(kind="navigate", target={}))
    while robot.t < 2.0:
        threading.Event().wait(0.01)
    assert nav.cancel_task() is goal
    assert goal.status == "canceled" and goal.reason == "canceled by request"
    t_stop = robot.t
    while robot.t < t_stop + 1.0:
        threading.Event().wait(0.01)
    v = robot.get_robot_velocity()
    assert v == Velocity2D() and nav.is_task_complete() and nav.current_goal() is None


def test_preempt_and_nopath_do_not_disturb(setup):
    grid, robot, nav = setup
    a = nav.go_to_pose(Pose2D(*world_xy(grid, 6.5, 2.5), 0.0), Goal(kind="navigate", target={}))
    with pytest.raises(NoPath, match="inside a wall"):
        nav.go_to_pose(Pose2D(*world_xy(grid, 4.0, 2.5), 0.0), Goal(kind="navigate", target={}))
    assert a.status == "active" and nav.current_goal() is a
    b = run(nav, Pose2D(*world_xy(grid, 1.0, 4.0), 0.0))
    assert a.status == "canceled" and a.reason == f"preempted by {b.id}"
    assert b.status == "succeeded"
    fb = nav.get_feedback()
    assert fb is None or fb["id"] == b.id


def test_localizer_tracks_drifting_odometry():
    grid = two_rooms()
    sx, sy = world_xy(grid, 1.5, 2.5)
    robot = KinematicRobot(grid, Pose2D(sx, sy, 0.0), odom_noise=0.05)
    nav = Navigator(robot, grid, NavConfig.load())
    nav.start()
    # start from a wrong guess: 0.3 m and 10 degrees off
    nav.set_initial_pose(Pose2D(sx + 0.25, sy - 0.17, math.radians(10)), std_xy=0.3, std_theta=0.2)
    errors, odo_errors = [], []
    try:
        for x, y in ((6.5, 4.0), (6.5, 1.0), (1.0, 1.0)):
            goal = nav.go_to_pose(Pose2D(*world_xy(grid, x, y), 0.0), Goal(kind="navigate", target={}))
            while not goal.wait(0.02):
                if robot.t > 8.0:  # after a few seconds of motion to converge
                    est, t, o = nav.get_pose(), robot.get_true_position(), robot.get_robot_position()
                    errors.append(math.hypot(est.x - t.x, est.y - t.y))
                    odo_errors.append(math.hypot(o.x - t.x, o.y - t.y))
            assert goal.status == "succeeded", goal.reason
    finally:
        nav.shutdown()
    assert max(odo_errors) > 0.2           # the odometry alone drifts well off...
    assert max(errors) < 0.10, max(errors)   # ...the localizer stays within 10 cm
    assert robot.collisions == 0
