"""SimBackend: the RobotBackend interface over the threaded pybullet sim on the lab map."""
from __future__ import annotations

import math
import threading

import pytest

from server.backends.base import BackendUnavailable, MoveConfig, Pose2D, RobotBackend
from server.backends.sim import SimBackend
from tests.conftest import DATA

LAB = DATA / "maps" / "lab.yaml"
START = Pose2D(2.5, 2.5, math.pi / 2)   # entrance hall, facing the corridor


@pytest.fixture
def backend():
    b = SimBackend(LAB, start=START, time_scale=20.0)
    b.start()
    yield b
    b.shutdown()


def wait_move(b: RobotBackend, limit_s: float = 30.0) -> None:
    t0 = b.time()
    while b.move_is_active():
        assert b.time() - t0 < limit_s, "move_to did not finish"
        b.sleep(0.05)


def test_implements_the_whole_interface():
    abstract = {n for n in dir(RobotBackend) if getattr(getattr(RobotBackend, n), "__isabstractmethod__", False)}
    assert abstract and all(n in SimBackend.__dict__ for n in abstract)
    for extra in ("add_box", "remove_box", "boxes", "get_true_position", "get_depth_scan", "speech_log",
                  "collision_count", "inject_fault", "last_stop_reason"):
        assert extra in SimBackend.__dict__


def test_sleep_waits_for_sim_time_and_time_advances(backend):
    t0 = backend.time()
    backend.sleep(0.5)
    assert backend.time() >= t0 + 0.5
    assert backend.health().status == "ok" and backend.name == "sim"


def test_threaded_move_to_and_pose_in_the_map_frame(backend):
    assert backend.get_robot_position() == backend.get_true_position() == START
    backend.move_to(1.0, 0.0, -math.pi / 2)       # 1 m north, then facing east
    assert backend.move_is_active()
    wait_move(backend)
    p = backend.get_true_position()
    assert math.hypot(p.x - 2.5, p.y - 3.5) <= 0.02 and abs(p.theta) <= math.radians(1)
    v = backend.get_robot_velocity()
    assert (v.vx, v.vy, v.wz) == (0.0, 0.0, 0.0)


def test_move_config_round_trip_and_limits(backend):
    backend.set_move_config(MoveConfig(0.2, 0.5, 0.3, 0.75))
    assert backend.get_move_config() == MoveConfig(0.2, 0.5, 0.3, 0.75)
    backend.move_toward(1.0, 0.0, 0.0)
    backend.sleep(1.5)
    assert backend.get_robot_velocity().vx == pytest.approx(0.2)
    backend.stop_move()
    backend.sleep(0.1)
    assert backend.get_robot_velocity().vx == 0.0
    with pytest.raises(ValueError):
        backend.set_move_config(MoveConfig(0.9, 1.0, 0.3, 0.75))
    with pytest.raises(ValueError):
        backend.move_toward(math.nan, 0.0, 0.0)


def test_head_leds_speech_scan_and_boxes(backend):
    backend.set_angles(["HeadPitch"], [-0.2], 0.5)
    backend.sleep(0.3)
    assert backend.get_angles(["HeadPitch"]) == pytest.approx([-0.2])
    backend.fade_rgb("FaceLeds", (0.1, 0.2, 0.9))
    assert backend.get_rgb("FaceLeds") == pytest.approx((0.1, 0.2, 0.9), abs=1e-3)
    d = backend.say("Welcome to the lab.", 1.1)
    assert d > 0 and backend.speech_log()[-1].text == "Welcome to the lab."
    scan = backend.get_scan()
    assert scan is not None and scan.source == "laser" and len(scan.ranges) == 57
    box = backend.add_box(2.5, 3.6)                # 1.1 m ahead: near face 0.85 m from the centre
    backend.sleep(0.2)
    front = backend.get_scan().ranges[28]
    assert front == pytest.approx(0.85, abs=0.01)
    assert backend.get_depth_scan().source == "depth"
    backend.move_toward(1.0, 0.0, 0.0)
    backend.sleep(6.0)
    assert backend.get_true_position().y < 3.35 - 0.24 + 1e-6
    assert backend.collision_count() >= 1 and "collision protection" in backend.last_stop_reason()
    backend.remove_box(box)
    assert backend.boxes() == []


