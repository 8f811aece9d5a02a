"""The URDF, head joints, LEDs and speech log of the pybullet Pepper (real sim, DIRECT mode)."""
from __future__ import annotations

import math

import pybullet as pb
import pytest

from robot_sim import PepperSim
from robot_sim.body import LED_GROUPS, URDF
from robot_sim.testing import room_mask


@pytest.fixture
def sim():
    s = PepperSim(room_mask(), 0.05, start=(5.0, 4.0, 0.0))
    yield s
    s.shutdown()


def test_urdf_loads_with_pepper_figures():
    c = pb.connect(pb.DIRECT)
    try:
        r = pb.loadURDF(str(URDF), physicsClientId=c)
        joints = {pb.getJointInfo(r, j, physicsClientId=c)[1].decode(): pb.getJointInfo(r, j, physicsClientId=c)
                  for j in range(pb.getNumJoints(r, physicsClientId=c))}
        links = {info[12].decode() for info in joints.values()}
        assert joints["HeadYaw"][8:10] == pytest.approx((-2.0857, 2.0857))
        assert joints["HeadPitch"][8:10] == pytest.approx((-0.7068, 0.6371))
        for group in ("FaceLeds", "ShoulderLeds"):
            assert set(LED_GROUPS[group]) <= links
        # height: top of the head sphere; width: the base cylinder
        head = joints["HeadPitch"][12].decode()
        head_idx = pb.getJointInfo(r, list(joints).index("HeadPitch"), physicsClientId=c)[16] + 1
        assert head == "Head" and head_idx > 0
        vis = {v[1]: v for v in pb.getVisualShapeData(r, physicsClientId=c)}
        base = vis[-1]
        assert base[2] == pb.GEOM_CYLINDER and 2 * base[3][1] == pytest.approx(0.48, abs=0.01)
        head_link = list(joints).index("HeadPitch")
        pos = pb.getLinkState(r, head_link, physicsClientId=c)[4]
        radius = vis[head_link][3][0]
        top = pos[2] + vis[head_link][5][2] + radius
        assert top == pytest.approx(1.21, abs=0.03)
    finally:
        pb.disconnect(c)


def test_head_angles_read_back_from_pybullet_and_are_clipped(sim):
    sim.set_angles(["HeadYaw", "HeadPitch"], [0.5, -0.3], 1.0)
    sim.step(100)
    joints = sim.body.joints
    yaw = pb.getJointState(sim.body.id, joints["HeadYaw"], physicsClientId=sim.client)[0]
    pitch = pb.getJointState(sim.body.id, joints["HeadPitch"], physicsClientId=sim.client)[0]
    assert (yaw, pitch) == pytest.approx((0.5, -0.3), abs=1e-6)
    assert sim.get_angles(["Head"]) == pytest.approx([0.5, -0.3], abs=1e-6)
    sim.set_angles(["HeadPitch"], [3.0], 1.0)  # beyond the limit: clipped like NAOqi
    sim.step(100)
    assert sim.get_angles(["HeadPitch"]) == pytest.approx([0.6371], abs=1e-6)


def test_head_moves_at_a_fraction_of_its_max_speed(sim):
    sim.set_angles(["HeadYaw"], [1.0], 0.1)   # 0.1 * 7.17 rad/s
    sim.step(10)                               # 0.1 s
    assert sim.get_angles(["HeadYaw"])[0] == pytest.approx(0.0717, abs=1e-3)


@pytest.mark.parametrize("bad", [(["Nose"], [0.1], 0.2), (["HeadYaw"], [math.nan], 0.2),
                                 (["HeadYaw"], [0.1, 0.2], 0.2), (["HeadYaw"], [0.1], 0.0)])
def test_bad_joint_commands_are_refused(sim, bad):
    with pytest.raises(ValueError):
        sim.set_angles(*bad)


def test_led_colour_is_set_in_pybullet_and_read_back(sim):
    sim.fade_rgb("FaceLeds", (0.0, 0.5, 1.0))
    eye = sim.body.links["LEyeLed"]
    colours = {v[1]: v[7] for v in pb.getVisualShapeData(sim.body.id, physicsClientId=sim.client)}
    assert colours[eye][:3] == pytest.approx((0.0, 0.5, 1.0), abs=1e-3)
    assert sim.get_rgb("FaceLeds") == pytest.approx((0.0, 0.5, 1.0), abs=1e-3)
    sim.fade_rgb("ShoulderLeds", (1.0, 0.0, 0.0), duration=1.0)
    sim.step(50)
    mid = sim.get_rgb("ShoulderLeds")
    assert mid[0] == pytest.approx(1.0) and 0.3 < mid[1] < 0.7  # white -> red, half way
    sim.step(60)
    assert sim.get_rgb("ShoulderLeds") == pytest.approx((1.0, 0.0, 0.0), abs=1e-3)
    assert sim.get_rgb("FaceLeds") == pytest.approx((0.0, 0.5, 1.0), abs=1e-3)


@pytest.mark.parametrize("group,rgb", [("Nose", (1, 1, 1)), ("FaceLeds", (2, 0, 0)),
                                       ("FaceLeds", (0, 0)), ("FaceLeds", "red")])
def test_bad_led_commands_are_refused(sim, group, rgb):
    with pytest.raises(ValueError):
        sim.fade_rgb(group, rgb)


def test_say_logs_text_pitch_and_duration(sim):
    short = sim.say("Hello.", 1.0)
    long = sim.say("Could you please follow me to the education department on the left?", 1.2)
    log = sim.speech_log()
    assert [e.text for e in log][-2:] == ["Hello.", "Could you please follow me to the education department on the left?"]
    assert log[-1].pitch_shift == 1.2 and log[-1].duration == long
    assert 0 < short < long
    assert log[-1].start >= log[-2].end  # utterances queue like ALTextToSpeech
    with pytest.raises(ValueError):
        sim.say("hi", 9.0)
    with pytest.raises(ValueError):
        sim.say(42, 1.0)  # type: ignore[arg-type]
