"""The fake NAOqi robot in the field (robot_sim/fake_naoqi/field.yaml): the Xtion's noise,
quantisation and holes and 0.07 s camera latency, over a building's Wi-Fi ("building": ~2 depth
frames/s) or a cable ("ethernet"). The depth virtual laser must still see the walls over Wi-Fi;
the localizer and the navigation past a box must work on the cable and over the Wi-Fi (once the
navigator's 9-20 round trips per cycle starved its loop there: now ~4); and a Wi-Fi
drop mid-moveTo must not let the robot drive on: polinav's dead-man on the robot
(deadman_robot.py) stops it, and on reconnect the backend stops the base before anything else."""
from __future__ import annotations

import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from robot_sim.fake_naoqi.field import DepthField, load_field
from robot_sim.fake_naoqi.process import FakeRobotProcess
from server.backends.base import BackendUnavailable, Pose2D
from server.backends.naoqi import NaoqiBackend
from server.goals import Goal
from tests.test_naoqi_backend import wait_until
from tests.test_naoqi_depth import diffs_to_sim_scan
from tests.test_naoqi_nav import depth_navigator
from tests.test_navigation_sim import box_clearance

ROOT = Path(__file__).resolve().parents[1]
SCALE = 2.0
START = (5.0, 6.0, 0.0)   # the lab's corridor, facing along it


def test_depth_noise_holes_and_edges_follow_the_profile():
    xtion = load_field("building").depth
    rng = np.random.default_rng(1)
    for z in (1.0, 2.0, 3.5):
        out = xtion.apply(np.full((240, 320), z), rng)
        measured = out[out > 0]
        sigma = xtion.noise_a + xtion.noise_b * (z - xtion.noise_z0) ** 2   # Nguyen et al. 2012
        step = xtion.step_k * z * z
        expected = math.sqrt(sigma ** 2 + step ** 2 / 12)   # noise, then the disparity step
        assert 0.85 * expected < measured.std() < 1.15 * expected, (z, measured.std(), expected)
        assert abs(measured.mean() - z) < 0.005
        assert abs((out == 0).mean() - xtion.dropout) < 0.01
    step_image = np.full((10, 40), 3.0)
    step_image[:, :20] = 1.0                          # a near edge at column 20
    rims = DepthField(edge_step_m=0.15, edge_rim_px=2).apply(step_image, rng)
    assert (rims[:, 20:22] == 0).all() and (rims[:, 22:] == 3.0).all() and (rims[:, :20] == 1.0).all()
    assert (DepthField().apply(step_image, rng) == step_image).all()   # "ideal": exact