def test_depth_scan_source_and_odometry_noise_option():
    b = SimBackend(LAB, start=START, time_scale=20.0, odom_noise=0.05, scan_source="depth")
    try:
        b.start()
        assert b.get_scan().source == "depth"
        b.move_to(1.5, 0.0, 0.0)
        wait_move(b)
        assert b.get_robot_position() != b.get_true_position()
    finally:
        b.shutdown()
    with pytest.raises(ValueError):
        SimBackend(LAB, scan_source="sonar")
    with pytest.raises(ValueError):
        SimBackend(LAB, odom_noise="lots")


@pytest.mark.parametrize("audio", [False, True], ids=["text-only", "espeak-ng"])
def test_voice_through_the_backend_interface(audio):
    """What /speech/* reads: the sim's utterances as SpeechClips and their audio (or None)."""
    import shutil

    from robot_sim.voice import EspeakVoice
    from server.backends.base import SpeechClip

    if audio and shutil.which("espeak-ng") is None:
        pytest.skip("espeak-ng is not installed (apt-get install espeak-ng)")
    b = SimBackend(LAB, start=START, time_scale=20.0, voice=EspeakVoice(enabled=audio))
    try:
        assert b.voice_status() == ("espeak-ng" if audio else "text-only")
        b.say("Welcome to the lab.", 1.2)
        b.say("This way, please.")
        first, second = b.speech_clips()
        assert isinstance(first, SpeechClip) and first.text == "Welcome to the lab." and first.pitch_shift == 1.2
        assert b.speech_clips(after=first.id) == [second] and b.speech_clip_id() == second.id
        assert b.speech_clip_id(this_thread=True) == second.id and second.has_audio == audio
        wav = b.speech_audio(first.id, wait_s=20.0)
        assert (wav is not None and wav[:4] == b"RIFF") if audio else wav is None
        if audio:
            with pytest.raises(KeyError):
                b.speech_audio(second.id + 100)
    finally:
        b.shutdown()


def test_sim_thread_fault_reports_error_and_stops_the_robot(backend):
    backend.move_toward(1.0, 0.0, 0.0)
    backend.sleep(1.0)
    assert backend.get_robot_velocity().vx > 0
    backend.inject_fault("simulated physics crash")
    done = threading.Event()

    def sleeper():
        backend.sleep(1.0)            # must not hang on a dead sim clock
        done.set()

    threading.Thread(target=sleeper, daemon=True).start()
    assert done.wait(10.0)
    h = backend.health()
    assert h.status == "error" and "simulated physics crash" in h.reason
    v = backend.get_robot_velocity()
    assert (v.vx, v.vy, v.wz) == (0.0, 0.0, 0.0)
    p = backend.get_true_position()
    backend.sleep(0.2)
    assert backend.get_true_position() == p
    for refused in (lambda: backend.move_toward(0.5, 0.0, 0.0), lambda: backend.say("hello"),
                    lambda: backend.set_angles(["HeadPitch"], [0.1]),
                    lambda: backend.fade_rgb("FaceLeds", (1.0, 0.0, 0.0))):
        with pytest.raises(BackendUnavailable, match="simulated physics crash"):
            refused()
    assert backend.speech_log() == []  # nothing was said by the failed robot
    backend.stop_move()               # stopping is always safe
    backend.shutdown()
    backend.shutdown()                # idempotent


def test_bad_map_is_a_clear_error(tmp_path):
    from server.navigation.map_io import MapError
    bad = tmp_path / "bad.yaml"
    bad.write_text("image: missing.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")
    with pytest.raises(MapError):
        SimBackend(bad)
    with pytest.raises(ValueError):
        SimBackend(LAB, time_scale=0)
