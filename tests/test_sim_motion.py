"""Base motion of the pybullet Pepper: NAOqi limits, moveTo accuracy, stopMove, collision
protection (never through a wall), odometry noise. Stepped by hand: deterministic."""
from __future__ import annotations

import math

import pytest

from robot_sim import MoveLimits, PepperSim
from robot_sim.testing import room_mask

# a 10 x 8 m room, walls 0.2 m thick: inner faces at x = 0.2 / 9.8, y = 0.2 / 7.8


def make(start=(5.0, 4.0, 0.0), **kw) -> PepperSim:
    return PepperSim(room_mask(), 0.05, start=start, **kw)


@pytest.fixture
def sim():
    s = make()
    yield s
    s.shutdown()


def speeds(sim: PepperSim, steps: int) -> list[tuple[float, float, float]]:
    out = []
    for _ in range(steps):
        sim.step()
        out.append(sim.get_robot_velocity())
    return out


def test_velocity_ramps_at_max_acc_and_caps_at_max_vel(sim):
    sim.move_toward(1.0, 0.0, 0.0)            # full speed = MaxVelXY default 0.35
    vs = speeds(sim, 200)
    vx = [v[0] for v in vs]
    acc = [(b - a) / sim.dt for a, b in zip(vx, vx[1:])]
    assert max(acc) <= 0.3 + 1e-6              # MaxAccXY
    assert vx[49] == pytest.approx(0.15, abs=0.004)   # 0.5 s at 0.3 m/s^2
    assert max(vx) == pytest.approx(0.35, abs=1e-9)
    sim.move(5.0, 0.0, 9.0)                    # absolute, beyond the config: clipped
    vs = speeds(sim, 300)
    assert max(v[0] for v in vs) <= 0.35 + 1e-9 and max(v[2] for v in vs) <= 1.0 + 1e-9
    wz = [v[2] for v in vs]
    assert max((b - a) / sim.dt for a, b in zip(wz, wz[1:])) <= 0.75 + 1e-6


def test_move_config_limits(sim):
    sim.set_move_limits(MoveLimits(0.55, 2.0, 0.3, 0.75))
    sim.move_toward(0.0, 1.0, 0.0)             # sideways: omnidirectional base
    vs = speeds(sim, 250)
    assert max(v[1] for v in vs) == pytest.approx(0.55, abs=1e-9)
    x, y, _ = sim.get_true_position()
    assert y > 4.5 and x == pytest.approx(5.0, abs=1e-6)
    for bad in (MoveLimits(0.6, 1.0, 0.3, 0.75), MoveLimits(0.3, 2.5, 0.3, 0.75), MoveLimits(0.0, 1.0, 0.3, 0.75),
                MoveLimits(math.nan, 1.0, 0.3, 0.75)):
        with pytest.raises(ValueError):
            sim.set_move_limits(bad)
    with pytest.raises(ValueError):
        sim.move_toward(1.5, 0.0, 0.0)
    with pytest.raises(ValueError):
        sim.move(math.inf, 0.0, 0.0)


@pytest.mark.parametrize("rel", [(1.0, 0.0, 0.0), (0.8, -0.6, 1.2), (-0.5, 0.3, -2.5), (0.0, 0.0, math.pi / 2),
                                 (0.01, 0.0, 0.0)])
def test_move_to_lands_within_2cm_and_1deg(sim, rel):
    x0, y0, th0 = sim.get_true_position()
    sim.move_to(*rel)
    for _ in range(3000):
        if not sim.move_is_active():
            break
        sim.step()
    assert not sim.move_is_active()
    x, y, th = sim.get_true_position()
    c, s = math.cos(th0), math.sin(th0)
    ex, ey = x0 + c * rel[0] - s * rel[1], y0 + s * rel[0] + c * rel[1]
    assert math.hypot(x - ex, y - ey) <= 0.02
    assert abs(math.atan2(math.sin(th - th0 - rel[2]), math.cos(th - th0 - rel[2]))) <= math.radians(1)
    sim.step(50)                              # and it stays there
    assert math.hypot(sim.get_true_position()[0] - x, sim.get_true_position()[1] - y) < 1e-9


def test_move_to_follows_a_straight_line_within_the_limits(sim):
    sim.move_to(2.0, 1.0, 0.0)
    pts, vs = [], []
    while sim.move_is_active():
        sim.step()
        pts.append(sim.get_true_position())
        vs.append(math.hypot(*sim.get_robot_velocity()[:2]))
    # distance of every point from the line (5, 4) -> (7, 5)
    dev = max(abs((p[0] - 5.0) * 1.0 - (p[1] - 4.0) * 2.0) / math.sqrt(5) for p in pts)
    assert dev < 0.005
    assert max(vs) == pytest.approx(0.35, abs=1e-6)        # trapezoid: cruises at MaxVelXY
    assert max(abs(b - a) / sim.dt for a, b in zip(vs, vs[1:])) <= 0.3 + 1e-6