def test_a_bad_profile_names_the_field(tmp_path):
    with pytest.raises(ValueError, match="unknown field profile 'lab'.*building"):
        load_field("lab")
    bad = tmp_path / "field.yaml"
    bad.write_text("profiles:\n  x:\n    depth: {noise_a: -1}\n")
    with pytest.raises(ValueError, match=r"x\.depth\.noise_a must be a number >= 0"):
        load_field("x", bad)
    bad.write_text("profiles:\n  x:\n    wifi: {bandwith_mbps: 3}\n")
    with pytest.raises(ValueError, match="x.wifi: unknown key.*bandwith_mbps"):
        load_field("x", bad)
    done = subprocess.run([sys.executable, "-m", "robot_sim.fake_naoqi", "--listen", "tcp://127.0.0.1:0",
                           "--field", "nope"], capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert done.returncode == 2 and "--field: unknown field profile 'nope'" in done.stderr


@pytest.fixture(scope="module")
def field_robot():
    with FakeRobotProcess(start=START, time_scale=SCALE, field="building") as proc:
        yield proc


@pytest.fixture()
def cabled_robot(field_robot):
    """The same robot (the same Xtion), the laptop on its cable: the "ethernet" profile's link."""
    field_robot.wifi.set_link(load_field("ethernet").wifi)
    try:
        yield field_robot
    finally:
        field_robot.wifi.set_link(field_robot.field.wifi)


def start_deadman(proc: FakeRobotProcess) -> subprocess.Popen:
    """deadman_robot.py as it runs on a Pepper: on the robot's side of the Wi-Fi."""
    dm = subprocess.Popen([sys.executable, str(ROOT / "server/backends/naoqi/deadman_robot.py"), "--qi-url",
                           proc.robot_url, "--time-scale", str(proc.time_scale)], stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, cwd=ROOT)
    assert dm.stdout is not None
    for line in dm.stdout:
        if line.startswith("polinav dead-man running"):
            return dm
    raise AssertionError(f"the dead-man did not start (exit {dm.wait()})")


def test_the_depth_virtual_laser_over_wifi_is_late_noisy_and_still_on_the_walls(field_robot):
    backend = NaoqiBackend(field_robot.url, start=Pose2D(*START), time_scale=SCALE)
    backend.start()
    try:
        scans, t0 = [], time.monotonic()
        while time.monotonic() - t0 < 3.0:
            scan = backend._fetch_depth_scan()
            scans.append((backend.time(), scan, backend.last_depth_image))
        rate = len({img.stamp for _, _, img in scans}) / (3.0 * SCALE)   # distinct frames per robot s
        assert rate < 4.0, rate                       # 5 asked; a 153.6 kB frame over 3 Mbit/s is 0.41 s
        scan = scans[-1][1]
        pts = [(scan.angle_min + i * scan.angle_increment, r) for i, r in enumerate(scan.ranges)]
        seen = [(a, r) for a, r in pts if math.isfinite(r)]
        diffs = diffs_to_sim_scan(field_robot.inspector(), seen)   # the robot stands: the same view
        assert len(diffs) > 40, len(diffs)                          # holes, but the walls are seen
        # the nearest of ~20 noisy points per bin (depthimage_to_laserscan's rule) reads short: about
        # 2 sigma of the Xtion's noise, 3-5 cm at 2-3.5 m; exact depth is within 1 cm (test_naoqi_depth)
        assert -0.07 < float(np.median(diffs)) < 0.0, np.median(diffs)
        # old on arrival, by the sampled robot clock: the camera's 0.07 s and the frame's 0.41 s transfer
        # (the relay scales its rate with the time scale, so both are robot seconds: ~0.48 s + the fetch;
        # 0.62 s measured idle; an ideal link gives the camera's latency alone)
        age = float(np.median([arrived - backend._robot_clock.local(img.stamp) for arrived, _, img in scans]))
        assert age > 0.07 + 0.3, age
        print(f"field depth: {rate:.1f} frames/robot s, {len(diffs)} bins on the walls, median error "
              f"{np.median(diffs) * 100:.1f} cm, NaN {np.mean(np.isnan(scan.ranges)):.0%}, age {age:.2f} s")
    finally:
        backend.shutdown()


def test_navigation_past_a_box_with_the_xtions_noise_on_a_cable(cabled_robot):
    """Lasers + depth for the localizer, the noisy, late depth scan as the obstacle layer's only
    source: the box is avoided and the estimate stays with the robot."""
    field_robot = cabled_robot
    backend, nav = depth_navigator(field_robot.url, START, SCALE)
    insp = field_robot.inspector()
    box, beyond = (6.5, 6.0, 0.4, 0.4), Pose2D(8.0, 6.0, 0.0)
    box_id = insp.addBox(*box)
    nav.start()
    try:
        goal = nav.go_to_pose(beyond, Goal(kind="navigate", target={}))
        clearance, errors, deadline = math.inf, [], time.monotonic() + 120
        while not goal.wait(0.1) and time.monotonic() < deadline:
            x, y, th = insp.truePosition()
            clearance = min(clearance, box_clearance(Pose2D(x, y, th), box))
            est = nav.localizer.pose(backend.get_robot_position())
            errors.append(math.hypot(est.x - x, est.y - y))   # read a call apart: includes some motion
        print(f"field drive: {goal.status}, clearance {clearance:.3f} m, estimate error max {max(errors):.3f} m")
        assert goal.status == "succeeded", goal.reason
        assert clearance > 0.0
        x, y, _ = insp.truePosition()
        assert math.hypot(x - beyond.x, y - beyond.y) < 0.1
        assert max(errors) < 0.25, max(errors)
    finally:
        nav.shutdown()
        backend.shutdown()
        insp.removeBox(box_id)


def test_navigation_past_a_box_over_the_buildings_wifi(field_robot):
    """The same drive over the building's Wi-Fi: the navigator's control loop costs few qi round
    trips per cycle (one odometry read, the laser sweep with its stamp in one round trip, a `move`
    only when it changes), so its rate holds while the depth frames fill the link (issue 15:
    14 round trips a cycle before, 1.4 cycles per robot s, and under load it did not arrive)."""
    insp = field_robot.inspector()
    here = insp.truePosition()   # the module's robot: where the drive on the cable left it (or the start)
    backend, nav = depth_navigator(field_robot.url, tuple(here), SCALE)
    box = (6.5, 6.0, 0.4, 0.4)
    beyond = Pose2D(8.0, 6.0, 0.0) if here[0] < box[0] else Pose2D(5.0, 6.0, math.pi)   # past the box
    box_id = insp.addBox(*box)
    nav.start()
    try:
        backend.call_counts.clear()
        cycles0 = nav.cycles
        goal = nav.go_to_pose(beyond, Goal(kind="navigate", target={}))
        clearance, deadline = math.inf, time.monotonic() + 120
        while not goal.wait(0.1) and time.monotonic() < deadline:
            x, y, th = insp.truePosition()
            clearance = min(clearance, box_clearance(Pose2D(x, y, th), box))
        calls = sum(n for (thread, _), n in backend.call_counts.items() if thread == "navigator")
        per_cycle = calls / max(nav.cycles - cycles0, 1)
        print(f"wifi drive: {goal.status}, clearance {clearance:.3f} m, {per_cycle:.1f} round trips per cycle")
        assert goal.status == "succeeded", goal.reason
        assert clearance > 0.0
        x, y, _ = insp.truePosition()
        assert math.hypot(x - beyond.x, y - beyond.y) < 0.1
        assert per_cycle < 10.0, backend.call_counts   # 14-20 before (bench_naoqi_wifi)
    finally:
        nav.shutdown()
        backend.shutdown()
        insp.removeBox(box_id)


def _drop_during_move_to(proc: FakeRobotProcess, backend: NaoqiBackend, drop_s: float) -> tuple[float, float]:
    """A 1.5 m moveTo, the Wi-Fi silent for drop_s wall s once it drives; the robot's travel in
    the drop and after the link is back, the backend polling as the motion manager does."""
    insp = proc.inspector()
    backend.move_to(1.5, 0.0, 0.0)
    wait_until(lambda: backend.get_robot_velocity().vx > 0.2, what="the robot to drive")
    at_drop = insp.truePosition()
    proc.wifi.drop(drop_s)
    t0 = time.monotonic()
    while time.monotonic() - t0 < drop_s:
        try:
            backend.get_robot_position()
        except BackendUnavailable:
            time.sleep(0.05)
    in_drop = math.dist(insp.truePosition()[:2], at_drop[:2])
    wait_until(lambda: backend.health().status == "ok", timeout=30, what="the link back")
    return in_drop, math.dist(insp.truePosition()[:2], at_drop[:2])


def test_a_wifi_drop_mid_move_to_stops_the_robot(field_robot):
    backend = NaoqiBackend(field_robot.url, start=Pose2D(*START), time_scale=SCALE, call_timeout=1.0,
                           reconnect_backoff=(0.2, 0.5))
    backend.start()
    insp = field_robot.inspector()
    dm = None
    try:
        # no dead-man on the robot: NAOqi drives on to the target; the reconnect stops it first
        assert any("No dead-man" in n for n in backend.health().details["timing_notes"])
        insp.clearCalls()
        in_drop, _ = _drop_during_move_to(field_robot, backend, drop_s=3.0)
        print(f"drop without the dead-man: drove {in_drop:.2f} m in the drop")
        assert in_drop > 0.6, in_drop
        assert backend.link_drops == 1
        after = [c[1] for c in insp.calls() if c[1].startswith("ALMotion.")]
        assert after[after.index("ALMotion.moveTo") + 1] == "ALMotion.stopMove", after
        backend.move_to(-0.8, 0.0, 0.0)   # back into the corridor
        wait_until(lambda: not backend.move_is_active(), timeout=30, what="the way back")

        dm = start_deadman(field_robot)
        wait_until(lambda: backend.health().details["deadman"] is not None, what="the dead-man seen")
        in_drop, total = _drop_during_move_to(field_robot, backend, drop_s=3.0)
        print(f"drop with the dead-man: drove {in_drop:.2f} m in the drop, {total:.2f} m in all")
        assert in_drop < 0.45 and total < 0.5, (in_drop, total)   # 1 robot s of silence, then braking
        # stop at once, also while the link is silent: a clear answer within a second, never a hang
        backend.move_to(0.5, 0.0, 0.0)
        field_robot.wifi.drop(2.0)
        t0 = time.monotonic()
        with pytest.raises(BackendUnavailable, match="did not confirm the stop.*dead-man stops the base"):
            backend.stop_move()
        print(f"stop in a drop answered in {time.monotonic() - t0:.2f} s")
        assert time.monotonic() - t0 < 1.5
    finally:
        backend.shutdown()
        if dm is not None:
            dm.terminate()
            dm.wait(5)


def test_the_dead_mans_rule():
    """deadman_robot.py's rule on hand-made feeds (its own `--self-test` cases, run on the robot's
    Python too: tests/test_naoqi_deadman_py27.py): one stop per silence, re-armed by a new feed,
    never armed by a released (-1) or missing feed."""
    from server.backends.naoqi.deadman_robot import SELF_TEST, self_test

    assert self_test() == [] and sum(stop for _, _, stop in SELF_TEST) == 3