def test_move_to_into_a_wall_stops_short_without_penetrating():
    sim = make(start=(8.0, 4.0, 0.0))
    try:
        sim.move_to(3.0, 0.0, 0.0)            # the wall face is 1.8 m ahead
        for _ in range(2000):
            sim.step()
            d, _ = sim.clearance()
            assert d >= 0.0
            if not sim.move_is_active():
                break
        assert not sim.move_is_active()
        x, _, _ = sim.get_true_position()
        assert 9.8 - 0.24 - 0.05 < x <= 9.8 - 0.24     # stopped at the security distance
        assert sim.penetration_count() == 0 and sim.collision_count() == 1
        reason = sim.last_stop_reason()
        assert reason and "collision protection" in reason and "front" in reason
        sim.move_toward(-1.0, 0.0, 0.0)       # backing away is allowed: never stuck
        sim.step(100)
        assert sim.get_true_position()[0] < x - 0.05
    finally:
        sim.shutdown()


def test_protection_lets_the_robot_turn_and_slide_along_a_wall():
    sim = make(start=(9.8 - 0.24 - 0.03, 4.0, 0.0))
    try:
        sim.move(0.3, 0.3, 0.5)               # into the wall, along it, turning
        sim.step(200)
        x, y, th = sim.get_true_position()
        assert y > 4.2 and th > 0.3 and x <= 9.8 - 0.24
        assert sim.penetration_count() == 0 and sim.collision_count() >= 1
    finally:
        sim.shutdown()


def test_stop_move_halts_within_100ms_of_sim_time(sim):
    sim.set_move_limits(MoveLimits(0.55, 2.0, 0.3, 0.75))
    sim.move(0.55, 0.0, 2.0)
    sim.step(800)
    assert sim.get_robot_velocity()[0] == pytest.approx(0.55) and sim.get_robot_velocity()[2] == pytest.approx(2.0)
    sim.move_to(3.0, 0.0, 0.0)
    sim.stop_move()
    assert not sim.move_is_active()
    t0 = sim.time()
    while sim.get_robot_velocity() != (0.0, 0.0, 0.0):
        sim.step()
        assert sim.time() - t0 <= 0.1 + 1e-9
    pose = sim.get_true_position()
    sim.step(20)
    assert sim.get_true_position() == pose


def test_boxes_block_the_base_and_can_be_removed(sim):
    box = sim.add_box(6.5, 4.0)               # a person 1.5 m ahead: face at x = 6.25
    assert [b["id"] for b in sim.boxes()] == [box]
    sim.move_toward(1.0, 0.0, 0.0)
    sim.step(1000)
    x = sim.get_true_position()[0]
    assert 6.25 - 0.24 - 0.05 < x <= 6.25 - 0.24 and sim.penetration_count() == 0
    sim.remove_box(box)
    assert sim.boxes() == []
    sim.step(300)
    assert sim.get_true_position()[0] > x + 0.2
    with pytest.raises(KeyError):
        sim.remove_box(box)
    with pytest.raises(ValueError):
        sim.add_box(math.nan, 1.0)


def drive_square(sim: PepperSim) -> None:
    for _ in range(4):
        sim.move_to(1.5, 0.0, 0.0)
        while sim.move_is_active():
            sim.step()
        sim.move_to(0.0, 0.0, math.pi / 2)
        while sim.move_is_active():
            sim.step()


def test_odometry_noise_drifts_while_ground_truth_does_not():
    exact, noisy = make(start=(3.0, 3.0, 0.0)), make(start=(3.0, 3.0, 0.0), odom_noise={"xy": 0.05, "theta": 0.05}, seed=3)
    try:
        drive_square(exact)
        drive_square(noisy)
        ex, ey, _ = exact.get_true_position()
        ox, oy, _ = exact.get_robot_position()
        assert math.hypot(ex - ox, ey - oy) < 1e-9      # no noise: odometry == truth
        nx, ny, _ = noisy.get_robot_position()           # the noisy robot believes it closed the square...
        tx, ty, _ = noisy.get_true_position()
        assert math.hypot(nx - 3.0, ny - 3.0) < 0.03
        assert math.hypot(tx - nx, ty - ny) > 0.005      # ...but its true pose drifted
        for p in (noisy.get_true_position(), exact.get_true_position()):
            assert 0.2 + 0.24 <= p[0] <= 9.8 - 0.24
    finally:
        exact.shutdown()
        noisy.shutdown()
    with pytest.raises(ValueError):
        make(odom_noise={"bogus": 1.0})
